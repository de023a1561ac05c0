//! `walker3d population`: the fitted trials of a `fits.json` as a population of
//! pedestrians for crowd models (issue 8). It reports the spread of the parameters the
//! data identify, their dependence on step frequency and body mass, and a preset
//! "typical pedestrian" at a given step frequency and mass, written as FMU start values
//! (an SSP `.ssv`).
//!
//! # The spread
//! Per quantity: min, quartiles and max over the n fits that have it. A quantile p is
//! interpolated linearly between the sorted values x_(0) ≤ … ≤ x_(n−1) (Hyndman & Fan's
//! type 7, numpy's default): with h = (n − 1) p and j = ⌊h⌋,
//!
//! ```text
//! q(p) = x_(j) + (h − j) (x_(j+1) − x_(j)).
//! ```
//!
//! # The regressions
//! Least squares y = a + b x over n pairs, with S_xy = Σ (x − x̄)(y − ȳ):
//!
//! ```text
//! b = S_xy / S_xx,   a = ȳ − b x̄,   r² = S_xy² / (S_xx S_yy),
//! s² = Σ (y − a − b x)² / (n − 2)                      (the residual spread),
//! SE(b) = s / sqrt(S_xx),   SE(a) = s sqrt(1/n + x̄² / S_xx),
//! p = 2 P(T_{n−2} > |b| / SE(b))                         (Student's t, statrs).
//! ```
//!
//! A crowd generator samples y = a + b x + ε with ε ~ N(0, s²). The within-subject
//! slope removes each subject's own level: over the subjects with two or more trials
//! (a subject is a trial name's part before its first `_`), b_w = Σ (x − x̄_i)(y − ȳ_i)
//! / Σ (x − x̄_i)², with x̄_i, ȳ_i subject i's means, N − G − 1 degrees of freedom for N
//! such trials of G subjects (the fixed-effects estimator). It is how one pedestrian's
//! stiffness changes when the same person walks faster; the pooled slope is how
//! stiffness changes across a crowd walking at different frequencies.
//!
//! # The typical pedestrian
//! At step frequency f and body mass m:
//! - the identified parameters from the regressions on f: k = m (a + b f) with a, b
//!   those of k/m on f; the apex lateral offset d_y = a' + b' f; ζ the median;
//! - φ0 gives the lateral offset (docs/model.md §7): d_y = l sin θ0 sin φ0, with θ0 at
//!   the fits' 0.04 rad and l the preset's solved apex length, so
//!   φ0 = asin(d_y / (l sin θ0)) (l ← l0 in the joint fit's candidates); where that
//!   needs φ0 above its bound 1.5, φ0 stays there and θ0 is raised instead;
//! - the parameters the data do not identify (α0, l0, R trade off) from a joint fit: one
//!   set minimising the mean fitness over a group of trials J (by default the
//!   comfortable `_C4_` ones), each at its own mass m_j and step frequency f_j and the
//!   laws' k_j = m_j (a + b f_j), d_y,j = a' + b' f_j,
//!
//! ```text
//! Φ(α0, l0, R) = (1 / |J|) Σ_j F_j(α0, l0, R; m_j, f_j, k_j, ζ, d_y,j)
//!              + w |mean_j (L_model,j / L_j) − 1|,
//! ```
//!
//!   with the fits' fitness F_j (`calibrate::Fitness`) and trial j's measured step
//!   length L_j: the forces leave α0, l0 and R on a valley of near-equal fitness, and
//!   the step length, which they do not see, picks a point on it (w BW per unit of
//!   relative error; 0: the forces alone). The search is the paper's genetic algorithm
//!   (`crate::ga`) and a Nelder–Mead refinement, like `calibrate::fit`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::State;
use metaheuristics_nature as mh;
use plotters::prelude::*;
use serde::Serialize;
use serde_json::Value;
use statrs::distribution::{ContinuousCDF, StudentsT};
use walker3d::analysis::footfall::Load;
use walker3d::measured::fit::{errors, model_footfall, Target, FIT_EFFORT};
use walker3d::measured::schreiber::read_trial;
use walker3d::variables::{by_name, Access, VARIABLES};
use walker3d::walker::gait_solve::Effort;
use walker3d::Params;

use crate::calibrate::{Fit, Fitness, Measured, Search, FITTED};

const CITATION: &str =
    "Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0.";
const WALK1_CITATION: &str =
    "Data: BMClab walk1 (Marcos Duarte, Laboratory of Biomechanics and Motor Control, UFABC), CC-BY-4.0.";

/// A candidate of the joint fit that some trial cannot walk scores this (BW), as in
/// `calibrate`: worse than any walking candidate.
const PENALTY: f64 = 10.0;

/// The parameters a joint fit moves by default: those the data do not identify.
pub const UNIDENTIFIED: [&str; 3] = ["alpha0", "l0", "R"];

/// Options of `walker3d population`.
#[derive(clap::Args, Debug)]
pub struct PopulationOptions {
    /// The fits, as `walker3d fit` writes them.
    #[arg(long, default_value = "target/fit/fits.json")]
    pub fits: PathBuf,
    /// Folder for population.json, population.md and population_k.png.
    #[arg(long, default_value = "target/population")]
    pub out: PathBuf,
    /// Folder for the presets' parameter-values files, typical_<f>Hz.ssv and paper.ssv
    /// (default: --out).
    #[arg(long)]
    pub presets: Option<PathBuf>,
    /// Step frequencies of the typical pedestrians, Hz, comma-separated (default: the
    /// median of the --group trials').
    #[arg(long, value_delimiter = ',')]
    pub f_step: Vec<f64>,
    /// Body mass of the typical pedestrian, kg (default: the median over the fits).
    #[arg(long)]
    pub mass: Option<f64>,
    /// The group: the fits whose trial name contains this (default: the comfortable
    /// trials), jointly fitted for the parameters the data do not identify.
    #[arg(long, default_value = "_C4_")]
    pub group: String,
    /// The measured data, for the group's stances.
    #[command(flatten)]
    pub data: crate::options::DataOption,
    /// Population of the joint fit's genetic algorithm.
    #[arg(long, default_value_t = 40)]
    pub joint_population: usize,
    /// Generations of the joint fit.
    #[arg(long, default_value_t = 25)]
    pub joint_generations: u64,
    /// Nelder–Mead iterations refining the joint fit's best (0: none).
    #[arg(long, default_value_t = 150)]
    pub joint_refine: u64,
    /// Seed of the joint fit's random numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// BW per unit of the joint fit's mean relative step-length error, |mean(model /
    /// measured step length) − 1| (0: the forces alone). The forces leave alpha0, l0 and
    /// R trading off; the measured step length picks one of the sets they allow.
    #[arg(long, default_value_t = 1.0)]
    pub step_length_weight: f64,
    /// No joint fit: alpha0, l0 and R are those of the group's best-fitting trial.
    #[arg(long)]
    pub no_joint: bool,
}

/// One fit of a fits.json, as the population sees it.
#[derive(Clone, Debug)]
pub struct FittedTrial {
    pub trial: String,
    /// The trial name's part before its first `_` (the dataset's subject).
    pub subject: String,
    /// Every model parameter of the fit (the defaults for any not given).
    pub params: Params,
    pub fitness: f64,
    pub mass: f64,
    pub step_frequency: f64,
    pub speed: Option<f64>,
    pub step_length: Option<f64>,
    /// The fitted gait's apex lateral offset l sin θ0 sin φ0, m (none without a gait).
    pub lateral_offset: Option<f64>,
    /// The fitted gait's step length, m.
    pub model_step_length: Option<f64>,
    pub measured_load: Option<Load>,
}

