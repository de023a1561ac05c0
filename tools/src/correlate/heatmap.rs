//! heatmap.png, the paper's Figure 12: every pair's r as a colour.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::quantities::Quantity;
use super::report::fixed;
use super::statistics::{Pearson, Undefined};

/// A diverging colour for r: blue at −1, white at 0, red at +1.
pub(super) fn colour(r: f64) -> RGBColor {
    let s = r.clamp(-1.0, 1.0).abs();
    let mix = |full: f64| (255.0 + (full - 255.0) * s).round() as u8;
    if r >= 0.0 {
        RGBColor(mix(178.0), mix(24.0), mix(43.0))
    } else {
        RGBColor(mix(33.0), mix(102.0), mix(172.0))
    }
}

pub(super) fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

/// The paper's Figure 12: r of every pair as a colour, with its value (and a star
/// where p < 0.05) in the cell.
pub(super) fn plot_heatmap(
    path: &Path,
    qs: &[Quantity],
    matrix: &[Vec<Result<Pearson, Undefined>>],
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    crate::plot::register_font();
    let count = qs.len() as i32;
    let cell = (900 / count).clamp(60, 110);
    let (left, top, bar) = (150, 70, 110);
    let width = (left + count * cell + bar) as u32;
    let height = (top + count * cell + 110) as u32;
    crate::plot::render_png(path, (width, height), |root| {
        root.draw_text(
            "Pearson r between the fitted trials' quantities (* p < 0.05)",
            &centred(22),
            ((width / 2) as i32, 28),
        )?;
        for (a, row) in matrix.iter().enumerate() {
            let y = top + a as i32 * cell;
            root.draw_text(
                qs[a].name,
                &TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(HPos::Right, VPos::Center)),
                (left - 8, y + cell / 2),
            )?;
            for (b, c) in row.iter().enumerate() {
                let x = left + b as i32 * cell;
                let (fill, text, dark) = match c {
                    Ok(c) => (
                        colour(c.r),
                        format!("{}{}", fixed(c.r, 2), if c.p < 0.05 && a != b { "*" } else { "" }),
                        c.r.abs() > 0.6,
                    ),
                    Err(_) => (RGBColor(200, 200, 200), "undef.".to_string(), false),
                };
                root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], fill.filled()))?;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    WHITE.stroke_width(1),
                ))?;
                let ink = if dark { WHITE } else { BLACK };
                root.draw_text(&text, &centred(16).color(&ink), (x + cell / 2, y + cell / 2))?;
            }
        }
        let bottom = top + count * cell;
        for (b, q) in qs.iter().enumerate() {
            // Names alternate between two lines so that long ones do not overlap.
            let dy = if b % 2 == 0 { 14 } else { 34 };
            root.draw_text(
                q.name,
                &centred(14),
                (left + b as i32 * cell + cell / 2, bottom + dy),
            )?;
        }
        // The colour bar, −1 at the bottom.
        let (bx, steps) = (left + count * cell + 30, 100);
        let span = count * cell;
        for s in 0..steps {
            let r = 1.0 - 2.0 * (s as f64 + 0.5) / steps as f64;
            let y0 = top + s * span / steps;
            let y1 = top + (s + 1) * span / steps;
            root.draw(&Rectangle::new([(bx, y0), (bx + 24, y1)], colour(r).filled()))?;
        }
        root.draw(&Rectangle::new(
            [(bx, top), (bx + 24, top + span)],
            BLACK.stroke_width(1),
        ))?;
        for r in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let y = top + ((1.0 - r) / 2.0 * span as f64) as i32;
            root.draw_text(
                &format!("{r:+.1}"),
                &TextStyle::from(("sans-serif", 14).into_font()).pos(Pos::new(HPos::Left, VPos::Center)),
                (bx + 30, y),
            )?;
        }
        root.draw_text(caption, &centred(14), ((width / 2) as i32, height as i32 - 24))?;
        Ok(())
    })
}
