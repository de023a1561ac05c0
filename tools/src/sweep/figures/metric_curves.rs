//! metrics.png: the footfall's and the load's metrics against the swept value.

use std::path::Path;

use plotters::prelude::*;

use super::{legend_row, note_failures, render, span, tick, Area, Entry};
use crate::plot::PlotError;
use crate::sweep::evaluation::Point;
use crate::sweep::grid::Grid;
use crate::sweep::metrics::metric;

/// A panel of the metrics page: its axis label and its curves, each a metric's name,
/// its sign as drawn (braking negated, so that both fore-aft forces rise) and its
/// legend.
type MetricPanel = (&'static str, &'static [(&'static str, f64, &'static str)]);

const METRIC_PANELS: [MetricPanel; 9] = [
    (
        "vertical force (BW)",
        &[
            ("vertical_peak_1", 1.0, "peak 1"),
            ("vertical_peak_2", 1.0, "peak 2"),
            ("valley", 1.0, "valley"),
        ],
    ),
    (
        "time (s)",
        &[
            ("stance", 1.0, "stance"),
            ("double_support", 1.0, "double support"),
        ],
    ),
    (
        "fore-aft force (BW)",
        &[("braking", -1.0, "−braking"), ("propulsion", 1.0, "propulsion")],
    ),
    (
        "lateral force (BW)",
        &[
            ("lateral_peak", 1.0, "peak"),
            ("lateral_mean_left", -1.0, "−mean (left)"),
        ],
    ),
    (
        "vertical load factor",
        &[
            ("dlf_vertical_f", 1.0, "f"),
            ("dlf_vertical_2f", 1.0, "2f"),
            ("dlf_vertical_3f", 1.0, "3f"),
        ],
    ),
    (
        "fore-aft load factor",
        &[
            ("dlf_fore_aft_f", 1.0, "f"),
            ("dlf_fore_aft_2f", 1.0, "2f"),
            ("dlf_fore_aft_3f", 1.0, "3f"),
        ],
    ),
    (
        "lateral load factor",
        &[
            ("dlf_lateral_0.5f", 1.0, "f/2"),
            ("dlf_lateral_1.5f", 1.0, "3f/2"),
            ("dlf_lateral_2.5f", 1.0, "5f/2"),
        ],
    ),
    ("speed (m/s)", &[("speed", 1.0, "speed")]),
    (
        "length (m)",
        &[
            ("step_length", 1.0, "step length"),
            ("step_width", 1.0, "step width"),
        ],
    ),
];

/// Consecutive points of a curve that walk.
type Run = Vec<(f64, f64)>;

const SERIES_COLOURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

/// The metrics against the swept value (a 1-D sweep), a panel per kind.
pub fn plot_metrics(path: &Path, grid: &Grid, points: &[Point], title: &str) -> Result<(), PlotError> {
    render(
        path,
        (1200, 950),
        &format!("{title}: footfall and load"),
        |body, foot| draw_metrics(body, foot, grid, points),
    )
}

fn draw_metrics(body: &Area, foot: &Area, grid: &Grid, points: &[Point]) -> Result<(), PlotError> {
    let (x0, x1) = span(grid.x.values.iter().copied());
    for (area, (label, curves)) in body.split_evenly((3, 3)).iter().zip(METRIC_PANELS) {
        // Each curve's runs of points: a point without a gait breaks the curve.
        let lines: Vec<Vec<Run>> = curves
            .iter()
            .map(|&(name, sign, _)| {
                let m = metric(name).expect("the panels name metrics of the table");
                let mut runs: Vec<Run> = vec![Vec::new()];
                for p in points {
                    match &p.result {
                        Ok(o) => runs
                            .last_mut()
                            .expect("one run at least")
                            .push((p.x, sign * (m.value)(o))),
                        Err(_) => runs.push(Vec::new()),
                    }
                }
                runs.retain(|r| !r.is_empty());
                runs
            })
            .collect();
        let entries: Vec<Entry> = curves
            .iter()
            .zip(SERIES_COLOURS)
            .map(|(&(_, _, legend), colour)| (legend.to_string(), Some(colour)))
            .collect();
        let (legend, plot) = area.split_vertically(24);
        legend_row(&legend, &entries, 13, true)?;
        let (lo, hi) = span(lines.iter().flat_map(|runs| runs.iter().flatten().map(|q| q.1)));
        let mut chart = ChartBuilder::on(&plot)
            .margin(8)
            .margin_top(2)
            .x_label_area_size(34)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, lo..hi)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(BLACK.mix(0.12))
            .x_desc(grid.x.label())
            .y_desc(label)
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        for (runs, colour) in lines.iter().zip(SERIES_COLOURS) {
            for run in runs {
                chart.draw_series(run.iter().map(|&q| Circle::new(q, 3, colour.filled())))?;
                chart.draw_series(LineSeries::new(run.clone(), colour.stroke_width(2)))?;
            }
        }
    }
    note_failures(foot, grid, points)
}
