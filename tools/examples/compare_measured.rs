//! The model's ground reaction forces against a measured walk.
//!
//! Walks the default pedestrian (and the same one at step frequencies of 1.6 to
//! 2.2 Hz), lets it settle, and compares its per-foot GRF and load factors with the
//! BMClab force-plate walk `data/walk1.forces` (Marcos Duarte,
//! UFABC, CC-BY-4.0). Writes docs/figures/measured_vs_model.png (one stance of the
//! left foot, model and measurement, in body weights against time from touchdown)
//! and prints a markdown table of the metrics for docs/model.md.
//!
//!     cargo run --release --example compare_measured

use std::error::Error;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;
use walker3d::analysis::metrics::{Foot, FootSeries, ForceSeries, GaitMetrics, Stance, StanceMetrics};
use walker3d::measured::{data_dir, ForceRecord, MeasuredWalk, WALK1_PLATES};
use walker3d::{Params, Walker};

/// Walking time before the record starts, s, and the recorded time, s.
const SETTLE: f64 = 5.0;
const RECORD: f64 = 6.0;
/// Sample interval of the model's record, s.
const DT: f64 = 1e-3;

struct ModelRun {
    params: Params,
    speed: f64,
    series: ForceSeries,
    metrics: GaitMetrics,
}

fn walk_model(params: Params) -> Result<ModelRun, Box<dyn Error>> {
    let mut walker = Walker::new(params)?;
    let speed = walker.gait().speed;
    let mut series = ForceSeries {
        t0: f64::NAN,
        dt: DT,
        left: FootSeries::default(),
        right: FootSeries::default(),
    };
    walker.run(SETTLE + RECORD, DT, &mut |o| {
        if o.time < SETTLE - 0.5 * DT {
            return;
        }
        if series.t0.is_nan() {
            series.t0 = o.time;
        }
        for (foot, out) in [(&mut series.left, &o.left), (&mut series.right, &o.right)] {
            foot.force.push([out.grf.x, out.grf.y, out.grf.z]);
            foot.contact.push(out.contact);
        }
    })?;
    let metrics = GaitMetrics::compute(&series, params.weight())?;
    Ok(ModelRun {
        params,
        speed,
        series,
        metrics,
    })
}

type Curves = [Vec<(f64, f64)>; 3];

/// One stance's force in body weights against time from touchdown: vertical,
/// anterior-posterior, medio-lateral (mirrored in y if asked).
fn stance_curves(series: &ForceSeries, stance: &Stance, weight: f64, mirror_y: bool) -> Curves {
    let f = &series.foot(stance.foot).force[stance.first..=stance.last];
    let sign = if mirror_y { -1.0 } else { 1.0 };
    let mut out: Curves = Default::default();
    // Zero just before touchdown and just after liftoff, so the curves start and end
    // on the axis the way the force does.
    for v in out.iter_mut() {
        v.push((0.0, 0.0));
    }
    for (j, v) in f.iter().enumerate() {
        let t = (j as f64 + 0.5) * series.dt;
        out[0].push((t, v[2] / weight));
        out[1].push((t, v[0] / weight));
        out[2].push((t, sign * v[1] / weight));
    }
    let t_end = stance.duration(series.dt);
    for v in out.iter_mut() {
        v.push((t_end, 0.0));
    }
    out
}

fn last_stance(metrics: &GaitMetrics, foot: Foot) -> Option<&StanceMetrics> {
    metrics.stances.iter().rev().find(|s| s.stance.foot == foot)
}

fn plate_of(walk: &MeasuredWalk, s: &StanceMetrics) -> usize {
    walk.stances
        .iter()
        .find(|p| p.first == s.stance.first)
        .map_or(0, |p| p.plate)
}

