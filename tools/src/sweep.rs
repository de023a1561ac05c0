//! `walker3d sweep` (issue 8): the source paper's parametric studies. One or two model
//! parameters, by their FMU names, take evenly spaced values; the others keep their
//! defaults or the values `--set` gives. At each point the model's periodic gait is
//! solved and its left foot's stance taken from touchdown to liftoff
//! (`walker3d::measured::fit::model_footfall`, the right foot's is its mirror image); the load
//! of the two footfalls repeated at the step frequency (`walker3d::analysis::footfall::Load`)
//! gives the point's metrics.
//!
//! # Grid
//! An axis NAME=FROM:TO:COUNT holds the values v_i = FROM + (TO − FROM) i / (COUNT − 1),
//! i = 0 … COUNT − 1, to 12 significant digits (the ends exact). A 2-D sweep's points are
//! in x-major order: point j has x_{j / n_y} and y_{j mod n_y}. Points are independent
//! and are evaluated in parallel; the result keeps the grid's order.
//!
//! # Metrics of a point (forces in body weights G = m g; `walker3d::analysis::metrics`)
//! * stance time = samples × dt from touchdown to liftoff; double support per step =
//!   stance time − 1 / f_step;
//! * first vertical peak = max F_z over the stance's first half, second = max over its
//!   second half, valley = min F_z between the two peaks' instants;
//! * braking = min F_x, propulsion = max F_x, lateral peak = max |F_y|, lateral mean =
//!   mean F_y of the left foot (negative: medial);
//! * load factors α = 2 |c_j| / G of the total force's Fourier coefficients at f, 2f, 3f
//!   (vertical, fore-aft) and f/2, 3f/2, 5f/2 (lateral); mean vertical force c_0 / G;
//! * the gait's speed, step length and step width.
//!
//! A point where the model has no gait (or whose parameters no walker can have) keeps
//! its place in the results with the error instead of the metrics.

use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rayon::prelude::*;
use walker3d::analysis::footfall::Load;
use walker3d::measured::fit::{model_footfall, Stance};
use walker3d::variables::{Access, Variable, VARIABLES};
use walker3d::walker::gait_solve::Effort;
use walker3d::Params;

use crate::options::{parse_setting, Setting, Value};
use crate::plot::PlotError;

/// A parametric study of the model: its footfall and load over one or two parameters.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepOptions {
    /// The swept parameter: NAME=FROM:TO:COUNT, COUNT evenly spaced values from FROM to
    /// TO, e.g. `--x k=15000:30000:7`. Any real model parameter by its FMU name (m, k,
    /// zeta, l0, R, alpha0, f_step, theta0, phi0, theta_dot0, phi_dot0, g).
    #[arg(long, value_name = "NAME=FROM:TO:COUNT", value_parser = parse_axis)]
    pub x: Axis,
    /// A second swept parameter, for a grid over both, e.g. `--y f_step=1.6:2.4:5`.
    #[arg(long, value_name = "NAME=FROM:TO:COUNT", value_parser = parse_axis)]
    pub y: Option<Axis>,
    /// A model parameter at another value than its default, e.g. `--set zeta=0.06`;
    /// repeat it for each (`walker3d walk --help` lists every name with its range).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    pub set: Vec<Setting>,
    /// Sampling interval of the stances, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Folder for sweep.csv and the figures.
    #[arg(long, default_value = "target/sweep")]
    pub out: PathBuf,
}

/// One swept parameter and its values.
#[derive(Clone, Debug)]
pub struct Axis {
    pub variable: &'static Variable,
    pub values: Vec<f64>,
}

impl Axis {
    /// `count` evenly spaced values of the real model parameter `name` from `from` to
    /// `to`, each in the parameter's range.
    pub fn new(name: &str, from: f64, to: f64, count: usize) -> Result<Axis, String> {
        let variable = VARIABLES
            .iter()
            .find(|v| v.name == name && matches!(v.access, Access::Model(_)))
            .ok_or_else(|| {
                let names: Vec<&str> = VARIABLES
                    .iter()
                    .filter(|v| matches!(v.access, Access::Model(_)))
                    .map(|v| v.name)
                    .collect();
                format!(
                    "no real model parameter is called {name:?}; they are {}",
                    names.join(", ")
                )
            })?;
        if count == 0 || count > 1000 {
            return Err(format!("{name}: the count must be 1 to 1000, not {count}"));
        }
        if count == 1 && from != to {
            return Err(format!(
                "{name}: one value from {from} to {to}? Give a count of 2 or more, or FROM = TO"
            ));
        }
        for x in [from, to] {
            variable.check(x).map_err(|e| e.to_string())?;
        }
        let values = (0..count)
            .map(|i| match i {
                0 => from,
                i if i == count - 1 => to,
                // To 12 significant digits: 1.8, not 1.6 + 0.2 = 1.8000000000000003.
                i => {
                    let x = from + (to - from) * i as f64 / (count - 1) as f64;
                    format!("{x:.11e}").parse().expect("a formatted number parses")
                }
            })
            .collect();
        Ok(Axis { variable, values })
    }

