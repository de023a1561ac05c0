//! `walker3d correlate`: Pearson correlations between the quantities of the fitted
//! trials (the source paper's Figures 11 and 12), read from the `fits.json` that
//! `walker3d fit` writes.
//!
//! For a pair of quantities (x, y) over the n fits that have both,
//!
//! ```text
//! r = Σ (x_i − x̄)(y_i − ȳ) / sqrt(Σ (x_i − x̄)² Σ (y_i − ȳ)²)
//! t = r sqrt((n − 2) / (1 − r²))            (Student's t, n − 2 degrees of freedom)
//! p = 2 P(T_{n−2} > |t|) = I_{(n−2)/((n−2)+t²)}((n − 2)/2, 1/2)
//! ```
//!
//! the two-sided p-value of the null hypothesis of no correlation, with I the
//! regularised incomplete beta function (statrs' Student t). |r| = 1 gives p = 0. r is
//! undefined where either quantity is constant over the fits, or where fewer than 3
//! fits have both: it is then reported as undefined, never as a NaN.
//!
//! The paper's ten quantities are the walking speed, step frequency and step length,
//! k, ζ, α0, the initial 2D and 3D angles θ0, φ0 and angular velocities θ̇0, φ̇0. θ0
//! and φ0 enter this model only through sin θ0 sin φ0 (docs/model.md §7; the fits hold
//! θ0 at 0.04 rad and fit φ0), so the one identifiable lateral quantity, the apex
//! lateral offset l sin θ0 sin φ0 (`gait.lateral_offset`), stands in for the two
//! angles: nine quantities by default ([`DEFAULT_QUANTITIES`]; every name in
//! [`QUANTITIES`]).

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde_json::Value;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Where a quantity is read in a fit of fits.json.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    /// `measured.<field>` (null where the trial does not know it).
    Measured(&'static str),
    /// `parameters`, the [name, value] of the FMU variable.
    Parameter(&'static str),
    /// `gait.<field>`: what the fitted model's periodic solve determines.
    Gait(&'static str),
}

/// A quantity that can be correlated.
#[derive(Clone, Copy, Debug)]
pub struct Quantity {
    /// Its name on the command line and in correlations.csv.
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    source: Source,
}

const fn quantity(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    source: Source,
) -> Quantity {
    Quantity {
        name,
        unit,
        description,
        source,
    }
}

/// Every quantity `--quantities` can name.
pub const QUANTITIES: [Quantity; 15] = [
    quantity(
        "speed",
        "m/s",
        "walking speed, measured (measured.speed)",
        Source::Measured("speed"),
    ),
    quantity(
        "step_frequency",
        "Hz",
        "step frequency, measured (measured.step_frequency)",
        Source::Measured("step_frequency"),
    ),
    quantity(
        "step_length",
        "m",
        "step length, measured speed / step frequency (measured.step_length)",
        Source::Measured("step_length"),
    ),
    quantity("k", "N/m", "leg stiffness, fitted", Source::Parameter("k")),
    quantity("zeta", "1", "damping ratio, fitted", Source::Parameter("zeta")),
    quantity(
        "alpha0",
        "rad",
        "impact angle, fitted",
        Source::Parameter("alpha0"),
    ),
    quantity(
        "lateral_offset",
        "m",
        "apex lateral offset l sin theta0 sin phi0 (gait.lateral_offset): stands in for theta0 and phi0",
        Source::Gait("lateral_offset"),
    ),
    quantity(
        "theta_dot0",
        "rad/s",
        "initial 2D angular velocity, from the periodic solve (gait.theta_dot0)",
        Source::Gait("theta_dot0"),
    ),
    quantity(
        "phi_dot0",
        "rad/s",
        "initial 3D angular velocity, from the periodic solve (gait.phi_dot0)",
        Source::Gait("phi_dot0"),
    ),
    quantity(
        "theta0",
        "rad",
        "2D angle at the solved apex (gait.theta0): not identifiable, only lateral_offset is",
        Source::Gait("theta0"),
    ),
    quantity(
        "phi0",
        "rad",
        "3D angle at the solved apex (gait.phi0): not identifiable, only lateral_offset is",
        Source::Gait("phi0"),
    ),
    quantity("l0", "m", "leg rest length, fitted", Source::Parameter("l0")),
    quantity("R", "m", "foot radius, fitted", Source::Parameter("R")),
    quantity(
        "mass",
        "kg",
        "body mass, measured (measured.mass)",
        Source::Measured("mass"),
    ),
    quantity(
        "model_speed",
        "m/s",
        "the fitted model's walking speed (gait.speed), against the measured speed",
        Source::Gait("speed"),
    ),
];

/// The paper's ten quantities, with the lateral offset for θ0 and φ0.
pub const DEFAULT_QUANTITIES: [&str; 9] = [
    "speed",
    "step_frequency",
    "step_length",
    "k",
    "zeta",
    "alpha0",
    "lateral_offset",
    "theta_dot0",
    "phi_dot0",
];

/// The paper's correlations (its Figure 12 and text), by our names; `None` where a
/// paper quantity has no identifiable counterpart here.
const PAPER: [(&str, &str, Option<f64>); 10] = [
    ("speed", "step_frequency", Some(0.79)),
    ("speed", "step_length", Some(0.63)),
    ("speed", "k", Some(0.33)),
    ("speed", "alpha0", Some(-0.40)),
    ("step_frequency", "k", Some(0.597)),
    ("step_frequency", "theta_dot0", Some(0.338)),
    ("alpha0", "step_frequency", Some(-0.469)),
    ("alpha0", "theta0", Some(0.394)),
    ("alpha0", "phi0", Some(-0.306)),
    ("alpha0", "zeta", Some(-0.372)),
];

const CITATION: &str =
    "Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0; \
     BMClab walk1 (Marcos Duarte, UFABC), CC-BY-4.0.";

fn quantity_parser() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        QUANTITIES
            .iter()
            .map(|q| clap::builder::PossibleValue::new(q.name).help(q.description)),
    )
}

