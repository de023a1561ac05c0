//! PNG plots of walks: the ground reaction forces in body weights against time, left,
//! right and total, one panel per axis, as the source paper plots them.

use std::path::Path;

use plotters::prelude::*;
use walker3d::analysis::csv::{column, row, Row};
use walker3d::variables::{
    Variable, FX_BW, FX_LEFT, FX_RIGHT, FY_BW, FY_LEFT, FY_RIGHT, FZ, FZ_BW, FZ_LEFT, FZ_RIGHT, TIME,
};
use walker3d::Outputs;

pub(crate) fn register_font() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside the binary: no system fonts are needed.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

pub type PlotError = Box<dyn std::error::Error>;

/// A page being drawn.
pub(crate) type Page<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws a white page of `size` pixels with `draw` and writes it to `path` as a PNG at
/// the best compression and no filter: half the size of plotters' own fast encoding for
/// flat-coloured charts.
pub(crate) fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Page) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    register_font();
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = png::Encoder::new(file, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Best);
    encoder.set_filter(png::FilterType::NoFilter);
    encoder.write_header()?.write_image_data(&pixels)?;
    Ok(())
}

/// A named, coloured curve.
type Line = (String, RGBColor, Vec<(f64, f64)>);

/// The three panels of a page (vertical, fore-aft, lateral, as the paper orders
/// them): each panel's y label and its curves, against a common time axis.
type Panels = [(&'static str, Vec<Line>); 3];

/// Draws a page of three panels under `title` into the PNG at `path`.
fn draw_page(path: &Path, title: &str, x_desc: &str, x: (f64, f64), panels: Panels) -> Result<(), PlotError> {
    render_png(path, (1200, 1100), |root| {
        draw_panels(root, title, x_desc, x, panels)
    })
}

fn draw_panels(
    root: &Page,
    title: &str,
    x_desc: &str,
    x: (f64, f64),
    panels: Panels,
) -> Result<(), PlotError> {
    let (top, body) = root.split_vertically(50);
    top.titled(title, ("sans-serif", 24))?;
    for (area, (label, lines)) in body.split_evenly((3, 1)).iter().zip(panels) {
        let all = lines.iter().flat_map(|(_, _, p)| p.iter().map(|q| q.1));
        let (lo, hi) = all.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
        let pad = 0.08 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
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
    Ok(())
}

/// Plots the three GRF components in body weights against time, left, right and
/// total, one panel each (vertical, fore-aft, lateral).
pub fn plot_forces(path: &Path, rows: &[Outputs], title: &str) -> Result<(), PlotError> {
    plot_rows(path, &rows.iter().map(row).collect::<Vec<_>>(), title)
}

/// [`plot_forces`] of rows (as an FMU's outputs give them).
pub fn plot_rows(path: &Path, rows: &[Row], title: &str) -> Result<(), PlotError> {
    let (time, fz, fz_bw) = (column(&TIME), column(&FZ), column(&FZ_BW));
    let weight = rows
        .iter()
        .find(|r| r[fz] != 0.0)
        .map(|r| r[fz] / r[fz_bw])
        .ok_or("no forces to plot: the walker never stepped on")?;
    let t0 = rows.first().map_or(0.0, |r| r[time]);
    let t1 = rows.last().map_or(1.0, |r| r[time]);
    let panel = |label: &'static str, [left, right, total]: [&Variable; 3]| {
        let series = |c: usize, scale: f64| rows.iter().map(|r| (r[time], r[c] * scale)).collect::<Vec<_>>();
        let lines = vec![
            ("left".to_string(), BLUE, series(column(left), 1.0 / weight)),
            ("right".to_string(), RED, series(column(right), 1.0 / weight)),
            ("total".to_string(), BLACK, series(column(total), 1.0)),
        ];
        (label, lines)
    };
    let panels = [
        panel("vertical Fz (BW)", [&FZ_LEFT, &FZ_RIGHT, &FZ_BW]),
        panel("fore-aft Fx (BW)", [&FX_LEFT, &FX_RIGHT, &FX_BW]),
        panel("lateral Fy (BW)", [&FY_LEFT, &FY_RIGHT, &FY_BW]),
    ];
    draw_page(path, title, "time (s)", (t0, t1), panels)
}

/// The paper's Figure 5: a trial's measured stances against the fitted model's, in
/// body weights against the time from each touchdown, one panel per axis (vertical,
/// fore-aft, lateral). The model's right foot is its left mirrored.
pub fn plot_fit(
    path: &Path,
    measured: &[(walker3d::analysis::metrics::Foot, walker3d::measured::fit::Stance)],
    model: &walker3d::measured::fit::Stance,
    weight: f64,
    title: &str,
) -> Result<(), PlotError> {
    use walker3d::analysis::metrics::Foot;
    use walker3d::measured::fit::Stance;
    let mirrored = model.mirrored();
    let series = |s: &Stance, axis: usize| -> Vec<(f64, f64)> {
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
    let panel = |label: &'static str, axis: usize| {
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
        (label, lines)
    };
    let panels = [
        panel("vertical Fz (BW)", 2),
        panel("fore-aft Fx (BW)", 0),
        panel("lateral Fy (BW)", 1),
    ];
    draw_page(path, title, "time from touchdown (s)", (0.0, longest), panels)
}
