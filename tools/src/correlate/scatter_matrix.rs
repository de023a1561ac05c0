//! scatter_matrix.png, the paper's Figure 11: every pair's scatter, each quantity's
//! histogram, and r.

use std::path::Path;

use plotters::prelude::*;

use super::heatmap::{centred, colour};
use super::report::fixed;
use super::statistics::{Pearson, Undefined};
use super::table::Table;

/// A short tick label: three significant digits, no trailing zeros, thousands as k.
pub(super) fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e4 {
        return format!("{}k", tick(v / 1e3));
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').into()
    } else {
        s
    }
}

/// The paper's Figure 11: below the diagonal each pair's scatter (x the column's
/// quantity, y the row's), on the diagonal each quantity's histogram and name, above
/// it the pair's r.
pub(super) fn plot_scatter_matrix(
    path: &Path,
    table: &Table,
    matrix: &[Vec<Result<Pearson, Undefined>>],
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    crate::plot::register_font();
    let qs = &table.quantities;
    let count = qs.len();
    let panel = (1130 / count as u32).clamp(100, 150);
    let side = panel * count as u32;
    crate::plot::render_png(path, (side + 20, side + 90), |root| {
        let (head, rest) = root.split_vertically(50);
        head.titled(
            "The fitted trials' quantities against each other",
            ("sans-serif", 22),
        )?;
        let (grid, foot) = rest.split_vertically(side);
        foot.draw_text(caption, &centred(14), (side as i32 / 2 + 10, 20))?;
        let ranges: Vec<(f64, f64)> = table
            .values
            .iter()
            .map(|v| {
                let (lo, hi) = v
                    .iter()
                    .flatten()
                    .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
                let pad = 0.08 * (hi - lo).max(1e-9 * hi.abs().max(1e-9));
                (lo - pad, hi + pad)
            })
            .collect();
        let grid = grid.margin(0, 0, 10, 10);
        let areas = grid.split_evenly((count, count));
        for (i, area) in areas.iter().enumerate() {
            let (row, col) = (i / count, i % count);
            let label_style = ("sans-serif", 11);
            if row == col {
                let values: Vec<f64> = table.values[row].iter().flatten().copied().collect();
                let (lo, hi) = ranges[row];
                let bins = 6;
                let mut counts = vec![0u32; bins];
                for v in &values {
                    let b = (((v - lo) / (hi - lo)) * bins as f64).floor() as usize;
                    counts[b.min(bins - 1)] += 1;
                }
                let most = *counts.iter().max().unwrap_or(&1) as f64;
                let mut chart = ChartBuilder::on(area)
                    .margin(4)
                    .x_label_area_size(18)
                    .y_label_area_size(34)
                    .build_cartesian_2d(lo..hi, 0.0..most * 2.0)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(3)
                    .y_labels(0)
                    .x_label_formatter(&|v| tick(*v))
                    .label_style(label_style)
                    .draw()?;
                let width = (hi - lo) / bins as f64;
                chart.draw_series(counts.iter().enumerate().map(|(b, c)| {
                    let x0 = lo + b as f64 * width;
                    Rectangle::new(
                        [(x0, 0.0), (x0 + width, *c as f64)],
                        RGBColor(150, 150, 150).filled(),
                    )
                }))?;
                // Centred over the plotting area, right of the 34 px of y labels.
                let centre = area.dim_in_pixel().0 as i32 / 2 + 15;
                area.draw_text(qs[row].name, &centred(12), (centre, 12))?;
                area.draw_text(&format!("({})", qs[row].unit), &centred(12), (centre, 27))?;
            } else if row > col {
                let (x, y) = table.paired(col, row);
                let mut chart = ChartBuilder::on(area)
                    .margin(4)
                    .x_label_area_size(18)
                    .y_label_area_size(34)
                    .build_cartesian_2d(ranges[col].0..ranges[col].1, ranges[row].0..ranges[row].1)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(3)
                    .y_labels(3)
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .label_style(label_style)
                    .draw()?;
                chart.draw_series(
                    x.iter()
                        .zip(&y)
                        .map(|(a, b)| Circle::new((*a, *b), 3, BLUE.filled())),
                )?;
            } else {
                let (w, h) = area.dim_in_pixel();
                let text = match &matrix[row][col] {
                    Ok(c) => format!("r = {}{}", fixed(c.r, 2), if c.p < 0.05 { "*" } else { "" }),
                    Err(_) => "r undefined".into(),
                };
                let fill = matrix[row][col]
                    .as_ref()
                    .map_or(RGBColor(200, 200, 200), |c| colour(c.r));
                area.draw(&Rectangle::new(
                    [(6, 6), (w as i32 - 6, h as i32 - 6)],
                    fill.mix(0.5).filled(),
                ))?;
                area.draw_text(&text, &centred(15), (w as i32 / 2, h as i32 / 2))?;
            }
        }
        Ok(())
    })
}
