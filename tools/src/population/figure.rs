//! population_k.png: the stiffness the fits found against step frequency and body mass.

use std::path::Path;

use plotters::prelude::*;
use walker3d::Params;

use super::fits::FittedTrial;
use super::quantities::{quantity, Regression};
use super::report::p_text;

/// The figure: k against step frequency with its regression line, k/m against step
/// frequency with the preset's law, and k against body mass; a subject's trials
/// joined by a grey line.
pub(super) fn plot_population(
    path: &Path,
    trials: &[FittedTrial],
    regressions: &[Regression],
    presets: &[Params],
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    crate::plot::render_png(path, (1500, 560), |root| {
        let (body, foot) = root.split_vertically(520);
        foot.draw_text(
            caption,
            &TextStyle::from(("sans-serif", 14).into_font()),
            (20, 12),
        )?;
        let panels = body.split_evenly((1, 3));
        let colour = |t: &FittedTrial| {
            if t.trial.contains("_C4_") {
                RGBColor(33, 102, 172)
            } else if t.trial.contains("_C5_") {
                RGBColor(178, 24, 43)
            } else {
                RGBColor(20, 140, 60)
            }
        };
        let find = |y: &str, x: &str| regressions.iter().find(|r| r.y == y && r.x == x);
        let specs: [(&str, &str, &str, &str); 3] = [
            ("k", "step_frequency", "step frequency (Hz)", "k (N/m)"),
            ("k/m", "step_frequency", "step frequency (Hz)", "k/m (N/m per kg)"),
            ("k", "mass", "body mass (kg)", "k (N/m)"),
        ];
        for (area, (y, x, x_desc, y_desc)) in panels.iter().zip(specs) {
            let (qx, qy) = (quantity(x), quantity(y));
            let points: Vec<(f64, f64, &FittedTrial)> = trials
                .iter()
                .filter_map(|t| Some(((qx.of)(t)?, (qy.of)(t)?, t)))
                .collect();
            let range = |v: Vec<f64>| {
                let (lo, hi) = v
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
                let pad = 0.08 * (hi - lo).max(1e-9);
                (lo - pad, hi + pad)
            };
            let (x0, x1) = range(points.iter().map(|p| p.0).collect());
            let (y0, y1) = range(points.iter().map(|p| p.1).collect());
            // Room above the points for the legend.
            let y1 = y1 + 0.45 * (y1 - y0);
            let line = find(y, x).map(|r| r.line);
            let title = match line {
                Some(l) => format!("{y} on {x}: r² {:.2}, p {}", l.r2, p_text(l.p)),
                None => format!("{y} on {x}"),
            };
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .x_label_formatter(&|v| match x {
                    "mass" => format!("{v:.0}"),
                    _ => format!("{v:.1}"),
                })
                .y_label_formatter(&|v| format!("{v:.0}"))
                .x_desc(x_desc)
                .y_desc(y_desc)
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 16))
                .draw()?;
            // A subject's trials, joined.
            let mut subjects: Vec<&str> = points.iter().map(|p| p.2.subject.as_str()).collect();
            subjects.sort_unstable();
            subjects.dedup();
            for s in subjects {
                let mut own: Vec<(f64, f64)> = points
                    .iter()
                    .filter(|p| p.2.subject == s)
                    .map(|p| (p.0, p.1))
                    .collect();
                own.sort_by(|a, b| a.0.total_cmp(&b.0));
                if own.len() > 1 {
                    chart.draw_series(LineSeries::new(own, RGBColor(190, 190, 190).stroke_width(1)))?;
                }
            }
            if let Some(l) = line {
                let ends = [(x0, l.at(x0)), (x1, l.at(x1))];
                chart
                    .draw_series(LineSeries::new(ends, BLACK.stroke_width(2)))?
                    .label("least squares")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
                for sign in [-1.0, 1.0] {
                    let band = [
                        (x0, l.at(x0) + sign * l.residual_sd),
                        (x1, l.at(x1) + sign * l.residual_sd),
                    ];
                    let series = chart.draw_series(DashedLineSeries::new(
                        band,
                        6,
                        4,
                        BLACK.mix(0.6).stroke_width(1),
                    ))?;
                    if sign > 0.0 {
                        series
                            .label("± residual SD")
                            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.6)));
                    }
                }
            }
            for (label, pattern) in [("C4 (comfortable)", "_C4_"), ("C5 (fast)", "_C5_"), ("other", "")] {
                let mine: Vec<&(f64, f64, &FittedTrial)> = points
                    .iter()
                    .filter(|p| match pattern {
                        "" => !p.2.trial.contains("_C4_") && !p.2.trial.contains("_C5_"),
                        s => p.2.trial.contains(s),
                    })
                    .collect();
                if mine.is_empty() {
                    continue;
                }
                let c = colour(mine[0].2);
                let label = if pattern.is_empty() {
                    mine.iter()
                        .map(|p| p.2.trial.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                } else {
                    label.to_string()
                };
                chart
                    .draw_series(mine.iter().map(|p| Circle::new((p.0, p.1), 5, c.filled())))?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 12, y), 5, c.filled()));
            }
            let typical: Vec<(f64, f64)> = presets
                .iter()
                .map(|p| match (x, y) {
                    ("step_frequency", "k/m") => (p.f_step, p.k / p.m),
                    ("mass", _) => (p.m, p.k),
                    _ => (p.f_step, p.k),
                })
                .collect();
            chart
                .draw_series(
                    typical
                        .into_iter()
                        .map(|pt| Cross::new(pt, 9, BLACK.stroke_width(3))),
                )?
                .label("typical pedestrian")
                .legend(|(x, y)| Cross::new((x + 12, y), 6, BLACK.stroke_width(2)));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()?;
        }
        Ok(())
    })
}