/// The fits of a fits.json's text (`origin` names it in errors), and the fitness they
/// were fitted with (three-axis with equal weights where the file does not say).
pub fn read_fits(text: &str, origin: &str) -> Result<(Vec<FittedTrial>, Fitness), String> {
    let fits = crate::calibrate::fits_in(text, origin)?;
    let mut trials = Vec::new();
    let mut fitness = None;
    for (i, (trial, fit)) in fits.into_iter().enumerate() {
        let at = |what: &str| format!("{origin}: {trial} (fit #{}): {what}", i + 1);
        let number = |v: Option<&Value>, what: &str| -> Result<Option<f64>, String> {
            match v {
                None => Err(at(&format!("no {what}"))),
                Some(Value::Null) => Ok(None),
                Some(v) => v
                    .as_f64()
                    .map(Some)
                    .ok_or_else(|| at(&format!("{what} is not a number"))),
            }
        };
        let measured = fit
            .get("measured")
            .ok_or_else(|| at("no `measured` field: written by an older `walker3d fit`; fit again"))?;
        let required = |field: &str| -> Result<f64, String> {
            number(measured.get(field), &format!("measured.{field}"))?
                .ok_or_else(|| at(&format!("measured.{field} is null")))
        };
        let mut params = Params::default();
        let pairs = fit
            .get("parameters")
            .and_then(Value::as_array)
            .ok_or_else(|| at("no `parameters` ([name, value] pairs)"))?;
        for pair in pairs {
            let (name, value) = pair
                .as_array()
                .and_then(|p| Some((p.first()?.as_str()?, p.get(1)?.as_f64()?)))
                .ok_or_else(|| at(&format!("a parameter is not a [name, value] pair: {pair}")))?;
            match by_name(name).map(|v| &v.access) {
                Some(Access::Model(field)) => *field(&mut params) = value,
                _ => return Err(at(&format!("`{name}` is not a model parameter of the FMU"))),
            }
        }
        let gait = fit
            .get("gait")
            .ok_or_else(|| at("no `gait` field: written by an older `walker3d fit`; fit again"))?;
        let (lateral_offset, model_step_length) = match gait {
            Value::Null => (None, None),
            g => (
                number(g.get("lateral_offset"), "gait.lateral_offset")?,
                g.get("step_length").and_then(Value::as_f64),
            ),
        };
        let measured_load = match fit.get("measured_load") {
            None | Some(Value::Null) => None,
            Some(v) => Some(
                serde_json::from_value::<Load>(v.clone())
                    .map_err(|e| at(&format!("measured_load is not a load: {e}")))?,
            ),
        };
        if fitness.is_none() {
            fitness = fit
                .get("search")
                .and_then(|s| s.get("fitness"))
                .and_then(fitness_of);
        }
        // A fit's m and f_step are its trial's; a file without them still has these.
        let (mass, step_frequency) = (required("mass")?, required("step_frequency")?);
        params.m = mass;
        params.f_step = step_frequency;
        trials.push(FittedTrial {
            subject: trial.split('_').next().unwrap_or(&trial).to_owned(),
            params,
            fitness: number(fit.get("fitness"), "fitness")?.ok_or_else(|| at("fitness is null"))?,
            mass,
            step_frequency,
            speed: number(measured.get("speed"), "measured.speed")?,
            step_length: number(measured.get("step_length"), "measured.step_length")?,
            lateral_offset,
            model_step_length,
            measured_load,
            trial,
        });
    }
    if trials.len() < 3 {
        return Err(format!(
            "{origin}: {} fits, and a population needs at least 3",
            trials.len()
        ));
    }
    Ok((trials, fitness.unwrap_or(Fitness::ThreeAxis([1.0; 3]))))
}

/// The fitness of a fit's `search.fitness`: `"Vertical"` or `{"ThreeAxis": [wx, wy, wz]}`.
fn fitness_of(v: &Value) -> Option<Fitness> {
    if v.as_str() == Some("Vertical") {
        return Some(Fitness::Vertical);
    }
    let w = v.get("ThreeAxis")?.as_array()?;
    let w: Vec<f64> = w.iter().filter_map(Value::as_f64).collect();
    (w.len() == 3).then(|| Fitness::ThreeAxis([w[0], w[1], w[2]]))
}

/// A quantity of a fitted trial.
#[derive(Clone, Copy)]
pub struct Quantity {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub of: fn(&FittedTrial) -> Option<f64>,
}

/// The quantities whose spread is reported: the identified parameters, then what the
/// trials measure.
pub const QUANTITIES: [Quantity; 9] = [
    Quantity {
        name: "k",
        unit: "N/m",
        description: "leg stiffness, fitted",
        of: |t| Some(t.params.k),
    },
    Quantity {
        name: "k/m",
        unit: "N/m/kg",
        description: "leg stiffness per kg of body mass",
        of: |t| Some(t.params.k / t.mass),
    },
    Quantity {
        name: "zeta",
        unit: "1",
        description: "damping ratio, fitted (at its bound 0 in most fits)",
        of: |t| Some(t.params.zeta),
    },
    Quantity {
        name: "lateral_offset",
        unit: "m",
        description: "apex lateral offset l sin theta0 sin phi0 of the fitted gait",
        of: |t| t.lateral_offset,
    },
    Quantity {
        name: "phi0",
        unit: "rad",
        description: "3D apex angle, fitted (weakly identified: through the lateral offset)",
        of: |t| Some(t.params.phi0),
    },
    Quantity {
        name: "step_frequency",
        unit: "Hz",
        description: "step frequency, measured",
        of: |t| Some(t.step_frequency),
    },
    Quantity {
        name: "speed",
        unit: "m/s",
        description: "walking speed, measured",
        of: |t| t.speed,
    },
    Quantity {
        name: "step_length",
        unit: "m",
        description: "step length, measured (speed / step frequency)",
        of: |t| t.step_length,
    },
    Quantity {
        name: "mass",
        unit: "kg",
        description: "body mass, measured",
        of: |t| Some(t.mass),
    },
];

fn quantity(name: &str) -> Quantity {
    *QUANTITIES
        .iter()
        .find(|q| q.name == name)
        .expect("a quantity of QUANTITIES")
}

/// Min, quartiles and max of n values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub n: usize,
    pub min: f64,
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub max: f64,
}

/// The quantile `p` of sorted values, interpolated linearly (type 7).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let j = h.floor() as usize;
    match sorted.get(j + 1) {
        Some(next) => sorted[j] + (h - j as f64) * (next - sorted[j]),
        None => sorted[j],
    }
}

/// The spread of `values` (none for no value).
pub fn spread(values: &[f64]) -> Option<Spread> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Some(Spread {
        n: v.len(),
        min: v[0],
        q1: quantile(&v, 0.25),
        median: quantile(&v, 0.5),
        q3: quantile(&v, 0.75),
        max: v[v.len() - 1],
    })
}

/// A least-squares line y = intercept + slope x and its statistics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Line {
    pub n: usize,
    pub slope: f64,
    pub intercept: f64,
    pub r2: f64,
    pub slope_se: f64,
    pub intercept_se: f64,
    /// Two-sided p-value of slope 0.
    pub p: f64,
    /// Residual standard deviation s (n − 2 degrees of freedom).
    pub residual_sd: f64,
}

