//! Results on disk: the outputs as CSV columns (named as the FMU's variables) and a
//! PNG of the ground reaction forces in body weights, as the source paper plots them.

use std::io::Write;
use std::path::Path;

use plotters::prelude::*;

use crate::walker::Outputs;

/// How long and how finely a main command walks, and where it writes
/// `forces.csv` and `forces.png`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunOptions {
    /// Simulated time, s.
    #[arg(long, default_value_t = 10.0)]
    pub duration: f64,
    /// Communication (output) step, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Folder for forces.csv and forces.png.
    #[arg(long, default_value = "target/walk")]
    pub out: std::path::PathBuf,
}

impl RunOptions {
    /// The number of steps, and the CSV and PNG paths.
    pub fn plan(&self) -> (usize, std::path::PathBuf, std::path::PathBuf) {
        let steps = (self.duration / self.dt).round() as usize;
        (steps, self.out.join("forces.csv"), self.out.join("forces.png"))
    }
}

/// Reads one value from the outputs.
pub type Read = fn(&Outputs) -> f64;

/// How each output column is read from the outputs, named as the FMU variables
/// (fmu.md), time first: the one mapping the CSV, the plots and the FMU's getters use.
pub const COLUMNS: [(&str, Read); 37] = [
    ("time", |o| o.time),
    ("Fx", |o| o.grf.x),
    ("Fy", |o| o.grf.y),
    ("Fz", |o| o.grf.z),
    ("Fx_bw", |o| o.grf_bw.x),
    ("Fy_bw", |o| o.grf_bw.y),
    ("Fz_bw", |o| o.grf_bw.z),
    ("Fx_left", |o| o.left.grf.x),
    ("Fy_left", |o| o.left.grf.y),
    ("Fz_left", |o| o.left.grf.z),
    ("Fx_right", |o| o.right.grf.x),
    ("Fy_right", |o| o.right.grf.y),
    ("Fz_right", |o| o.right.grf.z),
    ("px_left", |o| o.left.contact_point.x),
    ("py_left", |o| o.left.contact_point.y),
    ("px_right", |o| o.right.contact_point.x),
    ("py_right", |o| o.right.contact_point.y),
    ("contact_left", |o| if o.left.contact { 1.0 } else { 0.0 }),
    ("contact_right", |o| if o.right.contact { 1.0 } else { 0.0 }),
    ("com_x", |o| o.com.x),
    ("com_y", |o| o.com.y),
    ("com_z", |o| o.com.z),
    ("com_vx", |o| o.com_velocity.x),
    ("com_vy", |o| o.com_velocity.y),
    ("com_vz", |o| o.com_velocity.z),
    ("theta_left", |o| o.left.theta()),
    ("phi_left", |o| o.left.phi()),
    ("l_left", |o| o.left.length),
    ("theta_right", |o| o.right.theta()),
    ("phi_right", |o| o.right.phi()),
    ("l_right", |o| o.right.length),
    ("step_count", |o| o.step_count as f64),
    ("energy", |o| o.energy),
    ("damper_loss", |o| o.balance.damper_loss),
    ("push_work", |o| o.balance.push_work),
    ("deck_work", |o| o.balance.deck_work),
    ("liftoff_loss", |o| o.balance.liftoff_loss),
];

/// Output columns with their values.
pub fn columns(o: &Outputs) -> [(&'static str, f64); 37] {
    COLUMNS.map(|(name, read)| (name, read(o)))
}

/// One sample as the CSV holds it: the values of [`columns`], in its order.
pub type Row = [f64; 37];

/// The column names of [`columns`], time first.
pub fn column_names() -> [&'static str; 37] {
    COLUMNS.map(|(n, _)| n)
}

/// The position of column `name` in a [`Row`].
pub fn column(name: &str) -> usize {
    column_names()
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| panic!("no output column {name}"))
}

pub fn row(o: &Outputs) -> Row {
    columns(o).map(|(_, v)| v)
}