    pub fn name(&self) -> &'static str {
        self.variable.name
    }

    pub fn unit(&self) -> &'static str {
        self.variable.unit.unwrap_or("1")
    }

    /// The name with its unit, e.g. `k (N/m)`.
    pub fn label(&self) -> String {
        format!("{} ({})", self.name(), self.unit())
    }

    fn set(&self, params: &mut Params, value: f64) {
        match self.variable.access {
            Access::Model(field) => *field(params) = value,
            _ => unreachable!("an axis is made of model parameters only"),
        }
    }
}

/// Reads `NAME=FROM:TO:COUNT`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?}: expected NAME=FROM:TO:COUNT, e.g. k=15000:30000:7"))?;
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let [from, to, count] = parts[..] else {
        return Err(format!(
            "{text:?}: expected NAME=FROM:TO:COUNT (three numbers after the =), e.g. k=15000:30000:7"
        ));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|e| format!("{text:?}: {s:?} is no number: {e}"))
    };
    let count: usize = count
        .parse()
        .map_err(|e| format!("{text:?}: the count {count:?} is no whole number: {e}"))?;
    Axis::new(name.trim(), number(from)?, number(to)?, count)
}

/// The points of a sweep: one or two axes over a base parameter set.
#[derive(Clone, Debug)]
pub struct Grid {
    pub x: Axis,
    pub y: Option<Axis>,
    pub base: Params,
}

impl Grid {
    pub fn new(x: Axis, y: Option<Axis>, base: Params) -> Result<Grid, String> {
        if let Some(y) = &y {
            if y.name() == x.name() {
                return Err(format!(
                    "{} is swept twice: --x and --y need two parameters",
                    x.name()
                ));
            }
        }
        Ok(Grid { x, y, base })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.x.values.len() * self.y.as_ref().map_or(1, |y| y.values.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every point's swept values, x-major.
    pub fn coordinates(&self) -> Vec<(f64, Option<f64>)> {
        let ys: Vec<Option<f64>> = match &self.y {
            Some(y) => y.values.iter().map(|&v| Some(v)).collect(),
            None => vec![None],
        };
        self.x
            .values
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .collect()
    }

    /// The parameters at a point.
    pub fn params_at(&self, x: f64, y: Option<f64>) -> Params {
        let mut p = self.base;
        self.x.set(&mut p, x);
        if let (Some(axis), Some(y)) = (&self.y, y) {
            axis.set(&mut p, y);
        }
        p
    }
}

/// What the model does at a point where it walks.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub load: Load,
    /// The left foot's stance (N on the walker, every dt from touchdown).
    pub stance: Stance,
    /// The gait's speed (m/s), step length and width (m).
    pub speed: f64,
    pub step_length: f64,
    pub step_width: f64,
    /// Body weight m g, N.
    pub weight: f64,
}

/// One point of a sweep: its swept values and the model's outcome or why there is none.
#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub y: Option<f64>,
    pub result: Result<Outcome, String>,
}

/// The model's footfall and load with `params`, its stances sampled every `dt`.
pub fn evaluate(params: &Params, dt: f64) -> Result<Outcome, String> {
    params.validate().map_err(|e| e.to_string())?;
    let (stance, gait) = model_footfall(params, dt, &Effort::default()).map_err(|e| e.to_string())?;
    Ok(Outcome {
        load: stance.load(params.f_step, params.weight()),
        stance,
        speed: gait.speed,
        step_length: gait.step_length,
        step_width: gait.step_width,
        weight: params.weight(),
    })
}

/// Every point of `grid`, evaluated in parallel, in the grid's order.
pub fn sweep(grid: &Grid, dt: f64) -> Vec<Point> {
    grid.coordinates()
        .into_par_iter()
        .map(|(x, y)| Point {
            x,
            y,
            result: evaluate(&grid.params_at(x, y), dt),
        })
        .collect()
}