impl Line {
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// The two-sided p-value of a t statistic with `dof` degrees of freedom (0 for an
/// infinite t: an exact fit).
pub fn two_sided_p(t: f64, dof: f64) -> f64 {
    if !t.is_finite() {
        return 0.0;
    }
    let student = StudentsT::new(0.0, 1.0, dof).expect("at least one degree of freedom");
    2.0 * student.sf(t.abs())
}

/// The least-squares line of y on x (the same length, n ≥ 3, x not constant).
pub fn regress(x: &[f64], y: &[f64]) -> Result<Line, String> {
    let n = x.len();
    assert_eq!(n, y.len(), "paired samples");
    if n < 3 {
        return Err(format!("{n} pairs: a regression with a residual spread needs 3"));
    }
    if x.iter().all(|v| *v == x[0]) {
        return Err(format!("x is constant ({}) over the pairs", x[0]));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let dof = (n - 2) as f64;
    let s = (sse / dof).sqrt();
    let slope_se = s / sxx.sqrt();
    Ok(Line {
        n,
        slope,
        intercept,
        r2: if syy > 0.0 { sxy * sxy / (sxx * syy) } else { 1.0 },
        slope_se,
        intercept_se: s * (1.0 / n as f64 + mx * mx / sxx).sqrt(),
        p: two_sided_p(slope / slope_se, dof),
        residual_sd: s,
    })
}

/// The within-subject (fixed-effects) slope of y on x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Within {
    /// Subjects with two or more trials, and their trials.
    pub subjects: usize,
    pub n: usize,
    pub slope: f64,
    pub slope_se: f64,
    pub p: f64,
    /// Residual standard deviation about the subjects' own lines (N − G − 1 degrees of
    /// freedom).
    pub residual_sd: f64,
}

/// The within-subject slope of y on x over the subjects (labels) with two or more
/// trials.
pub fn within_subject(x: &[f64], y: &[f64], subject: &[&str]) -> Result<Within, String> {
    let mut names: Vec<&str> = subject.to_vec();
    names.sort_unstable();
    names.dedup();
    let (mut sxy, mut sxx, mut groups, mut n) = (0.0, 0.0, Vec::new(), 0);
    for name in names {
        let members: Vec<usize> = (0..x.len()).filter(|&i| subject[i] == name).collect();
        if members.len() < 2 {
            continue;
        }
        let mean = |v: &[f64]| members.iter().map(|&i| v[i]).sum::<f64>() / members.len() as f64;
        let (mx, my) = (mean(x), mean(y));
        for &i in &members {
            sxy += (x[i] - mx) * (y[i] - my);
            sxx += (x[i] - mx) * (x[i] - mx);
        }
        n += members.len();
        groups.push((members, mx, my));
    }
    let dof = n as f64 - groups.len() as f64 - 1.0;
    if dof < 1.0 || sxx == 0.0 {
        return Err(format!(
            "{} subjects with two or more trials ({n} trials) and x varying within them: too few for a within-subject slope",
            groups.len()
        ));
    }
    let slope = sxy / sxx;
    let sse: f64 = groups
        .iter()
        .flat_map(|(members, mx, my)| {
            members
                .iter()
                .map(move |&i| (y[i] - my - slope * (x[i] - mx)).powi(2))
        })
        .sum();
    let s = (sse / dof).sqrt();
    let slope_se = s / sxx.sqrt();
    Ok(Within {
        subjects: groups.len(),
        n,
        slope,
        slope_se,
        p: two_sided_p(slope / slope_se, dof),
        residual_sd: s,
    })
}

/// A regression of the report: its variables' names and units, the pooled line and
/// the within-subject slope.
#[derive(Clone, Debug, Serialize)]
pub struct Regression {
    pub y: &'static str,
    pub x: &'static str,
    pub y_unit: &'static str,
    pub x_unit: &'static str,
    pub line: Line,
    pub within: Option<Within>,
}

/// The regressions reported: (y, x).
pub const REGRESSIONS: [(&str, &str); 5] = [
    ("k", "step_frequency"),
    ("k/m", "step_frequency"),
    ("k", "mass"),
    ("k/m", "mass"),
    ("lateral_offset", "step_frequency"),
];

/// The regression of quantity `y` on `x` over the trials that have both.
pub fn regression(trials: &[FittedTrial], y: &str, x: &str) -> Result<Regression, String> {
    let (qy, qx) = (quantity(y), quantity(x));
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut subjects = Vec::new();
    for t in trials {
        if let (Some(a), Some(b)) = ((qx.of)(t), (qy.of)(t)) {
            xs.push(a);
            ys.push(b);
            subjects.push(t.subject.as_str());
        }
    }
    let line = regress(&xs, &ys).map_err(|e| format!("{y} on {x}: {e}"))?;
    Ok(Regression {
        y: qy.name,
        x: qx.name,
        y_unit: qy.unit,
        x_unit: qx.unit,
        line,
        within: within_subject(&xs, &ys, &subjects).ok(),
    })
}

/// One trial of a joint fit: its target, its parameters outside the joint fit's (k, ζ
/// and the rest), the lateral offset its θ0 and φ0 are to give (none: as `base` has
/// them) and its measured step length (m; none: no step-length term).
pub struct Member {
    pub target: Target,
    pub base: Params,
    pub lateral_offset: Option<f64>,
    pub step_length: Option<f64>,
}

/// θ0 and φ0 that give the apex lateral offset `d` (m) at apex leg length `l`: θ0 at
/// `theta0` (the fits hold it at 0.04 rad) and φ0 = asin(d / (l sin θ0)) within φ0's
/// fit bounds; where that asks more than φ0's upper bound, φ0 at the bound and
/// θ0 = asin(d / (l sin φ0)) instead (only the product sin θ0 sin φ0 moves the gait:
/// docs/model.md §7).
pub fn lateral_angles(d: f64, l: f64, theta0: f64) -> (f64, f64) {
    let [lo, hi] = bounds("phi0");
    let ratio = d / l;
    if ratio > theta0.sin() * hi.sin() {
        ((ratio / hi.sin()).clamp(-1.0, 1.0).asin(), hi)
    } else {
        (
            theta0,
            (ratio / theta0.sin()).clamp(-1.0, 1.0).asin().clamp(lo, hi),
        )
    }
}

fn bounds(name: &str) -> [f64; 2] {
    FITTED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, b)| *b)
        .expect("a fitted parameter")
}

fn field(name: &str) -> fn(&mut Params) -> &mut f64 {
    match by_name(name).map(|v| &v.access) {
        Some(Access::Model(field)) => *field,
        _ => unreachable!("{name} is a model parameter of the variable table"),
    }
}

/// The fits' θ0 (`Params::default`'s), kept where it gives the lateral offset.
const THETA0: f64 = 0.04;

impl Member {
    /// The member's parameters with the joint values `x` of `free`.
    pub fn params(&self, free: &[&str], x: &[f64]) -> Params {
        let mut p = self.target.fixing(&self.base);
        for (name, value) in free.iter().zip(x) {
            *field(name)(&mut p) = *value;
        }
        if let (Some(d), false) = (self.lateral_offset, free.contains(&"phi0")) {
            // The apex leg length is a little below l0 (the leg is compressed at the
            // apex); l0 stands in for it here, and the preset's angles use the solved one.
            (p.theta0, p.phi0) = lateral_angles(d, p.l0, THETA0);
        }
        p
    }

    /// The fitness of `params` on this trial and the model's step length (m); none for
    /// a candidate without a gait.
    pub fn evaluate(&self, params: &Params, fitness: Fitness) -> Option<(f64, f64)> {
        let p = self.target.fixing(params);
        let effort = Effort {
            near: self.target.near,
            ..FIT_EFFORT
        };
        let (stance, gait) = model_footfall(&p, self.target.dt, &effort).ok()?;
        let e = errors(&stance, &self.target.stances, p.weight());
        Some((fitness.of(&e), gait.step_length))
    }
}

/// How a joint fit searches (the paper's GA, then Nelder–Mead) and what it weighs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointSearch {
    pub population: usize,
    pub generations: u64,
    pub mutation: f64,
    pub refine: u64,
    pub seed: u64,
    pub fitness: Fitness,
    /// BW per unit of the model's mean relative step-length error (0: the forces alone).
    pub step_length_weight: f64,
}

/// One trial in a joint fit's result.
#[derive(Clone, Debug, Serialize)]
pub struct MemberResult {
    pub trial: String,
    /// Its fitness (BW; [`PENALTY`] without a gait), the model's and the measured step
    /// length (m).
    pub fitness: f64,
    pub model_step_length: Option<f64>,
    pub step_length: Option<f64>,
}

/// A joint fit's result.
#[derive(Clone, Debug, Serialize)]
pub struct JointFit {
    /// The free parameters' values, by FMU name.
    pub values: Vec<(String, f64)>,
    /// What was minimised: the mean fitness plus the step-length term.
    pub objective: f64,
    /// The mean fitness over the members (BW).
    pub mean_fitness: f64,
    /// The mean of model / measured step length over the members that have both.
    pub step_length_ratio: Option<f64>,
    pub members: Vec<MemberResult>,
    pub evaluations: usize,
}

struct Joint<'a> {
    members: &'a [Member],
    free: &'a [&'a str],
    bounds: Vec<[f64; 2]>,
    search: JointSearch,
    evaluations: &'a AtomicUsize,
}

