//! `profile_<trial>.png`: each parameter's profile, a panel each.

use std::path::Path;

use plotters::prelude::*;

use super::profiles::TrialProfiles;

/// One panel per parameter: the rise of the fitness above the optimum (log scale, BW)
/// against the parameter's value across its bounds, with the thresholds and the
/// optimum's value; points without a gait as crosses on the top edge.
pub fn plot_profiles(
    path: &Path,
    r: &TrialProfiles,
    thresholds: &[f64],
    fitness: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let columns = 3.min(r.profiles.len()).max(1);
    let rows = r.profiles.len().div_ceil(columns).max(1);
    let size = (1500, 120 + 460 * rows as u32);
    crate::plot::render_png(path, size, |root| {
        draw_profiles(root, r, thresholds, fitness, (rows, columns))
    })
}

fn draw_profiles(
    root: &crate::plot::Page,
    r: &TrialProfiles,
    thresholds: &[f64],
    fitness: &str,
    (rows, columns): (usize, usize),
) -> Result<(), Box<dyn std::error::Error>> {
    let (top, body) = root.split_vertically(90);
    top.draw(&Text::new(
        format!(
            "{}: profiles of the {fitness} fitness (optimum {:.4} BW), the other parameters refitted at each value",
            r.trial, r.reference
        ),
        (20, 12),
        ("sans-serif", 24),
    ))?;
    top.draw(&Text::new(
        "Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0",
        (20, 52),
        ("sans-serif", 18),
    ))?;
    let floor = 1e-5;
    let ceiling = 1.0;
    let colours = [RGBColor(0, 130, 0), RGBColor(200, 120, 0), RGBColor(120, 0, 160)];
    for (panel, (area, p)) in body
        .split_evenly((rows, columns))
        .iter()
        .zip(&r.profiles)
        .enumerate()
    {
        let [lo, hi] = p.bounds;
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(lo..hi, (floor..ceiling).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(p.parameter)
            .y_desc("fitness − optimum (BW)")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .x_labels(7)
            .x_label_formatter(&|x| {
                if x.abs() >= 1000.0 {
                    format!("{x:.0}")
                } else {
                    format!("{x:.2}")
                }
            })
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 20))
            .draw()?;
        for (i, &t) in thresholds.iter().enumerate() {
            let colour = colours[i % colours.len()];
            chart
                .draw_series(LineSeries::new(vec![(lo, t), (hi, t)], colour.stroke_width(2)))?
                .label(format!("+{t} BW"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2)));
        }
        let own = r.optimum.value(p.parameter);
        chart
            .draw_series(LineSeries::new(
                vec![(own, floor), (own, ceiling)],
                RGBColor(150, 150, 150).stroke_width(1),
            ))?
            .label("optimum")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RGBColor(150, 150, 150)));
        let walking: Vec<(f64, f64)> = p
            .points
            .iter()
            .filter(|(_, q)| q.walks())
            .map(|(v, q)| (*v, (q.fitness - r.reference).clamp(floor, ceiling)))
            .collect();
        chart
            .draw_series(LineSeries::new(walking.clone(), BLUE.stroke_width(2)))?
            .label("profile")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLUE.stroke_width(2)));
        chart.draw_series(walking.iter().map(|&q| Circle::new(q, 4, BLUE.filled())))?;
        chart.draw_series(
            p.points
                .iter()
                .filter(|(_, q)| !q.walks())
                .map(|(v, _)| Cross::new((*v, ceiling * 0.8), 6, RED.stroke_width(2))),
        )?;
        if panel == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()?;
        }
    }
    Ok(())
}