fn draw_figure(
    path: &Path,
    model: &ModelRun,
    walk: &MeasuredWalk,
    measured: &GaitMetrics,
) -> Result<(), Box<dyn Error>> {
    let model_stance =
        last_stance(&model.metrics, Foot::Left).ok_or("the model walk has no complete left stance")?;
    let model_curves = stance_curves(&model.series, &model_stance.stance, model.params.weight(), false);
    let main = measured
        .stances
        .iter()
        .find(|s| s.stance.foot == Foot::Left)
        .ok_or("the measured walk has no complete left stance")?;
    let measured_curves = stance_curves(&walk.series, &main.stance, walk.body_weight, false);
    let others: Vec<(usize, Curves)> = measured
        .stances
        .iter()
        .filter(|s| s.stance.foot == Foot::Right)
        .map(|s| {
            (
                plate_of(walk, s),
                stance_curves(&walk.series, &s.stance, walk.body_weight, true),
            )
        })
        .collect();

    let root = BitMapBackend::new(path, (1200, 1500)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(90);
    title.draw(&Text::new(
        format!(
            "Ground reaction force of the left foot: model (defaults, f_step = {:.1} Hz) vs measured walk",
            model.params.f_step
        ),
        (30, 18),
        ("sans-serif", 26).into_font(),
    ))?;
    title.draw(&Text::new(
        format!(
            "measured: BMClab/BMC walk1.forces (M. Duarte, UFABC, CC-BY-4.0), {:.2} Hz, body weight {:.0} N; \
             model: m = {:.0} kg",
            measured.step_frequency, walk.body_weight, model.params.m
        ),
        (30, 56),
        ("sans-serif", 19).into_font().color(&RGBColor(70, 70, 70)),
    ))?;

    let model_color = RGBColor(31, 90, 180);
    let meas_color = RGBColor(200, 50, 30);
    let other_color = RGBColor(235, 150, 120);
    let panels = body.split_evenly((3, 1));
    let specs = [
        ("vertical  F_z", -0.05..1.3),
        ("anterior-posterior  F_x  (+ forward)", -0.25..0.25),
        (
            "medio-lateral  F_y  (+ to the walker's left; the left foot's medial side is −)",
            -0.1..0.08,
        ),
    ];
    let t_max = 0.72;
    let main_plate = plate_of(walk, main);
    for (k, (panel, (name, yr))) in panels.iter().zip(specs).enumerate() {
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 24))
            .margin(14)
            .margin_right(30)
            .x_label_area_size(55)
            .y_label_area_size(85)
            .build_cartesian_2d(0.0..t_max, yr)?;
        chart
            .configure_mesh()
            .x_desc("time from touchdown (s)")
            .y_desc("GRF / body weight")
            .label_style(("sans-serif", 19))
            .axis_desc_style(("sans-serif", 20))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw()?;
        chart.draw_series(LineSeries::new(
            vec![(0.0, 0.0), (t_max, 0.0)],
            BLACK.stroke_width(1),
        ))?;
        for (i, (_, c)) in others.iter().enumerate() {
            let s = chart.draw_series(DashedLineSeries::new(
                c[k].clone(),
                8,
                5,
                other_color.stroke_width(2),
            ))?;
            if i == 0 {
                let plates: Vec<String> = others.iter().map(|(p, _)| p.to_string()).collect();
                s.label(format!(
                    "measured, right foot (plates {}), F_y mirrored",
                    plates.join(", ")
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 30, y)], other_color.stroke_width(2))
                });
            }
        }
        chart
            .draw_series(LineSeries::new(
                measured_curves[k].clone(),
                meas_color.stroke_width(3),
            ))?
            .label(format!("measured, left foot (plate {main_plate})"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], meas_color.stroke_width(3)));
        chart
            .draw_series(LineSeries::new(
                model_curves[k].clone(),
                model_color.stroke_width(3),
            ))?
            .label("model, left foot")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], model_color.stroke_width(3)));
        // Legends where the curves are not: below the vertical force's plateau, above
        // the braking dip, above the (negative) medio-lateral force.
        let position = match k {
            0 => SeriesLabelPosition::LowerMiddle,
            1 => SeriesLabelPosition::UpperLeft,
            _ => SeriesLabelPosition::UpperMiddle,
        };
        chart
            .configure_series_labels()
            .position(position)
            .margin(12)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 18))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn pct(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

/// A per-stance metric: the mean, with the spread over stances when there are few.
fn per_stance(m: &GaitMetrics, f: impl Fn(&StanceMetrics) -> f64, digits: usize, spread: bool) -> String {
    let s = m.spread(f);
    if spread && s.max - s.min >= 0.5 * 10f64.powi(-(digits as i32)) {
        format!("{:.d$} ({:.d$}…{:.d$})", s.mean, s.min, s.max, d = digits)
    } else {
        format!("{:.d$}", s.mean, d = digits)
    }
}

fn metrics_row(label: &str, speed: &str, m: &GaitMetrics, spread: bool) -> String {
    let cells = [
        label.to_string(),
        format!("{:.3}", m.step_frequency),
        speed.to_string(),
        per_stance(m, |s| s.duration, 3, spread),
        pct(m.double_support_fraction),
        per_stance(m, |s| s.vertical_peaks.0, 3, spread),
        per_stance(m, |s| s.vertical_peaks.1, 3, spread),
        per_stance(m, |s| s.valley, 3, spread),
        per_stance(m, |s| s.braking, 3, spread),
        per_stance(m, |s| s.propulsion, 3, spread),
        per_stance(m, |s| s.lateral_peak, 3, spread),
        format!(
            "{:.3} / {:.3} / {:.3}",
            m.dlf_vertical[0], m.dlf_vertical[1], m.dlf_vertical[2]
        ),
        format!("{:.3}", m.dlf_lateral[0]),
        format!("{:.3}", m.dlf_longitudinal[0]),
        if m.lateral_alternates {
            "yes".into()
        } else {
            "no".into()
        },
    ];
    format!("| {} |", cells.join(" | "))
}

fn main() -> Result<(), Box<dyn Error>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the DejaVu font could not be registered")?;

    let path = data_dir::walk1_file(&data_dir::data_dir(None)?);
    let record = ForceRecord::read(&path).map_err(|e| {
        format!("the measured walk is needed ({e}); it is BMClab/BMC data/walk1.forces, see data/README.md")
    })?;
    let walk = record.walk(&WALK1_PLATES)?;
    let measured = walk.metrics()?;

    let defaults = Params::default();
    let mut runs: Vec<(f64, Result<ModelRun, String>)> = Vec::new();
    for f in [1.6, 1.8, 2.0, 2.2] {
        let params = Params {
            f_step: f,
            ..defaults
        };
        runs.push((f, walk_model(params).map_err(|e| e.to_string())));
    }
    let default_run = runs
        .iter()
        .find_map(|(f, r)| {
            if *f == defaults.f_step {
                r.as_ref().ok()
            } else {
                None
            }
        })
        .ok_or("the default pedestrian does not walk")?;

    let figure = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures/measured_vs_model.png");
    std::fs::create_dir_all(figure.parent().expect("a figure has a directory"))?;
    draw_figure(&figure, default_run, &walk, &measured)?;

    println!(
        "Model: walked {SETTLE} s to settle, then {RECORD} s recorded at {:.0} Hz; body weight m g; per-stance \
         values are means over the {} complete stances of both feet.",
        1.0 / DT,
        default_run.metrics.stances.len()
    );
    println!(
        "Measured: BMClab/BMC walk1.forces, plates {:?} in order {:?}; body weight {:.1} N estimated as the mean \
         total vertical force over the stride of samples {}..{}; per-stance values are the mean (min…max) of the \
         {} complete stances.\n",
        WALK1_PLATES,
        walk.stances.iter().map(|s| format!("{} ({})", s.plate, s.foot)).collect::<Vec<_>>(),
        walk.body_weight,
        walk.window.start,
        walk.window.end,
        measured.stances.len()
    );
    println!(
        "| walk | step freq. (Hz) | speed (m/s) | stance (s) | double support (% of cycle) | 1st vertical peak \
         (BW) | 2nd vertical peak (BW) | valley (BW) | braking (BW) | propulsion (BW) | medio-lateral peak (BW) \
         | DLF vertical at f / 2f / 3f | DLF lateral at f/2 | DLF longitudinal at f | lateral alternates |"
    );
    println!("|{}", "---|".repeat(15));
    for (f, run) in &runs {
        let label = if *f == defaults.f_step {
            format!("model, f_step {f:.1} Hz (defaults)")
        } else {
            format!("model, f_step {f:.1} Hz")
        };
        match run {
            Ok(r) => println!(
                "{}",
                metrics_row(&label, &format!("{:.3}", r.speed), &r.metrics, false)
            ),
            Err(e) => println!("| {label} | no gait: {e} |{}", " |".repeat(13)),
        }
    }
    println!(
        "{}",
        metrics_row(
            "measured, BMClab walk1 (computed here)",
            "≈1.19 ¹",
            &measured,
            true
        )
    );
    println!(
        "| measured, BMClab walk1 (data README) | ≈1.82 | ≈1.19 | 0.64 | ≈17 | 1.06…1.13 (both peaks) | | \
         0.81…0.84 | −0.15…−0.17 | +0.19…+0.21 | 0.04…0.08 | | | | |"
    );
    println!(
        "| measured walking at 1.8–2.0 Hz (model.md) | 1.8–2.0 | | 0.6–0.65 | 17–25 | 1.0–1.2 (both peaks) | | \
         0.7–0.9 | −0.15…−0.2 | ≈+0.2 | 0.04–0.08 | 0.15–0.4 at f (Sétra design 0.4) | 0.04–0.06 | | yes |"
    );
    println!(
        "\n¹ From the data's README; the forces alone do not give the speed.\n\
         DLFs: F_z = G (1 + Σ α_i sin(2π i f t + φ_i)), lateral at (i − ½) f, over whole gait cycles \
         ({} steps for the model, {} for the measured stride, which makes its DLFs one stride's).",
        default_run.metrics.window.steps, measured.window.steps
    );
    println!("\nFigure written to {}", figure.display());
    println!(
        "\nCaption: Ground reaction force of one stance of the left foot, in body weights against time from \
         touchdown: the model at its defaults (f_step = {:.1} Hz, blue) and a measured walk at {:.2} Hz (red: \
         the left foot on plate {}; dashed: the right foot's stances, medio-lateral force mirrored). Top: \
         vertical; middle: anterior-posterior (+ forward); bottom: medio-lateral (+ to the left). Measured data: \
         BMClab/BMC repository, file data/walk1.forces, Marcos Duarte, Laboratory of Biomechanics and Motor \
         Control, Federal University of ABC (UFABC), licensed CC-BY-4.0.",
        defaults.f_step,
        measured.step_frequency,
        plate_of(&walk, measured.stances.iter().find(|s| s.stance.foot == Foot::Left).expect("drawn above"))
    );
    Ok(())
}