/// The mean fitness (a trial without a gait at [`PENALTY`]) and the mean step-length
/// ratio of each member's evaluation.
fn means(members: &[Member], each: &[Option<(f64, f64)>]) -> (f64, Option<f64>) {
    let fitness = each.iter().map(|e| e.map_or(PENALTY, |(f, _)| f)).sum::<f64>() / each.len() as f64;
    let ratios: Vec<f64> = members
        .iter()
        .zip(each)
        .filter_map(|(m, e)| Some(e.as_ref()?.1 / m.step_length?))
        .collect();
    let ratio = (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
    (fitness, ratio)
}

impl Joint<'_> {
    fn evaluate(&self, x: &[f64]) -> Vec<Option<(f64, f64)>> {
        use rayon::prelude::*;
        self.members
            .par_iter()
            .map(|m| m.evaluate(&m.params(self.free, x), self.search.fitness))
            .collect()
    }

    fn score(&self, x: &[f64]) -> f64 {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let (fitness, ratio) = means(self.members, &self.evaluate(x));
        fitness + self.search.step_length_weight * ratio.map_or(0.0, |r| (r - 1.0).abs())
    }

    fn clamped(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.bounds)
            .map(|(v, [lo, hi])| v.clamp(*lo, *hi))
            .collect()
    }
}

impl mh::Bounded for Joint<'_> {
    fn bound(&self) -> &[[f64; 2]] {
        &self.bounds
    }
}

impl mh::ObjFunc for Joint<'_> {
    type Ys = f64;
    fn fitness(&self, x: &[f64]) -> f64 {
        self.score(x)
    }
}

/// Nelder–Mead's view: clamped into the bounds, where the fitness is flat outside.
struct ClampedJoint<'a, 'b>(&'b Joint<'a>);

impl argmin::core::CostFunction for ClampedJoint<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.0.score(&self.0.clamped(x)))
    }
}

/// One set of the parameters `free` (names of `calibrate::FITTED`) minimising the mean
/// fitness over `members` (each at its own mass, step frequency and `base`) plus
/// `step_length_weight` times |mean model / measured step length − 1|.
pub fn joint_fit(members: &[Member], free: &[&str], search: &JointSearch) -> Result<JointFit, String> {
    if members.is_empty() {
        return Err("a joint fit needs at least one trial".into());
    }
    for name in free {
        if !FITTED.iter().any(|(n, _)| n == name) {
            return Err(format!("`{name}` is not a fitted parameter"));
        }
    }
    let evaluations = AtomicUsize::new(0);
    let joint = || Joint {
        members,
        free,
        bounds: free.iter().map(|n| bounds(n)).collect(),
        search: *search,
        evaluations: &evaluations,
    };
    let ga = crate::ga::PaperGa {
        mutation: search.mutation,
        ..Default::default()
    };
    let generations = search.generations;
    let solved = mh::Solver::build(ga, joint())
        .pop_num(search.population)
        .seed(search.seed)
        .task(|ctx| ctx.gen >= generations)
        .solve();
    let (mut best, mut objective) = (solved.as_best_xs().to_vec(), *solved.as_best_fit());
    let joint = joint();
    if search.refine > 0 {
        // A simplex of steps of 5 % of each bound's width, inward at a bound.
        let mut simplex = vec![best.clone()];
        for (i, [lo, hi]) in joint.bounds.iter().enumerate() {
            let mut vertex = best.clone();
            let step = 0.05 * (hi - lo);
            vertex[i] += if best[i] + step <= *hi { step } else { -step };
            simplex.push(vertex);
        }
        let solver = argmin::solver::neldermead::NelderMead::new(simplex);
        if let Ok(r) = argmin::core::Executor::new(ClampedJoint(&joint), solver)
            .configure(|state| state.max_iters(search.refine))
            .run()
        {
            let state = r.state();
            if let Some(x) = state.get_best_param() {
                if state.get_best_cost() < objective {
                    best = joint.clamped(x);
                    objective = state.get_best_cost();
                }
            }
        }
    }
    let each = joint.evaluate(&best);
    let (mean_fitness, step_length_ratio) = means(members, &each);
    Ok(JointFit {
        values: free
            .iter()
            .map(|n| n.to_string())
            .zip(best.iter().copied())
            .collect(),
        objective,
        mean_fitness,
        step_length_ratio,
        members: members
            .iter()
            .zip(&each)
            .map(|(m, e)| MemberResult {
                trial: m.target.name.clone(),
                fitness: e.map_or(PENALTY, |(f, _)| f),
                model_step_length: e.map(|(_, l)| l),
                step_length: m.step_length,
            })
            .collect(),
        evaluations: evaluations.load(Ordering::Relaxed),
    })
}

/// The mean fitness over `members` of one parameter set (each member at its own mass
/// and step frequency; a trial without a gait at [`PENALTY`]), and the mean of model /
/// measured step length.
pub fn group_fitness(members: &[Member], params: &Params, fitness: Fitness) -> (f64, Option<f64>) {
    use rayon::prelude::*;
    let each: Vec<_> = members.par_iter().map(|m| m.evaluate(params, fitness)).collect();
    means(members, &each)
}

/// The laws the typical pedestrian follows: k/m and the lateral offset on the step
/// frequency, ζ fixed.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Laws {
    pub k_per_kg: Line,
    pub lateral_offset: Line,
    pub zeta: f64,
}

impl Laws {
    /// k, ζ and the lateral offset at step frequency `f` and mass `m`, on `base`.
    pub fn apply(&self, base: &Params, f: f64, m: f64) -> (Params, f64) {
        let p = Params {
            m,
            f_step: f,
            k: m * self.k_per_kg.at(f),
            zeta: self.zeta,
            ..*base
        };
        (p, self.lateral_offset.at(f))
    }
}

/// A value rounded to `step` (the preset's values are written as people read them).
fn rounded(x: f64, step: f64) -> f64 {
    let r = (x / step).round() * step;
    // Rounding in binary leaves tails (0.30000000000000004): through text, it does not.
    format!("{r:.6}").parse().unwrap_or(r)
}

/// The typical pedestrian.
#[derive(Clone, Debug, Serialize)]
pub struct Preset {
    pub name: String,
    /// Every model parameter, by FMU name.
    pub parameters: Vec<(String, f64)>,
    /// The lateral offset the laws ask, and the one the preset's gait has (m).
    pub lateral_offset_asked: f64,
    pub lateral_offset: f64,
    pub speed: f64,
    pub step_length: f64,
    pub step_width: f64,
    pub load: Load,
    #[serde(skip)]
    pub params: Params,
}

/// Every model parameter of `p` by FMU name, as a fit lists them.
pub fn parameters(p: &Params) -> Vec<(String, f64)> {
    VARIABLES
        .iter()
        .filter_map(|v| match v.access {
            Access::Model(f) => Some((v.name.to_owned(), *f(&mut p.clone()))),
            _ => None,
        })
        .collect()
}

/// The typical pedestrian at `f` and `m`: the laws, the unidentified parameters of
/// `joint` (by FMU name) on the paper's defaults for the rest, values rounded, φ0 from
/// the solved apex length; its gait and load. Errors name what does not walk.
pub fn preset(laws: &Laws, joint: &[(String, f64)], f: f64, m: f64) -> Result<Preset, String> {
    // The laws at the frequency and mass the preset is named for.
    let (f, m) = (rounded(f, 0.01), rounded(m, 0.1));
    let (mut p, lateral) = laws.apply(&Params::default(), f, m);
    for (name, value) in joint {
        *field(name)(&mut p) = *value;
    }
    p.k = rounded(p.k, 10.0);
    p.zeta = rounded(p.zeta, 0.001);
    p.l0 = rounded(p.l0, 0.001);
    p.r_foot = rounded(p.r_foot, 0.001);
    p.alpha0 = rounded(p.alpha0, 1e-4);
    p.validate()
        .map_err(|e| format!("the typical pedestrian at {f} Hz, {m} kg: {e}"))?;
    let walk = |p: &Params| {
        model_footfall(p, 1e-3, &Effort::default())
            .map_err(|e| format!("the typical pedestrian at {f} Hz, {m} kg does not walk: {e}"))
    };
    // The angles for the solved apex length, which they hardly move: a few passes
    // settle it.
    (p.theta0, p.phi0) = lateral_angles(lateral, p.l0, THETA0);
    for _ in 0..3 {
        let (_, gait) = walk(&p)?;
        let (theta0, phi0) = lateral_angles(lateral, gait.apex_length, THETA0);
        (p.theta0, p.phi0) = (rounded(theta0, 1e-4), rounded(phi0, 1e-4));
    }
    let (stance, gait) = walk(&p)?;
    Ok(Preset {
        name: format!("typical_{:.2}Hz", p.f_step),
        parameters: parameters(&p),
        lateral_offset_asked: lateral,
        lateral_offset: gait.apex_length * gait.theta0.sin() * gait.phi0.sin(),
        speed: gait.speed,
        step_length: gait.step_length,
        step_width: gait.step_width,
        load: stance.load(p.f_step, p.weight()),
        params: p,
    })
}