/// Writes the outputs as CSV with a header row; full precision (round-trip f64).
pub fn write_csv(path: &Path, rows: &[Outputs]) -> std::io::Result<()> {
    write_rows(path, &rows.iter().map(row).collect::<Vec<_>>())
}

/// Writes rows (as an FMU's outputs give them) as [`write_csv`] does.
pub fn write_rows(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", column_names().join(","))?;
    for row in rows {
        let values: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        writeln!(out, "{}", values.join(","))?;
    }
    out.flush()
}

/// Reads a CSV written by [`write_csv`]: the header and the rows of numbers.
pub fn read_csv(path: &Path) -> std::io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_owned)
        .collect();
    let bad = |e: std::num::ParseFloatError| std::io::Error::new(std::io::ErrorKind::InvalidData, e);
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.parse::<f64>().map_err(bad)).collect())
        .collect::<Result<_, _>>()?;
    Ok((header, rows))
}

fn register_font() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside the binary: no system fonts are needed.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

type PlotError = Box<dyn std::error::Error>;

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

/// The per-foot forces of uniformly sampled outputs, for [`crate::metrics`].
pub fn force_series(rows: &[Outputs]) -> crate::metrics::ForceSeries {
    force_series_of_rows(&rows.iter().map(row).collect::<Vec<_>>())
}

/// [`force_series`] of rows (as an FMU's outputs give them).
pub fn force_series_of_rows(rows: &[Row]) -> crate::metrics::ForceSeries {
    use crate::metrics::{FootSeries, ForceSeries};
    let time = column("time");
    let foot = |side: &str| {
        let [x, y, z] = ["x", "y", "z"].map(|a| column(&format!("F{a}_{side}")));
        let contact = column(&format!("contact_{side}"));
        FootSeries {
            force: rows.iter().map(|r| [r[x], r[y], r[z]]).collect(),
            contact: rows.iter().map(|r| r[contact] != 0.0).collect(),
        }
    };
    let dt = if rows.len() > 1 {
        rows[1][time] - rows[0][time]
    } else {
        0.0
    };
    ForceSeries {
        t0: rows.first().map_or(0.0, |r| r[time]),
        dt,
        left: foot("left"),
        right: foot("right"),
    }
}

/// The gait measures of rows sampled uniformly (the first second, where the walker
/// settles, left out), as the main commands print them.
pub fn summary(rows: &[Row], body_weight: f64) -> String {
    use crate::metrics::GaitMetrics;
    let time = column("time");
    let settled: Vec<Row> = rows.iter().filter(|r| r[time] >= 1.0).copied().collect();
    if settled.len() < 2 {
        return "  (no gait metrics: they leave out the first second, walk longer)".into();
    }
    let vx = column("com_vx");
    let speed = settled.iter().map(|r| r[vx]).sum::<f64>() / settled.len().max(1) as f64;
    match GaitMetrics::compute(&force_series_of_rows(&settled), body_weight) {
        Ok(m) => format!(
            "  mean speed {speed:.3} m/s\n\
             \x20 per foot (BW): vertical peaks {:.3} / {:.3}, valley {:.3}, braking {:.3}, propulsion {:.3}, lateral peak {:.3}\n\
             \x20 stance {:.3} s, double support {:.1} % of the gait cycle, step frequency {:.4} Hz\n\
             \x20 dynamic load factors: vertical {:.3} / {:.3} / {:.3} (1-3 f), lateral {:.3} (f/2)",
            m.vertical_peaks.0,
            m.vertical_peaks.1,
            m.valley,
            m.braking,
            m.propulsion,
            m.lateral_peak,
            m.stance_time,
            100.0 * m.double_support_fraction,
            m.step_frequency,
            m.dlf_vertical[0],
            m.dlf_vertical[1],
            m.dlf_vertical[2],
            m.dlf_lateral[0]
        ),
        Err(e) => format!("  (no gait metrics: {e})"),
    }
}
