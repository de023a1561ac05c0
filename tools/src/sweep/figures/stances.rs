//! stances.png: the left foot's stance at each swept value.

use std::path::Path;

use plotters::prelude::*;

use super::colours::curve_colour;
use super::{legend_row, note_failures, render, span, tick, Area, Entry};
use crate::plot::PlotError;
use crate::sweep::evaluation::{Outcome, Point};
use crate::sweep::grid::Grid;
use crate::sweep::tables::shown;

/// The paper's Figures 6 and 7: one stance's vertical, fore-aft and lateral force
/// against the time from touchdown, a curve per swept value.
pub fn plot_stances(path: &Path, grid: &Grid, points: &[Point], title: &str) -> Result<(), PlotError> {
    render(
        path,
        (1000, 1000),
        &format!("{title}: the left foot's stance"),
        |body, foot| draw_stances(body, foot, grid, points),
    )
}

fn draw_stances(body: &Area, foot: &Area, grid: &Grid, points: &[Point]) -> Result<(), PlotError> {
    let walked: Vec<(usize, &Point, &Outcome)> = points
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.result.as_ref().ok().map(|o| (i, p, o)))
        .collect();
    let longest = walked
        .iter()
        .map(|(_, _, o)| o.stance.duration())
        .fold(0.1, f64::max);
    let axes = [
        (2, "vertical Fz (BW)"),
        (0, "fore-aft Fx (BW)"),
        (1, "lateral Fy (BW)"),
    ];
    let mut entries: Vec<Entry> = vec![(format!("{}:", grid.x.label()), None)];
    entries.extend(
        walked
            .iter()
            .map(|&(i, p, _)| (shown(p.x), Some(curve_colour(i, points.len())))),
    );
    let rows = legend_row(body, &entries, 14, false)?;
    let (legend, panels) = body.split_vertically(rows * 20 + 6);
    legend_row(&legend, &entries, 14, true)?;
    for (area, (axis, label)) in panels.split_evenly((3, 1)).iter().zip(axes) {
        let series = |o: &Outcome| -> Vec<(f64, f64)> {
            o.stance
                .force
                .iter()
                .enumerate()
                .map(|(i, f)| (i as f64 * o.stance.dt, f[axis] / o.weight))
                .collect()
        };
        let everything: Vec<(f64, f64)> = walked.iter().flat_map(|(_, _, o)| series(o)).collect();
        let (lo, hi) = span(everything.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..longest, lo..hi)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(BLACK.mix(0.12))
            .x_desc("time from touchdown (s)")
            .y_desc(label)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()?;
        for &(i, _, o) in &walked {
            let colour = curve_colour(i, points.len());
            chart.draw_series(LineSeries::new(series(o), colour.stroke_width(2)))?;
        }
    }
    note_failures(foot, grid, points)
}