/// A reported quantity of a point: a CSV column.
pub struct Metric {
    pub name: &'static str,
    pub unit: &'static str,
    pub value: fn(&Outcome) -> f64,
}

impl Metric {
    pub fn label(&self) -> String {
        format!("{} ({})", self.name, self.unit)
    }
}

/// Every metric, in the CSV's order. The right foot's footfall is the left's mirror
/// image (the same numbers, the lateral mean negated), so one foot's is given.
pub const METRICS: &[Metric] = &[
    column("speed", "m/s", |o| o.speed),
    column("step_length", "m", |o| o.step_length),
    column("step_width", "m", |o| o.step_width),
    column("stance", "s", |o| o.load.left.duration),
    column("double_support", "s", |o| o.load.double_support),
    column("vertical_peak_1", "BW", |o| o.load.left.vertical_peaks.0),
    column("vertical_peak_2", "BW", |o| o.load.left.vertical_peaks.1),
    column("valley", "BW", |o| o.load.left.valley),
    column("braking", "BW", |o| o.load.left.braking),
    column("propulsion", "BW", |o| o.load.left.propulsion),
    column("lateral_peak", "BW", |o| o.load.left.lateral_peak),
    column("lateral_mean_left", "BW", |o| o.load.left.lateral_mean),
    column("dlf_vertical_f", "1", |o| o.load.dlf_vertical[0]),
    column("dlf_vertical_2f", "1", |o| o.load.dlf_vertical[1]),
    column("dlf_vertical_3f", "1", |o| o.load.dlf_vertical[2]),
    column("dlf_fore_aft_f", "1", |o| o.load.dlf_longitudinal[0]),
    column("dlf_fore_aft_2f", "1", |o| o.load.dlf_longitudinal[1]),
    column("dlf_fore_aft_3f", "1", |o| o.load.dlf_longitudinal[2]),
    column("dlf_lateral_0.5f", "1", |o| o.load.dlf_lateral[0]),
    column("dlf_lateral_1.5f", "1", |o| o.load.dlf_lateral[1]),
    column("dlf_lateral_2.5f", "1", |o| o.load.dlf_lateral[2]),
    column("mean_vertical", "BW", |o| o.load.mean_vertical),
];

const fn column(name: &'static str, unit: &'static str, value: fn(&Outcome) -> f64) -> Metric {
    Metric { name, unit, value }
}

/// The metric called `name`.
pub fn metric(name: &str) -> Option<&'static Metric> {
    METRICS.iter().find(|m| m.name == name)
}

