//! grid.png: heat maps of the main metrics over a 2-D sweep's grid.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::colours::viridis;
use super::{note_failures, render, tick, Area};
use crate::plot::PlotError;
use crate::sweep::evaluation::Point;
use crate::sweep::grid::{Axis, Grid};
use crate::sweep::metrics::metric;
use crate::sweep::tables::shown;

/// The paper's Figures 13 and 14 (a 2-D sweep): heat maps of the first vertical peak,
/// the valley, the stance time, the lateral peak, the vertical load factor at f and the
/// speed over the grid, each cell coloured from its panel's lowest (dark) to highest
/// (yellow) value and labelled with it.
pub fn plot_grid(path: &Path, grid: &Grid, points: &[Point], title: &str) -> Result<(), PlotError> {
    let y_axis = grid.y.as_ref().ok_or("a grid plot needs two swept parameters")?;
    render(path, (1200, 950), title, |body, foot| {
        draw_grid(body, foot, grid, y_axis, points)
    })
}

fn draw_grid(
    body: &Area,
    foot: &Area,
    grid: &Grid,
    y_axis: &Axis,
    points: &[Point],
) -> Result<(), PlotError> {
    let maps = [
        ("vertical_peak_1", "first vertical peak (BW)"),
        ("valley", "valley (BW)"),
        ("stance", "stance time (s)"),
        ("lateral_peak", "lateral peak (BW)"),
        ("dlf_vertical_f", "vertical load factor at f"),
        ("speed", "speed (m/s)"),
    ];
    let cell = |values: &[f64]| -> f64 {
        if values.len() < 2 {
            values[0].abs().max(1.0) * 0.1
        } else {
            (values[values.len() - 1] - values[0]) / (values.len() - 1) as f64
        }
    };
    let (dx, dy) = (cell(&grid.x.values), cell(&y_axis.values));
    let bounds = |values: &[f64], d: f64| {
        let (a, b) = (values[0] - d / 2.0, values[values.len() - 1] + d / 2.0);
        (a.min(b), a.max(b))
    };
    let ((x0, x1), (y0, y1)) = (bounds(&grid.x.values, dx), bounds(&y_axis.values, dy));
    for (area, (name, label)) in body.split_evenly((2, 3)).iter().zip(maps) {
        let m = metric(name).expect("the maps name metrics of the table");
        let walked = points.iter().filter_map(|p| p.result.as_ref().ok().map(m.value));
        let (lo, hi) = walked.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let mut chart = ChartBuilder::on(area)
            .caption(
                if lo <= hi {
                    format!("{label}: {} to {}", shown(round3(lo)), shown(round3(hi)))
                } else {
                    format!("{label}: no point walks")
                },
                ("sans-serif", 15),
            )
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(52)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(BLACK.mix(0.12))
            .disable_mesh()
            .x_desc(grid.x.label())
            .y_desc(y_axis.label())
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        for p in points {
            let (x, y) = (p.x, p.y.expect("a 2-D sweep's point has a y"));
            let corners = [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)];
            let centre = Pos::new(HPos::Center, VPos::Center);
            match p.result.as_ref().map(m.value) {
                Ok(v) => {
                    let s = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                    let fill = viridis(s);
                    chart.draw_series(std::iter::once(Rectangle::new(corners, fill.filled())))?;
                    let ink = if s > 0.55 { BLACK } else { WHITE };
                    let style = ("sans-serif", 12).into_font().color(&ink).pos(centre);
                    chart.draw_series(std::iter::once(Text::new(format!("{v:.3}"), (x, y), style)))?;
                }
                Err(_) => {
                    chart.draw_series(std::iter::once(Rectangle::new(
                        corners,
                        RGBColor(215, 215, 215).filled(),
                    )))?;
                    let style = ("sans-serif", 12).into_font().color(&BLACK).pos(centre);
                    chart.draw_series(std::iter::once(Text::new("no gait", (x, y), style)))?;
                }
            }
        }
    }
    note_failures(foot, grid, points)
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}