/// Options of `walker3d correlate`.
#[derive(clap::Args, Debug)]
pub struct CorrelateOptions {
    /// The fits, as `walker3d fit` writes them.
    #[arg(long, default_value = "target/fit/fits.json")]
    pub fits: PathBuf,
    /// The quantities to correlate, comma-separated (the default: the paper's ten, with
    /// the identifiable lateral_offset for its theta0 and phi0).
    #[arg(long, value_delimiter = ',', value_parser = quantity_parser(),
          default_values_t = DEFAULT_QUANTITIES.map(String::from))]
    pub quantities: Vec<String>,
    /// Folder for correlations.csv, heatmap.png and scatter_matrix.png.
    #[arg(long, default_value = "target/correlate")]
    pub out: PathBuf,
}

/// Why a correlation has no value.
#[derive(Clone, Debug, PartialEq)]
pub enum Undefined {
    /// Fewer than 3 fits have both quantities.
    TooFew(usize),
    /// A quantity takes one value over the fits (given): r is 0/0.
    Constant(&'static str, f64),
}

/// Pearson's r and its two-sided p-value over n pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pearson {
    pub n: usize,
    pub r: f64,
    pub p: f64,
}

/// Pearson's r of x and y (the same length), and its p-value ([`p_value`]).
pub fn pearson(x: &[f64], y: &[f64]) -> Result<Pearson, Undefined> {
    let n = x.len();
    assert_eq!(n, y.len(), "paired samples");
    if n < 3 {
        return Err(Undefined::TooFew(n));
    }
    // Exactly one value, tested as such: the centred sums of a constant need not be
    // exactly 0 (its mean is rounded), and r would be rounding noise.
    for (side, v) in [("x", x), ("y", y)] {
        if v.iter().all(|a| *a == v[0]) {
            return Err(Undefined::Constant(side, v[0]));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    // Rounding can put |r| a hair above 1.
    let r = (sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0);
    Ok(Pearson {
        n,
        r,
        p: p_value(r, n),
    })
}

/// The two-sided p-value of r over n ≥ 3 pairs: Student's t with n − 2 degrees of
/// freedom at t = r sqrt((n − 2)/(1 − r²)).
pub fn p_value(r: f64, n: usize) -> f64 {
    let dof = (n - 2) as f64;
    let one_minus_r2 = (1.0 - r) * (1.0 + r);
    if one_minus_r2 <= 0.0 {
        return 0.0;
    }
    let t = r.abs() * (dof / one_minus_r2).sqrt();
    let student = StudentsT::new(0.0, 1.0, dof).expect("n - 2 >= 1 degrees of freedom");
    2.0 * student.sf(t)
}

/// The fits of a fits.json as the correlation sees them: per fit its trial and every
/// asked quantity's value (`None` where the trial does not know it), and the fits
/// skipped for having no gait.
#[derive(Debug)]
pub struct Table {
    pub trials: Vec<String>,
    pub quantities: Vec<Quantity>,
    /// `values[q][fit]`.
    pub values: Vec<Vec<Option<f64>>>,
    pub skipped: Vec<String>,
}

/// The quantity of a name.
pub fn quantity_named(name: &str) -> Result<Quantity, String> {
    QUANTITIES
        .iter()
        .find(|q| q.name == name)
        .copied()
        .ok_or_else(|| {
            let names: Vec<_> = QUANTITIES.iter().map(|q| q.name).collect();
            format!(
                "unknown quantity `{name}`: the quantities are {}",
                names.join(", ")
            )
        })
}

/// Reads `names` out of the text of a fits.json (`origin` names it in errors).
pub fn read_table(text: &str, origin: &str, names: &[String]) -> Result<Table, String> {
    let mut quantities = Vec::new();
    for name in names {
        let q = quantity_named(name)?;
        if quantities.iter().any(|o: &Quantity| o.name == q.name) {
            return Err(format!("quantity `{name}` is asked for twice"));
        }
        quantities.push(q);
    }
    if quantities.len() < 2 {
        return Err("a correlation needs at least two quantities".into());
    }
    let fits = crate::calibrate::fits_in(text, origin)?;
    let mut table = Table {
        trials: Vec::new(),
        quantities: quantities.clone(),
        values: vec![Vec::new(); quantities.len()],
        skipped: Vec::new(),
    };
    for (i, (trial, fit)) in fits.into_iter().enumerate() {
        let at = |what: &str| format!("{origin}: {trial} (fit #{}): {what}", i + 1);
        let gait = fit.get("gait").ok_or_else(|| {
            at("has no `gait` field: the file was written by an older `walker3d fit`; fit again")
        })?;
        if gait.is_null() {
            table.skipped.push(trial);
            continue;
        }
        for (q, column) in quantities.iter().zip(&mut table.values) {
            let value = match q.source {
                Source::Measured(field) => {
                    let v = fit
                        .get("measured")
                        .and_then(|m| m.get(field))
                        .ok_or_else(|| at(&format!("no measured.{field}")))?;
                    if v.is_null() {
                        None
                    } else {
                        Some(
                            v.as_f64()
                                .ok_or_else(|| at(&format!("measured.{field} is not a number")))?,
                        )
                    }
                }
                Source::Parameter(name) => Some(parameter(&fit, name).ok_or_else(|| {
                    at(&format!(
                        "no numeric parameter `{name}` in `parameters` ([name, value] pairs)"
                    ))
                })?),
                Source::Gait(field) => Some(
                    gait.get(field)
                        .and_then(Value::as_f64)
                        .ok_or_else(|| at(&format!("no numeric gait.{field}")))?,
                ),
            };
            column.push(value);
        }
        table.trials.push(trial);
    }
    if table.trials.len() < 3 {
        return Err(format!(
            "{origin}: {} fits with a gait ({} without), and a correlation needs at least 3",
            table.trials.len(),
            table.skipped.len()
        ));
    }
    Ok(table)
}

fn parameter(fit: &Value, name: &str) -> Option<f64> {
    fit.get("parameters")?.as_array()?.iter().find_map(|pair| {
        let pair = pair.as_array()?;
        (pair.first()?.as_str()? == name)
            .then(|| pair.get(1)?.as_f64())
            .flatten()
    })
}

impl Table {
    /// The fits that know both quantities, as paired samples.
    pub fn paired(&self, a: usize, b: usize) -> (Vec<f64>, Vec<f64>) {
        self.values[a]
            .iter()
            .zip(&self.values[b])
            .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
            .unzip()
    }

    /// Every pair's correlation, `[a][b]`.
    pub fn correlations(&self) -> Vec<Vec<Result<Pearson, Undefined>>> {
        let count = self.quantities.len();
        (0..count)
            .map(|a| {
                (0..count)
                    .map(|b| {
                        let (x, y) = self.paired(a, b);
                        pearson(&x, &y)
                    })
                    .collect()
            })
            .collect()
    }
}

/// Says why a pair is undefined, naming the quantity.
fn why(undefined: &Undefined, a: &Quantity, b: &Quantity) -> String {
    match undefined {
        Undefined::TooFew(n) => format!("only {n} fits have both {} and {}", a.name, b.name),
        Undefined::Constant(side, value) => {
            let q = if *side == "x" { a } else { b };
            format!("{} is constant ({value} {}) over these fits", q.name, q.unit)
        }
    }
}

/// Runs `walker3d correlate`.
pub fn run(o: &CorrelateOptions) -> Result<(), Box<dyn std::error::Error>> {
    let origin = o.fits.display().to_string();
    let text = std::fs::read_to_string(&o.fits)
        .map_err(|e| format!("cannot read {origin} ({e}): make it with `walker3d fit`"))?;
    let table = read_table(&text, &origin, &o.quantities)?;
    let qs = &table.quantities;
    let matrix = table.correlations();
    for trial in &table.skipped {
        println!("note: {trial} skipped: its fitted model has no periodic gait (gait null)");
    }
    println!(
        "Pearson correlations over {} fitted trials of {origin} (pairs over the fits that know both)",
        table.trials.len()
    );
    if qs.iter().any(|q| q.name == "lateral_offset") {
        println!(
            "note: theta0 and phi0 enter the model only through l sin theta0 sin phi0 (docs/model.md §7): \
             lateral_offset stands in for the two angles"
        );
    }
    let mut reported = Vec::new();
    for (a, row) in matrix.iter().enumerate() {
        if let Err(u @ Undefined::Constant(..)) = &row[a] {
            println!(
                "note: r with {} is undefined: {}",
                qs[a].name,
                why(u, &qs[a], &qs[a])
            );
            reported.push(a);
        }
    }
    for (a, row) in matrix.iter().enumerate() {
        for (b, c) in row.iter().enumerate().skip(a + 1) {
            if let Err(u) = c {
                let constant = |i| reported.contains(&i);
                if !(constant(a) || constant(b)) {
                    println!(
                        "note: r of {} and {} is undefined: {}",
                        qs[a].name,
                        qs[b].name,
                        why(u, &qs[a], &qs[b])
                    );
                }
            }
        }
    }
    std::fs::create_dir_all(&o.out)?;
    let csv = o.out.join("correlations.csv");
    std::fs::write(&csv, csv_text(&table, &matrix))?;
    print_matrices(&table, &matrix);
    print_paper(&table, &matrix);
    let heat = o.out.join("heatmap.png");
    let scatter = o.out.join("scatter_matrix.png");
    let caption = format!("{} fitted trials. {CITATION}", table.trials.len());
    plot_heatmap(&heat, qs, &matrix, &caption)?;
    plot_scatter_matrix(&scatter, &table, &matrix, &caption)?;
    println!(
        "wrote {}, {} and {}",
        csv.display(),
        heat.display(),
        scatter.display()
    );
    println!("{CITATION}");
    Ok(())
}

/// One row per pair: a, b, n, r, p (`undefined` for r and p where r is).
fn csv_text(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) -> String {
    let mut out = String::from("a,b,n,r,p\n");
    let qs = &table.quantities;
    for (a, row) in matrix.iter().enumerate() {
        for (b, c) in row.iter().enumerate().skip(a + 1) {
            let line = match c {
                Ok(c) => format!("{},{},{},{:e},{:e}\n", qs[a].name, qs[b].name, c.n, c.r, c.p),
                Err(_) => {
                    let n = table.paired(a, b).0.len();
                    format!("{},{},{n},undefined,undefined\n", qs[a].name, qs[b].name)
                }
            };
            out += &line;
        }
    }
    out
}

fn print_matrices(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) {
    let qs = &table.quantities;
    for (title, value) in [
        (
            "r (* p < 0.05)",
            (|c: &Pearson| format!("{}{}", fixed(c.r, 3), if c.p < 0.05 { "*" } else { " " }))
                as fn(&Pearson) -> String,
        ),
        ("p (two-sided)", |c: &Pearson| format!("{} ", p_text(c.p))),
    ] {
        println!("\n{title}");
        print!("{:<19}", "");
        for i in 0..qs.len() - 1 {
            print!("{:>8}", format!("{} ", i + 1));
        }
        println!();
        for (a, row) in matrix.iter().enumerate() {
            print!("{:>2} {:<16}", a + 1, qs[a].name);
            for c in &row[..a] {
                print!("{:>8}", c.as_ref().map_or("undef. ".to_string(), value));
            }
            println!();
        }
    }
}

/// r to `digits` decimals, without a "−0.000".
fn fixed(r: f64, digits: usize) -> String {
    let s = format!("{r:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A p-value in a table column: four decimals, or two digits where smaller.
fn p_text(p: f64) -> String {
    if p >= 1e-4 {
        format!("{p:.4}")
    } else {
        format!("{p:.0e}")
    }
}

fn print_paper(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) {
    let index = |name: &str| table.quantities.iter().position(|q| q.name == name);
    println!("\nthe paper's correlations beside ours");
    println!("{:<30} {:>7} {:>8} {:>9}  ", "pair", "paper r", "our r", "our p");
    for (a, b, paper) in PAPER {
        let pair = format!("{a} – {b}");
        let paper = paper.map_or("-".into(), |r| format!("{r:.3}"));
        let ours = match (index(a), index(b)) {
            _ if [a, b].iter().any(|q| ["theta0", "phi0"].contains(q)) => {
                "not identifiable here: theta0 and phi0 set only l sin theta0 sin phi0 (see lateral_offset)"
                    .to_string()
            }
            (Some(i), Some(j)) => match &matrix[i][j] {
                Ok(c) => {
                    let remark = match [a, b] {
                        _ if [a, b].contains(&"alpha0") => "  (alpha0 trades off with l0 and R)",
                        _ if [a, b].contains(&"zeta") => "  (zeta at its bound 0 in most fits)",
                        _ => "",
                    };
                    format!("{:>8} {:>9}{remark}", fixed(c.r, 3), p_text(c.p))
                }
                Err(u) => format!(
                    "undefined: {}",
                    why(u, &table.quantities[i], &table.quantities[j])
                ),
            },
            _ => "not among --quantities".to_string(),
        };
        println!("{pair:<30} {paper:>7} {ours}");
    }
}

/// A diverging colour for r: blue at −1, white at 0, red at +1.
fn colour(r: f64) -> RGBColor {
    let s = r.clamp(-1.0, 1.0).abs();
    let mix = |full: f64| (255.0 + (full - 255.0) * s).round() as u8;
    if r >= 0.0 {
        RGBColor(mix(178.0), mix(24.0), mix(43.0))
    } else {
        RGBColor(mix(33.0), mix(102.0), mix(172.0))
    }
}

fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

/// The paper's Figure 12: r of every pair as a colour, with its value (and a star
/// where p < 0.05) in the cell.
fn plot_heatmap(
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

/// A short tick label: three significant digits, no trailing zeros, thousands as k.
fn tick(v: f64) -> String {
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
fn plot_scatter_matrix(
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn t_of(r: f64, n: usize) -> f64 {
        r * ((n as f64 - 2.0) / (1.0 - r * r)).sqrt()
    }

    #[test]
    fn three_pairs_give_r_and_the_one_degree_of_freedom_p() {
        // Centred x (−1, 0, 1) and y (−1, 1, 0): Σxy = 1, Σx² = Σy² = 2, so r = 1/2.
        let c = pearson(&[0.0, 1.0, 2.0], &[0.0, 2.0, 1.0]).unwrap();
        assert!((c.r - 0.5).abs() < 1e-14, "{}", c.r); // measured 1.1e-16
                                                       // With 1 degree of freedom, Student's t is Cauchy: p = 1 − (2/π) atan|t|.
        let p = 1.0 - 2.0 / PI * t_of(c.r, 3).abs().atan();
        assert!((c.p - p).abs() < 1e-14, "{} against {p}", c.p); // measured 1.1e-16
        for r in [-0.99, -0.3, 0.0, 0.42, 0.9] {
            let p = 1.0 - 2.0 / PI * t_of(r, 3).abs().atan();
            assert!((p_value(r, 3) - p).abs() < 1e-14, "r {r}"); // measured 2.2e-16 at most
        }
    }

    #[test]
    fn four_pairs_give_r_and_the_two_degree_of_freedom_p() {
        // Centred x (−1.5, −0.5, 0.5, 1.5) and y (−0.5, −1.5, 1.5, 0.5): Σxy = 3,
        // Σx² = Σy² = 5, so r = 3/5.
        let c = pearson(&[1.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0]).unwrap();
        assert!((c.r - 0.6).abs() < 1e-14, "{}", c.r); // measured 1.1e-16
                                                       // With 2 degrees of freedom P(|T| > t) = 1 − |t| / sqrt(t² + 2).
        let t = t_of(c.r, 4);
        let p = 1.0 - t.abs() / (t * t + 2.0).sqrt();
        assert!((c.p - p).abs() < 1e-13, "{} against {p}", c.p); // measured 1.3e-15
        for r in [-0.95, -0.1, 0.25, 0.7, 0.999] {
            let t = t_of(r, 4);
            let p = 1.0 - t.abs() / (t * t + 2.0).sqrt();
            assert!((p_value(r, 4) - p).abs() < 5e-14, "r {r}"); // measured 8.3e-16 at most
        }
    }

    /// A spread of values without a random number generator.
    fn wiggle(n: usize, seed: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (seed * (i as f64 + 1.0)).sin() * 3.0 + 0.1 * i as f64)
            .collect()
    }

    #[test]
    fn exactly_linear_data_correlate_fully_with_p_zero() {
        let x = wiggle(10, 1.3);
        let up: Vec<f64> = x.iter().map(|v| 3.0 * v - 2.0).collect();
        let down: Vec<f64> = x.iter().map(|v| -0.5 * v + 7.0).collect();
        let c = pearson(&x, &up).unwrap();
        assert!((c.r - 1.0).abs() < 1e-14 && c.p < 1e-12, "{c:?}"); // measured r = 1 and p = 0 exactly
        let c = pearson(&x, &down).unwrap();
        assert!((c.r + 1.0).abs() < 1e-14 && c.p < 1e-12, "{c:?}"); // measured r + 1 = 1e-16, p 7e-64
    }

    #[test]
    fn r_is_invariant_under_affine_maps_and_changes_sign_with_one() {
        let x = wiggle(12, 0.7);
        let y: Vec<f64> = x.iter().zip(wiggle(12, 2.9)).map(|(a, b)| 0.5 * a + b).collect();
        let c = pearson(&x, &y).unwrap();
        assert!(c.r.abs() > 0.2 && c.r.abs() < 0.8, "a middling r: {}", c.r); // measured 0.446
        let map = |v: &[f64], a: f64, b: f64| v.iter().map(|u| a * u + b).collect::<Vec<_>>();
        let scaled = pearson(&map(&x, 2.5e4, -1e3), &map(&y, 1e-3, 0.04)).unwrap();
        assert!((scaled.r - c.r).abs() < 1e-14, "{} against {}", scaled.r, c.r); // measured 1.7e-16
        assert!((scaled.p - c.p).abs() < 1e-13); // measured 1.2e-15
        let flipped = pearson(&map(&x, -4.0, 1.0), &y).unwrap();
        assert!((flipped.r + c.r).abs() < 1e-14, "{}", flipped.r); // measured 0
    }

    #[test]
    fn a_constant_or_too_few_pairs_leave_r_undefined() {
        let x = wiggle(6, 1.1);
        assert_eq!(pearson(&x, &[0.04; 6]), Err(Undefined::Constant("y", 0.04)));
        assert_eq!(pearson(&[0.1; 6], &x), Err(Undefined::Constant("x", 0.1)));
        assert_eq!(pearson(&x[..2], &x[..2]), Err(Undefined::TooFew(2)));
    }

    fn fit_json(trial: &str, k: f64, gait: &str) -> String {
        format!(
            r#"{{"trial": "{trial}", "parameters": [["k", {k}], ["zeta", 0.0], ["alpha0", 0.3]],
                "gait": {gait}, "measured": {{"speed": null, "step_frequency": 2.0, "step_length": null, "mass": 70}}}}"#
        )
    }

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_table_skips_fits_without_a_gait_and_names_what_is_wrong() {
        let gait = r#"{"lateral_offset": 0.03, "theta_dot0": 0.1, "phi_dot0": -20}"#;
        let fits: Vec<String> = (0..4)
            .map(|i| {
                fit_json(
                    &format!("t{i}"),
                    1e4 + i as f64,
                    if i == 2 { "null" } else { gait },
                )
            })
            .collect();
        let text = format!("[{}]", fits.join(","));
        let table = read_table(&text, "f.json", &names(&["k", "speed", "lateral_offset"])).unwrap();
        assert_eq!(table.trials, ["t0", "t1", "t3"]);
        assert_eq!(table.skipped, ["t2"]);
        assert_eq!(table.values[0], [Some(1e4), Some(1e4 + 1.0), Some(1e4 + 3.0)]);
        assert_eq!(
            table.values[1],
            [None, None, None],
            "an unknown speed is no value"
        );
        assert_eq!(table.paired(0, 1).0.len(), 0);

        let error = |text: &str, q: &[&str]| read_table(text, "f.json", &names(q)).unwrap_err();
        assert!(error("[{", &["k", "zeta"]).contains("f.json is not valid JSON"));
        let three = format!("[{}]", fits[..3].join(","));
        assert!(error(&three, &["k", "zeta"]).contains("2 fits with a gait (1 without)"));
        assert!(error(&text, &["k", "R"]).contains("t0 (fit #1): no numeric parameter `R`"));
        assert!(error(&text, &["k", "phi0"]).contains("no numeric gait.phi0"));
        assert!(error(&text, &["k", "stiffness"]).contains("unknown quantity `stiffness`"));
        let old = r#"[{"trial": "x", "parameters": []}]"#;
        assert!(error(old, &["k", "zeta"]).contains("no `gait` field"));
    }

    #[test]
    fn every_named_quantity_is_known_and_the_paper_pairs_name_quantities() {
        for name in DEFAULT_QUANTITIES {
            quantity_named(name).unwrap();
        }
        for (a, b, _) in PAPER {
            quantity_named(a).unwrap();
            quantity_named(b).unwrap();
        }
        assert_eq!(tick(20000.0), "20k");
        assert_eq!(tick(2500.0), "2500");
        assert_eq!(tick(0.0312), "0.0312");
        assert_eq!(tick(1.5), "1.5");
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.25, 2), "-0.25");
    }
}