/// The sweep as CSV: the swept values, every metric, and the error of a point without
/// a gait (empty where the model walks).
pub fn csv(grid: &Grid, points: &[Point]) -> String {
    let mut header = vec![grid.x.label()];
    header.extend(grid.y.as_ref().map(Axis::label));
    header.extend(METRICS.iter().map(Metric::label));
    header.push("error".into());
    let mut text = header.iter().map(|h| quoted(h)).collect::<Vec<_>>().join(",") + "\n";
    for p in points {
        let mut row = vec![format!("{}", p.x)];
        row.extend(p.y.map(|y| format!("{y}")));
        match &p.result {
            Ok(o) => {
                row.extend(METRICS.iter().map(|m| format!("{}", (m.value)(o))));
                row.push(String::new());
            }
            Err(e) => {
                row.extend(METRICS.iter().map(|_| String::new()));
                row.push(quoted(e));
            }
        }
        text += &(row.join(",") + "\n");
    }
    text
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn quoted(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The printed table: the swept values and the main metrics, or the error.
pub fn table(grid: &Grid, points: &[Point]) -> String {
    let mut text = format!("{:>14}", grid.x.label());
    if let Some(y) = &grid.y {
        text += &format!(" {:>14}", y.label());
    }
    text +=
        "  speed  stance   peaks 1 / 2 BW  valley  brake / push BW  lat peak  DLF z f / 2f / 3f  DLF y f/2\n";
    for p in points {
        text += &format!("{:>14}", shown(p.x));
        if let Some(y) = p.y {
            text += &format!(" {:>14}", shown(y));
        }
        match &p.result {
            Ok(o) => {
                let (l, f) = (&o.load.left, &o.load);
                text += &format!(
                    "  {:5.3}  {:6.3}   {:5.3} / {:5.3}   {:6.3}  {:6.3} / {:5.3}    {:6.4}  {:5.3} / {:5.3} / {:5.3}   {:6.4}\n",
                    o.speed,
                    l.duration,
                    l.vertical_peaks.0,
                    l.vertical_peaks.1,
                    l.valley,
                    l.braking,
                    l.propulsion,
                    l.lateral_peak,
                    f.dlf_vertical[0],
                    f.dlf_vertical[1],
                    f.dlf_vertical[2],
                    f.dlf_lateral[0]
                );
            }
            Err(e) => text += &format!("  no gait: {e}\n"),
        }
    }
    text
}

/// A swept value as a table shows it: without trailing float noise (nor a sign on 0).
fn shown(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// An axis tick's label.
fn tick(x: &f64) -> String {
    shown(*x)
}

/// The base parameters of the options: the defaults with the `--set` values, model
/// parameters only (a sweep walks on a still deck), none of them swept.
fn base_params(o: &SweepOptions) -> Result<Params, String> {
    let mut params = Params::default();
    let swept = |name: &str| name == o.x.name() || o.y.as_ref().is_some_and(|y| y.name() == name);
    for s in &o.set {
        let name = s.variable.name;
        if swept(name) {
            return Err(format!("{name} is swept; --set cannot also set it"));
        }
        match (s.variable.access, s.value) {
            (Access::Model(field), Value::Real(x)) => *field(&mut params) = x,
            (Access::Switch(field), Value::Boolean(b)) => *field(&mut params) = b,
            _ => {
                return Err(format!(
                    "{name} is no model parameter: a sweep walks the model on a still deck"
                ))
            }
        }
    }
    Ok(params)
}

/// Runs `walker3d sweep`: evaluates the grid, writes sweep.csv and the figures, prints
/// the table.
pub fn run(o: &SweepOptions) -> Result<(), Box<dyn std::error::Error>> {
    if !(o.dt.is_finite() && o.dt > 0.0 && o.dt <= 0.01) {
        return Err(format!("--dt {} s: the sampling interval must be in (0, 0.01] s", o.dt).into());
    }
    let grid = Grid::new(o.x.clone(), o.y.clone(), base_params(o)?)?;
    let clock = Instant::now();
    let points = sweep(&grid, o.dt);
    let seconds = clock.elapsed().as_secs_f64();
    std::fs::create_dir_all(&o.out)?;
    let csv_path = o.out.join("sweep.csv");
    std::fs::write(&csv_path, csv(&grid, &points))?;
    let title = format!("{}, {}", sweep_name(&grid), settings(&o.set));
    let figures = match &grid.y {
        None => {
            let (stances, metrics) = (o.out.join("stances.png"), o.out.join("metrics.png"));
            plot_stances(&stances, &grid, &points, &title)?;
            plot_metrics(&metrics, &grid, &points, &title)?;
            vec![stances, metrics]
        }
        Some(_) => {
            let maps = o.out.join("grid.png");
            plot_grid(&maps, &grid, &points, &title)?;
            vec![maps]
        }
    };
    print!("{}", table(&grid, &points));
    let failed = points.iter().filter(|p| p.result.is_err()).count();
    println!(
        "{} points ({failed} without a gait) in {seconds:.2} s on {} threads; {}",
        points.len(),
        rayon::current_num_threads(),
        settings(&o.set)
    );
    let names: Vec<String> = figures.iter().map(|p| p.display().to_string()).collect();
    println!("wrote {} and {}", csv_path.display(), names.join(", "));
    Ok(())
}

fn sweep_name(grid: &Grid) -> String {
    match &grid.y {
        None => format!("Sweep of {}", grid.x.name()),
        Some(y) => format!("Sweep of {} × {}", grid.x.name(), y.name()),
    }
}

/// The settings that differ from the defaults, as a title says them.
fn settings(set: &[Setting]) -> String {
    if set.is_empty() {
        return "others at the defaults".into();
    }
    let each: Vec<String> = set
        .iter()
        .map(|s| match s.value {
            Value::Real(x) => format!("{} = {x}", s.variable.name),
            Value::Boolean(b) => format!("{} = {b}", s.variable.name),
        })
        .collect();
    format!("others at the defaults but {}", each.join(", "))
}

/// A colour of the perceptual map (viridis, five anchors) at `s` in [0, 1].
fn viridis(s: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    interpolate(&ANCHORS, s)
}

/// A colour for the i-th of n curves: plasma from dark blue to orange (its pale end left
/// out, which a white page would hide).
fn curve_colour(i: usize, n: usize) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (13, 8, 135),
        (126, 3, 168),
        (204, 71, 120),
        (248, 149, 64),
        (240, 249, 33),
    ];
    let s = if n < 2 { 0.0 } else { i as f64 / (n - 1) as f64 };
    interpolate(&ANCHORS, 0.8 * s)
}

fn interpolate(anchors: &[(u8, u8, u8)], s: f64) -> RGBColor {
    let t = s.clamp(0.0, 1.0) * (anchors.len() - 1) as f64;
    let i = (t.floor() as usize).min(anchors.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 * (1.0 - f) + b as f64 * f).round() as u8;
    let (a, b) = (anchors[i], anchors[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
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

/// The paper's Figures 6 and 7: one stance's vertical, fore-aft and lateral force
/// against the time from touchdown, a curve per swept value.
pub fn plot_stances(path: &Path, grid: &Grid, points: &[Point], title: &str) -> Result<(), PlotError> {
    render(
        path,
        (1000, 1000),
        &format!("{title}: the left foot's stance"),
        |body, foot| draw_stances(body, foot, grid, points),
    )
}

fn draw_stances(body: &Area, foot: &Area, grid: &Grid, points: &[Point]) -> Result<(), PlotError> {
    let walked: Vec<(usize, &Point, &Outcome)> = points
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.result.as_ref().ok().map(|o| (i, p, o)))
        .collect();
    let longest = walked
        .iter()
        .map(|(_, _, o)| o.stance.duration())
        .fold(0.1, f64::max);
    let axes = [
        (2, "vertical Fz (BW)"),
        (0, "fore-aft Fx (BW)"),
        (1, "lateral Fy (BW)"),
    ];
    let mut entries: Vec<Entry> = vec![(format!("{}:", grid.x.label()), None)];
    entries.extend(
        walked
            .iter()
            .map(|&(i, p, _)| (shown(p.x), Some(curve_colour(i, points.len())))),
    );
    let rows = legend_row(body, &entries, 14, false)?;
    let (legend, panels) = body.split_vertically(rows * 20 + 6);
    legend_row(&legend, &entries, 14, true)?;
    for (area, (axis, label)) in panels.split_evenly((3, 1)).iter().zip(axes) {
        let series = |o: &Outcome| -> Vec<(f64, f64)> {
            o.stance
                .force
                .iter()
                .enumerate()
                .map(|(i, f)| (i as f64 * o.stance.dt, f[axis] / o.weight))
                .collect()
        };
        let everything: Vec<(f64, f64)> = walked.iter().flat_map(|(_, _, o)| series(o)).collect();
        let (lo, hi) = span(everything.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..longest, lo..hi)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(BLACK.mix(0.12))
            .x_desc("time from touchdown (s)")
            .y_desc(label)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()?;
        for &(i, _, o) in &walked {
            let colour = curve_colour(i, points.len());
            chart.draw_series(LineSeries::new(series(o), colour.stroke_width(2)))?;
        }
    }
    note_failures(foot, grid, points)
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

/// The paper's Figures 13 and 14 (a 2-D sweep): heat maps of the first vertical peak,
/// the valley, the stance time, the lateral peak, the vertical load factor at f and the
/// speed over the grid, each cell coloured from its panel's lowest (dark) to highest
/// (yellow) value and labelled with it.
pub fn plot_grid(path: &Path, grid: &Grid, points: &[Point], title: &str) -> Result<(), PlotError> {
    let y_axis = grid.y.as_ref().ok_or("a grid plot needs two swept parameters")?;
    render(path, (1200, 950), title, |body, foot| {
        draw_grid(body, foot, grid, y_axis, points)
    })
}

fn draw_grid(
    body: &Area,
    foot: &Area,
    grid: &Grid,
    y_axis: &Axis,
    points: &[Point],
) -> Result<(), PlotError> {
    let maps = [
        ("vertical_peak_1", "first vertical peak (BW)"),
        ("valley", "valley (BW)"),
        ("stance", "stance time (s)"),
        ("lateral_peak", "lateral peak (BW)"),
        ("dlf_vertical_f", "vertical load factor at f"),
        ("speed", "speed (m/s)"),
    ];
    let cell = |values: &[f64]| -> f64 {
        if values.len() < 2 {
            values[0].abs().max(1.0) * 0.1
        } else {
            (values[values.len() - 1] - values[0]) / (values.len() - 1) as f64
        }
    };
    let (dx, dy) = (cell(&grid.x.values), cell(&y_axis.values));
    let bounds = |values: &[f64], d: f64| {
        let (a, b) = (values[0] - d / 2.0, values[values.len() - 1] + d / 2.0);
        (a.min(b), a.max(b))
    };
    let ((x0, x1), (y0, y1)) = (bounds(&grid.x.values, dx), bounds(&y_axis.values, dy));
    for (area, (name, label)) in body.split_evenly((2, 3)).iter().zip(maps) {
        let m = metric(name).expect("the maps name metrics of the table");
        let walked = points.iter().filter_map(|p| p.result.as_ref().ok().map(m.value));
        let (lo, hi) = walked.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let mut chart = ChartBuilder::on(area)
            .caption(
                if lo <= hi {
                    format!("{label}: {} to {}", shown(round3(lo)), shown(round3(hi)))
                } else {
                    format!("{label}: no point walks")
                },
                ("sans-serif", 15),
            )
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(52)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .bold_line_style(BLACK.mix(0.12))
            .disable_mesh()
            .x_desc(grid.x.label())
            .y_desc(y_axis.label())
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        for p in points {
            let (x, y) = (p.x, p.y.expect("a 2-D sweep's point has a y"));
            let corners = [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)];
            let centre = Pos::new(HPos::Center, VPos::Center);
            match p.result.as_ref().map(m.value) {
                Ok(v) => {
                    let s = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                    let fill = viridis(s);
                    chart.draw_series(std::iter::once(Rectangle::new(corners, fill.filled())))?;
                    let ink = if s > 0.55 { BLACK } else { WHITE };
                    let style = ("sans-serif", 12).into_font().color(&ink).pos(centre);
                    chart.draw_series(std::iter::once(Text::new(format!("{v:.3}"), (x, y), style)))?;
                }
                Err(_) => {
                    chart.draw_series(std::iter::once(Rectangle::new(
                        corners,
                        RGBColor(215, 215, 215).filled(),
                    )))?;
                    let style = ("sans-serif", 12).into_font().color(&BLACK).pos(centre);
                    chart.draw_series(std::iter::once(Text::new("no gait", (x, y), style)))?;
                }
            }
        }
    }
    note_failures(foot, grid, points)
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_holds_its_ends_exactly_and_bad_axes_are_refused_by_name() {
        let a = parse_axis("f_step=1.6:2.2:7").unwrap();
        assert_eq!(a.values.len(), 7);
        assert_eq!((a.values[0], a.values[6]), (1.6, 2.2));
        // Evenly spaced: measured equal to 2.2e-16.
        for w in a.values.windows(2) {
            assert!((w[1] - w[0] - 0.1).abs() < 1e-14, "{:?}", a.values);
        }
        // Interior values to 12 significant digits: 1.6 + 0.2 alone is 1.8000000000000003.
        assert_eq!(parse_axis("f_step=1.6:2.4:5").unwrap().values[1], 1.8);
        assert_eq!(parse_axis("k=15000:30000:7").unwrap().values[3], 22500.0);
        assert!(parse_axis("k=15000:30000").unwrap_err().contains("FROM:TO:COUNT"));
        assert!(parse_axis("kk=1:2:3")
            .unwrap_err()
            .contains("no real model parameter"));
        assert!(parse_axis("push_off=0:1:2")
            .unwrap_err()
            .contains("no real model parameter"));
        assert!(parse_axis("x0=0:1:2")
            .unwrap_err()
            .contains("no real model parameter"));
        let e = parse_axis("k=-5:30000:3").unwrap_err();
        assert!(e.contains('k') && e.contains("range"), "{e}");
        assert!(parse_axis("k=1e4:2e4:0").unwrap_err().contains("count"));
        assert!(parse_axis("k=1e4:2e4:1").unwrap_err().contains("count"));
        assert_eq!(parse_axis("k=2e4:2e4:1").unwrap().values, vec![2e4]);
        assert!(parse_axis("k=1e4:two:3").unwrap_err().contains("no number"));
    }

    #[test]
    fn csv_fields_with_commas_are_quoted() {
        assert_eq!(quoted("a, \"b\""), "\"a, \"\"b\"\"\"");
        assert_eq!(quoted("plain"), "plain");
    }
}
