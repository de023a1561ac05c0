//! The sweep's figures: for a 1-D sweep the stances (`stances`) and the metrics against
//! the swept value (`metric_curves`), for a 2-D one heat maps (`heat_maps`); each a page
//! under a title with a footer naming the points without a gait.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::evaluation::Point;
use super::grid::Grid;
use super::tables::shown;
use crate::plot::PlotError;

mod colours;
mod heat_maps;
mod metric_curves;
mod stances;

pub use heat_maps::plot_grid;
pub use metric_curves::plot_metrics;
pub use stances::plot_stances;

/// An axis tick's label.
fn tick(x: &f64) -> String {
    shown(*x)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws a page of `size` pixels under `title` with `draw` (given the part below the
/// title and a footer strip for notes) and writes it to `path` as a PNG.
fn render(
    path: &Path,
    size: (u32, u32),
    title: &str,
    draw: impl FnOnce(&Area, &Area) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    crate::plot::render_png(path, size, |root| {
        let (top, rest) = root.split_vertically(44);
        top.titled(title, ("sans-serif", 20))?;
        let (body, foot) = rest.split_vertically(size.1 - 44 - 24);
        draw(&body, &foot)
    })
}

/// The lowest and highest of `values`, padded by 8 % (and never an empty range).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = 0.08 * (hi - lo).max(1e-3 * hi.abs().max(1e-3));
    (lo - pad, hi + pad)
}

/// A legend's entry: a label after a short line of its curve's colour, or text alone.
type Entry = (String, Option<RGBColor>);

/// Draws a legend as a row of entries across the top of `area`, centred, wrapping onto
/// more rows if it must; returns the rows it takes (or would take, without `draw`).
fn legend_row(area: &Area, entries: &[Entry], size: u32, draw: bool) -> Result<u32, PlotError> {
    let font = ("sans-serif", size).into_font();
    let style = TextStyle::from(font.clone());
    let (width, _) = area.dim_in_pixel();
    let line = |colour: &Option<RGBColor>| if colour.is_some() { 28 } else { 0 };
    let widths: Vec<i32> = entries
        .iter()
        .map(|(label, colour)| Ok(line(colour) + area.estimate_text_size(label, &style)?.0 as i32 + 18))
        .collect::<Result<_, PlotError>>()?;
    let total: i32 = widths.iter().sum();
    let (mut x, mut y, mut rows) = (((width as i32 - total) / 2).max(8), 2, 1);
    for ((label, colour), w) in entries.iter().zip(widths) {
        if x + w > width as i32 && x > 8 {
            (x, y, rows) = (8, y + size as i32 + 6, rows + 1);
        }
        if draw {
            if let Some(colour) = colour {
                let middle = y + size as i32 / 2 + 1;
                area.draw(&PathElement::new(
                    vec![(x, middle), (x + 22, middle)],
                    colour.stroke_width(3),
                ))?;
            }
            area.draw(&Text::new(
                label.clone(),
                (x + line(colour), y),
                font.color(&BLACK),
            ))?;
        }
        x += w;
    }
    Ok(rows)
}

/// Writes which points have no gait in the page's footer.
fn note_failures(foot: &Area, grid: &Grid, points: &[Point]) -> Result<(), PlotError> {
    let failed: Vec<String> = points
        .iter()
        .filter(|p| p.result.is_err())
        .map(|p| match p.y {
            None => shown(p.x),
            Some(y) => format!("({}, {})", shown(p.x), shown(y)),
        })
        .collect();
    if !failed.is_empty() {
        let what = match &grid.y {
            None => grid.x.name().to_string(),
            Some(y) => format!("({}, {})", grid.x.name(), y.name()),
        };
        // As many as a line holds.
        let listed = if failed.len() > 8 {
            format!("{}, … ({} in all)", failed[..8].join(", "), failed.len())
        } else {
            failed.join(", ")
        };
        foot.draw(&Text::new(
            format!("no gait at {what} = {listed}"),
            (10, 4),
            ("sans-serif", 14).into_font().color(&RED),
        ))?;
    }
    Ok(())
}