/// The SSP parameter-values file of a parameter set named `name` (`Fit::ssv`'s format).
pub fn ssv(name: &str, p: &Params) -> String {
    Fit {
        trial: name.to_owned(),
        parameters: parameters(p),
        fitness: 0.0,
        rmse: [0.0; 3],
        rmse_after_transient: [0.0; 3],
        evaluations: 0,
        search: Search::default(),
        model_stance: None,
        gait: None,
        measured: Measured {
            speed: None,
            step_frequency: p.f_step,
            step_length: None,
            mass: p.m,
        },
        measured_load: Load::default(),
        model_load: None,
        params: *p,
    }
    .ssv()
}

/// The `walker3d walk` command line that walks `p`.
pub fn walk_line(p: &Params) -> String {
    let sets: Vec<String> = parameters(p)
        .iter()
        .map(|(n, v)| format!("--set {n}={v}"))
        .collect();
    format!("walker3d walk {}", sets.join(" "))
}

/// The load quantities compared, with their units and values for `l`: those of
/// `report::QUANTITIES`, with the load factors of every harmonic.
pub fn load_values(l: &Load) -> Vec<(String, &'static str, f64)> {
    let mut q: Vec<(String, &'static str, f64)> = crate::report::QUANTITIES
        .iter()
        .filter(|q| !q.name.starts_with("DLF"))
        .map(|q| (q.name.to_string(), q.unit, (q.of)(l)))
        .collect();
    for (axis, harmonics, factors) in [
        ("vertical", ["f", "2f", "3f"], l.dlf_vertical),
        ("fore-aft", ["f", "2f", "3f"], l.dlf_longitudinal),
        ("lateral", ["f/2", "3f/2", "5f/2"], l.dlf_lateral),
    ] {
        for (h, v) in harmonics.iter().zip(factors) {
            q.push((format!("DLF {axis} {h}"), "", v));
        }
    }
    q
}

/// A load quantity: the measured group's spread, the preset's and the paper's default
/// walker's values.
#[derive(Clone, Debug, Serialize)]
pub struct LoadRow {
    pub quantity: String,
    pub unit: &'static str,
    pub measured: Option<Spread>,
    /// Each preset's value, in the order of --f-step.
    pub presets: Vec<f64>,
    pub paper_default: Option<f64>,
}

/// What `walker3d population` writes to population.json.
#[derive(Serialize)]
struct Report<'a> {
    fits: String,
    trials: usize,
    group: &'a str,
    group_trials: Vec<String>,
    spread_all: Vec<(&'static str, &'static str, Option<Spread>)>,
    spread_group: Vec<(&'static str, &'static str, Option<Spread>)>,
    regressions: &'a [Regression],
    laws: Laws,
    joint: Option<&'a JointFit>,
    joint_search: Option<JointSearch>,
    presets: &'a [Preset],
    group_fitness: Vec<(&'static str, f64, Option<f64>)>,
    loads: &'a [LoadRow],
}

fn spreads(trials: &[&FittedTrial]) -> Vec<(&'static str, &'static str, Option<Spread>)> {
    QUANTITIES
        .iter()
        .map(|q| {
            let v: Vec<f64> = trials.iter().filter_map(|t| (q.of)(t)).collect();
            (q.name, q.unit, spread(&v))
        })
        .collect()
}

/// A number for a table: four significant digits, plainly.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// A line as "a + b f" (or "a − b f").
fn affine(l: &Line) -> String {
    let sign = if l.slope < 0.0 { '−' } else { '+' };
    format!("{} {sign} {} f", num(l.intercept), num(l.slope.abs()))
}

fn p_text(p: f64) -> String {
    if p >= 1e-3 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

fn spread_table(title: &str, rows: &[(&'static str, &'static str, Option<Spread>)]) -> String {
    let mut out = format!("{title}\n\n| quantity | unit | n | min | q1 | median | q3 | max |\n|---|---|---|---|---|---|---|---|\n");
    for (name, unit, s) in rows {
        match s {
            Some(s) => {
                out += &format!(
                    "| {name} | {unit} | {} | {} | {} | {} | {} | {} |\n",
                    s.n,
                    num(s.min),
                    num(s.q1),
                    num(s.median),
                    num(s.q3),
                    num(s.max)
                )
            }
            None => out += &format!("| {name} | {unit} | 0 | | | | | |\n"),
        }
    }
    out
}

fn regression_table(regressions: &[Regression]) -> String {
    let mut out = String::from(
        "| y on x | n | slope ± SE | intercept ± SE | r² | p | residual SD | within-subject slope ± SE (p, subjects) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in regressions {
        let l = &r.line;
        let within = r.within.map_or("-".into(), |w| {
            format!(
                "{} ± {} ({}, {})",
                num(w.slope),
                num(w.slope_se),
                p_text(w.p),
                w.subjects
            )
        });
        out += &format!(
            "| {} ({}) on {} ({}) | {} | {} ± {} | {} ± {} | {:.3} | {} | {} | {within} |\n",
            r.y,
            r.y_unit,
            r.x,
            r.x_unit,
            l.n,
            num(l.slope),
            num(l.slope_se),
            num(l.intercept),
            num(l.intercept_se),
            l.r2,
            p_text(l.p),
            num(l.residual_sd)
        );
    }
    out
}

fn load_table(rows: &[LoadRow], presets: &[Preset], group: &str) -> String {
    let names: String = presets.iter().map(|p| format!(" {} |", p.name)).collect();
    let mut out = format!(
        "| quantity | measured {group}: median (q1–q3) |{names} paper's default walker (80 kg, 1.8 Hz) |\n|---|---|{}---|\n",
        "---|".repeat(presets.len())
    );
    for r in rows {
        let unit = if r.unit.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.unit)
        };
        let measured = r.measured.map_or("-".into(), |s| {
            format!("{} ({}–{})", num(s.median), num(s.q1), num(s.q3))
        });
        let values: String = r.presets.iter().map(|v| format!(" {} |", num(*v))).collect();
        out += &format!(
            "| {}{unit} | {measured} |{values} {} |\n",
            r.quantity,
            r.paper_default.map_or("-".into(), num)
        );
    }
    out
}

/// The measured target of a trial of the group: a dataset trial, or BMClab's walk1.
fn target_of(data: &crate::options::DataOption, name: &str) -> Result<Target, String> {
    if name == "walk1" {
        let walk = data.walk1().map_err(|e| format!("walk1: {e}"))?;
        return Target::of_walk("walk1", &walk, None).map_err(|e| format!("walk1: {e}"));
    }
    let data = data.schreiber().map_err(|e| e.to_string())?;
    read_trial(&data, name)
        .map(|t| Target::of_trial(&t))
        .map_err(|e| {
            format!(
                "trial {name} of the group, in {}: {e} (see --data, or --no-joint)",
                data.display()
            )
        })
}

