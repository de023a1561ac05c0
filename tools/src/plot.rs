//! PNG plots of walks: the ground reaction forces in body weights against time, left,
//! right and total, one panel per axis, as the source paper plots them.

use std::path::Path;

use plotters::prelude::*;
use walker3d::csv::{column, row, Row};
use walker3d::Outputs;

fn register_font() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside the binary: no system fonts are needed.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

pub type PlotError = Box<dyn std::error::Error>;

/// Plots the three GRF components in body weights against time, left, right and
/// total, one panel each (vertical, fore-aft, lateral).
pub fn plot_forces(path: &Path, rows: &[Outputs], title: &str) -> Result<(), PlotError> {
    plot_rows(path, &rows.iter().map(row).collect::<Vec<_>>(), title)
}

/// [`plot_forces`] of rows (as an FMU's outputs give them).
pub fn plot_rows(path: &Path, rows: &[Row], title: &str) -> Result<(), PlotError> {
    register_font();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let (time, fz, fz_bw) = (column("time"), column("Fz"), column("Fz_bw"));
    let weight = rows
        .iter()
        .find(|r| r[fz] != 0.0)
        .map(|r| r[fz] / r[fz_bw])
        .ok_or("no forces to plot: the walker never stepped on")?;
    let root = BitMapBackend::new(path, (1200, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(50);
    top.titled(title, ("sans-serif", 26))?;
    let panels = body.split_evenly((3, 1));
    let t0 = rows.first().map_or(0.0, |r| r[time]);
    let t1 = rows.last().map_or(1.0, |r| r[time]);
    let axes = [
        ("vertical Fz (BW)", "z"),
        ("fore-aft Fx (BW)", "x"),
        ("lateral Fy (BW)", "y"),
    ];
    for (panel, (label, axis)) in panels.iter().zip(axes) {
        let series = |c: usize, scale: f64| rows.iter().map(|r| (r[time], r[c] * scale)).collect::<Vec<_>>();
        let left = series(column(&format!("F{axis}_left")), 1.0 / weight);
        let right = series(column(&format!("F{axis}_right")), 1.0 / weight);
        let total = series(column(&format!("F{axis}_bw")), 1.0);
        let all = left.iter().chain(&right).chain(&total).map(|p| p.1);
        let (lo, hi) = all.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
        let pad = 0.08 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(label)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()?;
        let styles = [
            ("left", BLUE, left),
            ("right", RED, right),
            ("total", BLACK, total),
        ];
        for (name, color, points) in styles {
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// A named, coloured curve.
type Line = (String, RGBColor, Vec<(f64, f64)>);

/// The paper's Figure 5: a trial's measured stances against the fitted model's, in
/// body weights against the time from each touchdown, one panel per axis (vertical,
/// fore-aft, lateral). The model's right foot is its left mirrored.
pub fn plot_fit(
    path: &Path,
    measured: &[(walker3d::metrics::Foot, walker3d::fit::Stance)],
    model: &walker3d::fit::Stance,
    weight: f64,
    title: &str,
) -> Result<(), PlotError> {
    use walker3d::metrics::Foot;
    register_font();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1200, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(50);
    top.titled(title, ("sans-serif", 24))?;
    let panels = body.split_evenly((3, 1));
    let mirrored = model.mirrored();
    let series = |s: &walker3d::fit::Stance, axis: usize| -> Vec<(f64, f64)> {
        s.force
            .iter()
            .enumerate()
            .map(|(i, f)| (i as f64 * s.dt, f[axis] / weight))
            .collect()
    };
    let longest = measured
        .iter()
        .map(|(_, s)| s.duration())
        .fold(model.duration(), f64::max);
    let axes = [
        ("vertical Fz (BW)", 2),
        ("fore-aft Fx (BW)", 0),
        ("lateral Fy (BW)", 1),
    ];
    for (panel, (label, axis)) in panels.iter().zip(axes) {
        let mut lines: Vec<Line> = Vec::new();
        for (foot, stance) in measured {
            let (name, color) = match foot {
                Foot::Left => ("measured left", BLUE),
                Foot::Right => ("measured right", RED),
            };
            lines.push((name.into(), color, series(stance, axis)));
        }
        lines.push(("model left".into(), BLACK, series(model, axis)));
        if axis == 1 {
            lines.push((
                "model right".into(),
                RGBColor(120, 120, 120),
                series(&mirrored, axis),
            ));
        }
        let all = lines.iter().flat_map(|(_, _, p)| p.iter().map(|q| q.1));
        let (lo, hi) = all.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
        let pad = 0.08 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..longest, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("time from touchdown (s)")
            .y_desc(label)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()?;
        for (name, color, points) in lines {
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()?;
    }
    root.present()?;
    Ok(())
}