/// Runs `walker3d population`.
pub fn run(o: &PopulationOptions) -> Result<(), Box<dyn std::error::Error>> {
    let origin = o.fits.display().to_string();
    let text = std::fs::read_to_string(&o.fits)
        .map_err(|e| format!("cannot read {origin} ({e}): make it with `walker3d fit`"))?;
    let (trials, fitness) = read_fits(&text, &origin)?;
    let group: Vec<&FittedTrial> = trials.iter().filter(|t| t.trial.contains(&o.group)).collect();
    if group.is_empty() {
        return Err(format!("no trial of {origin} has `{}` in its name (--group)", o.group).into());
    }
    let all: Vec<&FittedTrial> = trials.iter().collect();
    let spread_all = spreads(&all);
    let spread_group = spreads(&group);
    let median_of = |rows: &[(&str, &str, Option<Spread>)], name: &str| {
        rows.iter()
            .find(|(n, _, _)| *n == name)
            .and_then(|(_, _, s)| s.map(|s| s.median))
    };
    let fs = match o.f_step.is_empty() {
        false => o.f_step.clone(),
        true => vec![median_of(&spread_group, "step_frequency").ok_or("the group has no step frequency")?],
    };
    let m = match o.mass {
        Some(m) => m,
        None => median_of(&spread_all, "mass").ok_or("the fits have no mass")?,
    };
    let checks = fs
        .iter()
        .map(|f| ("f_step", *f, "--f-step"))
        .chain([("m", m, "--mass")]);
    for (name, value, option) in checks {
        let range = by_name(name).and_then(|v| v.range).expect("a ranged parameter");
        if !range.contains(value) {
            return Err(format!("{option} {value} is outside {name}'s range {range}").into());
        }
    }
    if !(o.step_length_weight >= 0.0 && o.step_length_weight.is_finite()) {
        return Err(format!(
            "--step-length-weight {} is not a weight (0 or more BW)",
            o.step_length_weight
        )
        .into());
    }
    let regressions: Vec<Regression> = REGRESSIONS
        .iter()
        .map(|(y, x)| regression(&trials, y, x))
        .collect::<Result<_, _>>()?;
    let law = |y: &str| {
        regressions
            .iter()
            .find(|r| r.y == y && r.x == "step_frequency")
            .map(|r| r.line)
            .expect("a regression on step frequency")
    };
    let laws = Laws {
        k_per_kg: law("k/m"),
        lateral_offset: law("lateral_offset"),
        zeta: median_of(&spread_all, "zeta").expect("every fit has zeta"),
    };

    let group_names: Vec<String> = group.iter().map(|t| t.trial.clone()).collect();
    let members: Vec<Member> = if o.no_joint {
        Vec::new()
    } else {
        println!(
            "joint fit of alpha0, l0 and R over the {} `{}` trials…",
            group.len(),
            o.group
        );
        group
            .iter()
            .map(|t| {
                let target = target_of(&o.data, &t.trial)?;
                let (base, lateral) = laws.apply(&Params::default(), target.f_step, target.mass);
                Ok(Member {
                    step_length: target.speed.map(|v| v / target.f_step),
                    target,
                    base,
                    lateral_offset: Some(lateral),
                })
            })
            .collect::<Result<_, String>>()?
    };
    let joint_search = JointSearch {
        population: o.joint_population,
        generations: o.joint_generations,
        mutation: Search::default().mutation,
        refine: o.joint_refine,
        seed: o.seed,
        fitness,
        step_length_weight: o.step_length_weight,
    };
    let clock = std::time::Instant::now();
    let joint = if o.no_joint {
        None
    } else {
        Some(joint_fit(&members, &UNIDENTIFIED, &joint_search)?)
    };
    let seconds = clock.elapsed().as_secs_f64();
    let unidentified: Vec<(String, f64)> = match &joint {
        Some(j) => j.values.clone(),
        None => {
            let best = group
                .iter()
                .min_by(|a, b| a.fitness.total_cmp(&b.fitness))
                .expect("a group of one or more");
            UNIDENTIFIED
                .iter()
                .map(|n| (n.to_string(), *field(n)(&mut best.params.clone())))
                .collect()
        }
    };
    let presets: Vec<Preset> = fs
        .iter()
        .map(|f| preset(&laws, &unidentified, *f, m))
        .collect::<Result<_, _>>()?;
    let paper = Params::default();

    // How the trials' own fits, the joint fit and the paper's default walker fit the
    // group, and the step lengths they walk.
    let mut fitness_table: Vec<(&'static str, f64, Option<f64>)> = Vec::new();
    if !members.is_empty() {
        let own = group.iter().map(|t| t.fitness).sum::<f64>() / group.len() as f64;
        let ratios: Vec<f64> = group
            .iter()
            .filter_map(|t| Some(t.model_step_length? / t.step_length?))
            .collect();
        let own_ratio = (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
        fitness_table.push(("each trial's own fit", own, own_ratio));
        if let Some(j) = &joint {
            fitness_table.push((
                "the joint fit: one alpha0, l0, R; the laws' k, zeta, lateral offset at each trial",
                j.mean_fitness,
                j.step_length_ratio,
            ));
        }
        let (mean, ratio) = group_fitness(&members, &paper, fitness);
        fitness_table.push((
            "the paper's default walker at each trial's mass and step frequency",
            mean,
            ratio,
        ));
    }

    let paper_load = model_footfall(&paper, 1e-3, &Effort::default())
        .ok()
        .map(|(s, _)| s.load(paper.f_step, paper.weight()));
    let measured_loads: Vec<Load> = group.iter().filter_map(|t| t.measured_load).collect();
    let value = |l: &Load, i: usize| load_values(l)[i].2;
    let loads: Vec<LoadRow> = load_values(&presets[0].load)
        .into_iter()
        .enumerate()
        .map(|(i, (quantity, unit, _))| LoadRow {
            measured: spread(&measured_loads.iter().map(|l| value(l, i)).collect::<Vec<_>>()),
            presets: presets.iter().map(|p| value(&p.load, i)).collect(),
            paper_default: paper_load.as_ref().map(|l| value(l, i)),
            quantity,
            unit,
        })
        .collect();

    // The report.
    let mut md = String::new();
    md += &spread_table(
        &format!("The spread over the {} fits of {origin}", trials.len()),
        &spread_all,
    );
    md += "\n";
    md += &spread_table(
        &format!("The spread over the {} `{}` fits", group.len(), o.group),
        &spread_group,
    );
    md += &format!(
        "\nLeast-squares regressions over the {} fits (p: two-sided, slope 0)\n\n",
        trials.len()
    );
    md += &regression_table(&regressions);
    let names: String = presets.iter().map(|p| format!(" {} |", p.name)).collect();
    md += &format!(
        "\nThe typical pedestrian at {} kg\n\n| parameter |{names} from |\n|---|{}---|\n",
        presets[0].params.m,
        "---|".repeat(presets.len())
    );
    let from = |name: &str| match name {
        "m" => if o.mass.is_some() {
            "--mass"
        } else {
            "the fits' median mass"
        }
        .to_string(),
        "f_step" => if o.f_step.is_empty() {
            "the group's median step frequency"
        } else {
            "--f-step"
        }
        .to_string(),
        "k" => format!("m ({}) N/m, the regression of k/m on f", affine(&laws.k_per_kg)),
        "zeta" => "the fits' median".to_string(),
        "phi0" | "theta0" => format!(
            "the lateral offset {} m (its regression on f) at the solved apex length{}",
            affine(&laws.lateral_offset),
            if name == "theta0" {
                format!(": the fits' {THETA0} unless phi0 is at its bound 1.5")
            } else {
                String::new()
            }
        ),
        n if UNIDENTIFIED.contains(&n) => match &joint {
            Some(_) => format!("the joint fit over the `{}` trials", o.group),
            None => format!("the best-fitting `{}` trial (--no-joint)", o.group),
        },
        _ => "the paper's default".to_string(),
    };
    for (i, (name, _)) in presets[0].parameters.iter().enumerate() {
        let values: String = presets
            .iter()
            .map(|p| format!(" {} |", p.parameters[i].1))
            .collect();
        md += &format!("| {name} |{values} {} |\n", from(name));
    }
    for (what, of) in [
        (
            "speed (m/s)",
            (|p: &Preset| format!("{:.3}", p.speed)) as fn(&Preset) -> String,
        ),
        ("step length (m)", |p| format!("{:.3}", p.step_length)),
        ("step width (m)", |p| format!("{:.3}", p.step_width)),
        ("lateral offset (m)", |p| format!("{:.4}", p.lateral_offset)),
    ] {
        let values: String = presets.iter().map(|p| format!(" {} |", of(p))).collect();
        md += &format!("| its gait: {what} |{values} the periodic solve |\n");
    }
    if !fitness_table.is_empty() {
        md += &format!(
            "\nMean fitness over the {} `{}` trials (BW), and the mean model / measured step length\n\n| parameters | mean fitness | step length ratio |\n|---|---|---|\n",
            members.len(),
            o.group
        );
        for (what, value, ratio) in &fitness_table {
            md += &format!(
                "| {what} | {value:.4} | {} |\n",
                ratio.map_or("-".into(), |r| format!("{r:.3}"))
            );
        }
    }
    md += &format!(
        "\nLoads: the {} measured `{}` trials against the typical pedestrian and the paper's default walker\n\n",
        measured_loads.len(),
        o.group
    );
    md += &load_table(&loads, &presets, &format!("`{}`", o.group));
    print!("{md}");
    if let Some(j) = &joint {
        println!(
            "joint fit: {} candidates over {} trials in {seconds:.1} s (population {}, {} generations, {} Nelder–Mead iterations)",
            j.evaluations,
            members.len(),
            o.joint_population,
            o.joint_generations,
            o.joint_refine
        );
    }

    std::fs::create_dir_all(&o.out)?;
    let folder = o.presets.clone().unwrap_or_else(|| o.out.clone());
    std::fs::create_dir_all(&folder)?;
    let mut written = Vec::new();
    for p in &presets {
        let path = folder.join(format!("{}.ssv", p.name));
        std::fs::write(&path, ssv(&p.name, &p.params))?;
        written.push(path.display().to_string());
    }
    let paper_path = folder.join("paper.ssv");
    std::fs::write(&paper_path, ssv("paper", &paper))?;
    let report = Report {
        fits: origin.clone(),
        trials: trials.len(),
        group: &o.group,
        group_trials: group_names,
        spread_all,
        spread_group,
        regressions: &regressions,
        laws,
        joint: joint.as_ref(),
        joint_search: joint.as_ref().map(|_| joint_search),
        presets: &presets,
        group_fitness: fitness_table,
        loads: &loads,
    };
    let json_path = o.out.join("population.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&report)?)?;
    std::fs::write(o.out.join("population.md"), &md)?;
    let png = o.out.join("population_k.png");
    let walk1 = trials.iter().any(|t| t.trial == "walk1");
    let caption = format!(
        "{} fits. {CITATION}{}",
        trials.len(),
        if walk1 {
            " walk1: BMClab (M. Duarte, UFABC), CC-BY-4.0."
        } else {
            ""
        }
    );
    let typical: Vec<Params> = presets.iter().map(|p| p.params).collect();
    plot_population(&png, &trials, &regressions, &typical, &caption)?;
    for p in &presets {
        println!("\n{} walks with:\n  {}", p.name, walk_line(&p.params));
    }
    println!(
        "wrote {}, {}, {}, {} and {}",
        json_path.display(),
        o.out.join("population.md").display(),
        png.display(),
        written.join(", "),
        paper_path.display()
    );
    println!("{CITATION}");
    if walk1 {
        println!("{WALK1_CITATION}");
    }
    Ok(())
}

/// The figure: k against step frequency with its regression line, k/m against step
/// frequency with the preset's law, and k against body mass; a subject's trials
/// joined by a grey line.
fn plot_population(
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        // Sorted 1, 2, 4, 8, 16: h = 4 p, so q1 = x_1 = 2, the median x_2 = 4, q3 = 8.
        let s = spread(&[16.0, 1.0, 8.0, 2.0, 4.0]).unwrap();
        assert_eq!(
            (s.n, s.min, s.q1, s.median, s.q3, s.max),
            (5, 1.0, 2.0, 4.0, 8.0, 16.0)
        );
        // Four values: h = 0.75 for q1, so 1 + 0.75 (2 − 1); the median halfway 2–4.
        let s = spread(&[1.0, 2.0, 4.0, 8.0]).unwrap();
        assert!(
            (s.q1 - 1.75).abs() < 1e-15 && (s.median - 3.0).abs() < 1e-15,
            "{s:?}"
        );
        assert!((s.q3 - 5.0).abs() < 1e-15, "{s:?}"); // 4 + 0.25 (8 − 4)
        assert_eq!(spread(&[]), None);
        assert_eq!(spread(&[3.0]).unwrap().q3, 3.0);
    }

    #[test]
    fn three_points_give_the_hand_computed_line_and_the_cauchy_p_value() {
        // x 0, 1, 2 and y 1, 2, 4: S_xx = 2, S_xy = 3, so b = 1.5, a = 7/3 − 1.5 = 5/6;
        // residuals 1/6, −1/3, 1/6: SSE = 1/6, s² = 1/6 (one degree of freedom);
        // S_yy = 14/3, r² = 9 / (2 · 14/3) = 27/28.
        let l = regress(&[0.0, 1.0, 2.0], &[1.0, 2.0, 4.0]).unwrap();
        assert!((l.slope - 1.5).abs() < 1e-14, "{l:?}"); // measured 0
        assert!((l.intercept - 5.0 / 6.0).abs() < 1e-14, "{l:?}"); // measured 1.1e-16
        assert!((l.r2 - 27.0 / 28.0).abs() < 1e-14, "{l:?}"); // measured 1.1e-16
        let s = (1.0f64 / 6.0).sqrt();
        assert!((l.residual_sd - s).abs() < 1e-14);
        assert!((l.slope_se - s / 2f64.sqrt()).abs() < 1e-14);
        // SE(a) = s sqrt(1/3 + 1/2).
        assert!((l.intercept_se - s * (5.0f64 / 6.0).sqrt()).abs() < 1e-14);
        // One degree of freedom: Student's t is Cauchy, p = 1 − (2/π) atan|t|.
        let t = 1.5 / (s / 2f64.sqrt());
        let p = 1.0 - 2.0 / PI * t.atan();
        assert!((l.p - p).abs() < 1e-13, "{} against {p}", l.p); // measured 2.8e-17
    }

    #[test]
    fn the_p_value_of_two_degrees_of_freedom_is_the_closed_form() {
        // x 1…4, y 2, 1, 4, 3: S_xx = 5, S_xy = 3, S_yy = 5, so b = 0.6, a = 2.5 − 1.5.
        let l = regress(&[1.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0]).unwrap();
        assert!((l.slope - 0.6).abs() < 1e-14, "{l:?}");
        assert!((l.intercept - 1.0).abs() < 1e-14, "{l:?}");
        // Two degrees of freedom: P(|T| > t) = 1 − t / sqrt(t² + 2).
        let t = l.slope / l.slope_se;
        let p = 1.0 - t / (t * t + 2.0).sqrt();
        assert!((l.p - p).abs() < 1e-13, "{} against {p}", l.p); // measured 1.1e-16
                                                                 // r² = S_xy² / (S_xx S_yy) = 9 / 25.
        assert!((l.r2 - 0.36).abs() < 1e-14);
    }

    #[test]
    fn an_exact_line_has_no_residual_and_a_constant_x_none() {
        let x = [1.7, 1.8, 2.0, 2.3, 2.6];
        let y: Vec<f64> = x.iter().map(|f| 9000.0 * f + 4000.0).collect();
        let l = regress(&x, &y).unwrap();
        assert!(
            (l.slope - 9000.0).abs() < 1e-8 && (l.intercept - 4000.0).abs() < 1e-8,
            "{l:?}"
        );
        assert!(
            l.residual_sd < 1e-8 && l.p < 1e-12 && (l.r2 - 1.0).abs() < 1e-14,
            "{l:?}"
        );
        assert!(regress(&[2.0; 4], &[1.0, 2.0, 3.0, 4.0])
            .unwrap_err()
            .contains("constant"));
        assert!(regress(&[1.0, 2.0], &[1.0, 2.0]).unwrap_err().contains("3"));
    }

    #[test]
    fn the_within_subject_slope_is_the_paired_differences_slope() {
        // Two trials a subject: the fixed-effects slope is Σ Δx Δy / Σ Δx², with the
        // residuals Δy − b Δx over √2, on G − 1 degrees of freedom.
        let x = [1.7, 2.1, 1.9, 2.4, 1.6, 2.0, 1.8];
        let y = [20.0, 27.0, 31.0, 40.0, 15.0, 19.0, 60.0];
        let subject = ["a", "a", "b", "b", "c", "c", "alone"];
        let w = within_subject(&x, &y, &subject).unwrap();
        let pairs = [(0.4, 7.0), (0.5, 9.0), (0.4, 4.0)];
        let b = pairs.iter().map(|(dx, dy)| dx * dy).sum::<f64>()
            / pairs.iter().map(|(dx, _)| dx * dx).sum::<f64>();
        let sse: f64 = pairs.iter().map(|(dx, dy)| (dy - b * dx).powi(2) / 2.0).sum();
        let s = (sse / 2.0).sqrt();
        let se = s / (pairs.iter().map(|(dx, _)| dx * dx / 2.0).sum::<f64>()).sqrt();
        assert_eq!((w.subjects, w.n), (3, 6));
        assert!((w.slope - b).abs() < 1e-12, "{} against {b}", w.slope); // measured 1.8e-15
        assert!((w.slope_se - se).abs() < 1e-12, "{} against {se}", w.slope_se);
        let t = b / se;
        assert!((w.p - (1.0 - t / (t * t + 2.0).sqrt())).abs() < 1e-12, "{w:?}");
        // A level for each subject: the pooled slope sees the "alone" subject, this one
        // does not.
        assert!(within_subject(&x[..3], &y[..3], &subject[..3]).is_err());
    }

    /// A target made by the model at `truth` (its mass and step frequency) with white
    /// noise of 0.005 BW, as `calibrate`'s synthetic trial.
    fn synthetic(name: &str, truth: &Params, seed: u64) -> Target {
        crate::calibrate::synthetic_target(name, truth, 0.005, seed)
    }

    /// Two trials made by the model with one alpha0 and l0 at different step
    /// frequencies, masses and stiffnesses (k/m = 150 + 120 f): the joint fit of alpha0
    /// and l0 finds the shared values, each trial at its own k.
    #[test]
    fn a_joint_fit_recovers_the_parameters_two_synthetic_trials_share() {
        let shared = Params {
            alpha0: 0.34,
            l0: 0.85,
            zeta: 0.0,
            ..Params::default()
        };
        let k_per_kg = |f: f64| 150.0 + 120.0 * f;
        let trial = |m: f64, f: f64| Params {
            m,
            f_step: f,
            k: m * k_per_kg(f),
            ..shared
        };
        let truths = [trial(62.0, 1.75), trial(78.0, 2.15)];
        let members: Vec<Member> = truths
            .iter()
            .enumerate()
            .map(|(i, t)| Member {
                target: synthetic(&format!("synthetic {i}"), t, 0x2545_f491_4f6c_dd1d + i as u64),
                // Wrong shared values in the base: the fit must move them.
                base: Params {
                    alpha0: 0.3,
                    l0: 1.0,
                    ..*t
                },
                lateral_offset: None,
                step_length: None,
            })
            .collect();
        let search = JointSearch {
            population: 20,
            generations: 10,
            mutation: 0.01,
            refine: 120,
            seed: 3,
            fitness: Fitness::ThreeAxis([1.0; 3]),
            step_length_weight: 0.0,
        };
        let fit = joint_fit(&members, &["alpha0", "l0"], &search).unwrap();
        println!("{fit:?}");
        let value = |n: &str| fit.values.iter().find(|(m, _)| m == n).unwrap().1;
        // Measured: alpha0 0.33996, l0 0.85022, mean fitness 0.00501 BW (the noise's
        // 0.005), each trial 0.00504 and 0.00499, in 451 candidates.
        assert!(
            (value("alpha0") - 0.34).abs() < 2e-3,
            "alpha0 {}",
            value("alpha0")
        );
        assert!((value("l0") - 0.85).abs() < 5e-3, "l0 {}", value("l0"));
        assert!(fit.mean_fitness < 0.0055, "mean fitness {}", fit.mean_fitness);
        for m in &fit.members {
            assert!(m.fitness < 0.006, "{:?}", fit.members);
        }
        // One trial alone at the shared values fits as well as the pair's mean; with the
        // other trial's stiffness (k/m at the wrong f), it does not.
        let wrong = Params {
            k: truths[1].k / truths[1].m * truths[0].m,
            ..truths[0]
        };
        let (mean, _) = group_fitness(&members[..1], &wrong, Fitness::ThreeAxis([1.0; 3]));
        assert!(mean > 5.0 * fit.mean_fitness, "{mean}");
    }

    #[test]
    fn the_lateral_angles_give_back_the_lateral_offset() {
        let l = 0.78;
        let (theta0, phi0) = lateral_angles(0.02, l, 0.04);
        assert_eq!(theta0, 0.04, "the fits' theta0 where phi0 can give the offset");
        assert!((l * theta0.sin() * phi0.sin() - 0.02).abs() < 1e-15);
        // More than θ0 = 0.04 can give (l sin 0.04 sin 1.5 = 0.0311 m): φ0 at its bound
        // and θ0 raised.
        let (theta0, phi0) = lateral_angles(0.035, l, 0.04);
        assert_eq!(phi0, 1.5);
        assert!(
            theta0 > 0.04 && (l * theta0.sin() * phi0.sin() - 0.035).abs() < 1e-15,
            "{theta0}"
        );
    }

    fn fit_json(trial: &str, k: f64, f: f64, mass: f64, offset: &str) -> String {
        format!(
            r#"{{"trial": "{trial}", "parameters": [["k", {k}], ["zeta", 0.0], ["alpha0", 0.3], ["R", 0.1]],
                "fitness": 0.05, "gait": {{"lateral_offset": {offset}}},
                "search": {{"fitness": "Vertical"}},
                "measured": {{"speed": null, "step_frequency": {f}, "step_length": null, "mass": {mass}}}}}"#
        )
    }

    #[test]
    fn the_reader_takes_every_parameter_by_name_and_names_what_is_wrong() {
        let fits = [
            fit_json("s1_C4_01", 20000.0, 1.8, 70.0, "0.02"),
            fit_json("s1_C5_01", 26000.0, 2.2, 70.0, "0.015"),
            fit_json("s2_C4_01", 30000.0, 1.9, 80.0, "null"),
        ];
        let text = format!("[{}]", fits.join(","));
        let (trials, fitness) = read_fits(&text, "f.json").unwrap();
        assert_eq!(fitness, Fitness::Vertical);
        assert_eq!(trials[1].subject, "s1");
        assert_eq!(trials[1].params.k, 26000.0);
        assert_eq!(trials[1].params.r_foot, 0.1);
        assert_eq!(
            trials[1].params.l0,
            Params::default().l0,
            "not given: the default"
        );
        assert_eq!(
            (trials[1].params.m, trials[1].params.f_step),
            (70.0, 2.2),
            "the trial's"
        );
        assert_eq!(trials[2].lateral_offset, None);
        assert_eq!(trials[0].lateral_offset, Some(0.02));
        let error = |t: &str| read_fits(t, "f.json").unwrap_err();
        assert!(error("[{").contains("f.json is not valid JSON"));
        assert!(error(&format!("[{}]", fits[..2].join(","))).contains("2 fits"));
        let bad = text.replace("[\"R\", 0.1]", "[\"radius\", 0.1]");
        assert!(error(&bad).contains("s1_C4_01 (fit #1): `radius` is not a model parameter"));
        let bad = text.replacen("\"mass\": 70", "\"mass\": null", 1);
        assert!(error(&bad).contains("measured.mass is null"));
    }

    #[test]
    fn the_preset_follows_the_laws_and_walks() {
        // Laws that give the paper's default walker at 1.8 Hz and 80 kg: k/m 250 N/m per
        // kg, lateral offset 0.0303 m.
        let flat = |v: f64| Line {
            n: 10,
            slope: 0.0,
            intercept: v,
            r2: 0.0,
            slope_se: 1.0,
            intercept_se: 1.0,
            p: 1.0,
            residual_sd: 0.0,
        };
        let laws = Laws {
            k_per_kg: Line {
                slope: 100.0,
                intercept: 70.0,
                ..flat(0.0)
            },
            lateral_offset: flat(0.0303),
            zeta: 0.04,
        };
        let d = Params::default();
        let joint = [
            ("alpha0".to_string(), d.alpha0),
            ("l0".into(), d.l0),
            ("R".into(), d.r_foot),
        ];
        let p = preset(&laws, &joint, 1.8, 80.0).unwrap();
        assert_eq!(p.params.k, 80.0 * 250.0);
        assert_eq!(p.name, "typical_1.80Hz");
        assert!((p.lateral_offset - 0.0303).abs() < 1e-4, "{}", p.lateral_offset); // rounding of φ0
                                                                                   // The paper's default φ0 (1.5) gives 0.031 m (docs/model.md §7): near it.
        assert!((p.params.phi0 - d.phi0).abs() < 0.1, "{}", p.params.phi0);
        assert!(
            (p.load.mean_vertical - 1.0).abs() < 1e-3,
            "{}",
            p.load.mean_vertical
        );
        let text = ssv(&p.name, &p.params);
        assert!(
            text.contains("name=\"typical_1.80Hz\"")
                && text.contains("name=\"k\"><ssv:Real value=\"20000.0\"")
        );
        assert!(walk_line(&p.params).contains("--set k=20000 --set zeta=0.04"));
    }
}
