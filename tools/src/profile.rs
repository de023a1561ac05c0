//! Identifiability profiles of the calibration (issue 8): the profile likelihood of
//! Raue et al. (2009), "Structural and practical identifiability analysis of partially
//! observed dynamical models by exploiting the profile likelihood", Bioinformatics 25:
//! 1923–1929, with the fit's fitness in place of the likelihood.
//!
//! With F(p) the fitness of a parameter set p (`calibrate::Fitness`, BW) and p̂ its
//! minimiser over the fitted parameters' bounds (`calibrate::FITTED`), the profile of
//! parameter i and its rise above the optimum are
//!
//! ```text
//! PF_i(v) = min { F(p) : p_i = v, every other fitted p_j within its bounds },
//! ΔF_i(v) = PF_i(v) − F(p̂).
//! ```
//!
//! Raue et al. threshold −2 log L with a χ² quantile; the fitness here is an RMSE whose
//! residual is mostly model error, not independent noise, so no χ² quantile applies and
//! the thresholds t are in BW: {v : ΔF_i(v) ≤ t} is the range of p_i that the data
//! cannot tell from the optimum at t. A parameter is practically identified at t when
//! that range ends inside its bounds on both sides; a profile that stays within t over
//! the whole bounds marks a parameter the data do not determine (structurally, when the
//! forces do not depend on it at all).
//!
//! **Each profile point is a refit** of the other fitted parameters with p_i = v: the
//! genetic algorithm (`calibrate::fit`), then a Nelder–Mead polish (in coordinates
//! scaled to the bounds, projected onto them) from the two best of three starts (the
//! GA's best, the neighbouring point's refit and p̂), the better kept. The points are refitted outward from the
//! optimum's own value in two chains (continuation). At the optimum's value the refit
//! starts from the GA alone, without p̂: its fitness against F(p̂) measures how well the
//! refits converge (the profile there is the better of the two). p̂ is the full fit
//! (`walker3d fit`'s search, then the polish); where a refit finds a fitness lower by
//! more than a margin, the search had stopped in another valley, and the profiles start
//! again from that refit. The rises are measured from the lowest fitness found.
//!
//! **The grid** of a parameter spans its bounds, denser near the optimum v̂: on a side of
//! length L, the points v̂ ± L (j/s)², j = 1…s. **A range's end** is interpolated
//! between the last grid point within t and the first beyond it, linearly in √ΔF: exact
//! for a parabolic profile around its minimum.

use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use walker3d::measured::fit::Target;
use walker3d::measured::schreiber::read_trial;
use walker3d::variables::{by_name, Access};
use walker3d::Params;

use crate::calibrate::{self, Fitness, Search, FITTED};

/// A candidate the model cannot walk scores this (as the GA's penalty): above any
/// walking candidate.
const NO_GAIT: f64 = 10.0;

/// How the profiles of one trial are computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Settings {
    /// The full fit's search (its fitness is every refit's too).
    pub fit: Search,
    /// Each profile point's genetic algorithm (its fitness is `fit`'s).
    pub refit: Search,
    /// Each Nelder–Mead polish: at most this many walks per start.
    pub polish_evaluations: usize,
    /// A polish stops when its simplex's fitness values agree to this (BW) and its
    /// vertices to 1e-4 of the bounds' widths.
    pub polish_tolerance: f64,
    /// A refit this much (BW) below the full fit makes it the optimum, and the profiles
    /// start again, at most `restarts` times.
    pub restart_margin: f64,
    pub restarts: usize,
}

impl Default for Settings {
    /// The command line's defaults: `walker3d fit`'s search (the paper's GA and its
    /// refinement) on the three-axis fitness for the full fit; for the refits a smaller
    /// GA and up to 600 polishing walks per start (docs/identifiability.md measures how
    /// well they converge).
    fn default() -> Self {
        let fit = Search {
            fitness: Fitness::ThreeAxis([1.0, 1.0, 1.0]),
            ..Search::default()
        };
        Self {
            fit,
            // The refits' polish is their refinement.
            refit: Search {
                population: 40,
                generations: 15,
                refine: None,
                ..fit
            },
            polish_evaluations: 600,
            polish_tolerance: 1e-6,
            restart_margin: 2e-4,
            restarts: 1,
        }
    }
}

/// One fit: the parameters, what they score, and what it took.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Point {
    /// Every model parameter (the target's mass and step frequency).
    #[serde(skip)]
    pub params: Params,
    /// The fitness and the RMSE per axis (x, y, z), BW; `NO_GAIT` and zeros where the
    /// parameters have no gait.
    pub fitness: f64,
    pub rmse: [f64; 3],
    /// What `calibrate::fit` alone reached (the GA, and its refinement where the search
    /// has one), before the polish.
    pub ga_fitness: f64,
    /// Walks evaluated (GA and polish).
    pub evaluations: usize,
}

impl Point {
    /// The value of the fitted parameter `name`.
    pub fn value(&self, name: &str) -> f64 {
        value_of(&self.params, name)
    }

    pub fn walks(&self) -> bool {
        self.fitness < NO_GAIT
    }
}

/// The profile of one parameter: its grid's refits in increasing value.
#[derive(Clone, Debug)]
pub struct Profile {
    pub parameter: &'static str,
    pub bounds: [f64; 2],
    /// The grid values and, at each, the refit.
    pub points: Vec<(f64, Point)>,
    /// The index in `points` of the optimum's own value.
    pub at_optimum: usize,
    /// The refit at that value from the GA alone, without the optimum as a start: how
    /// well the refits converge.
    pub unseeded: Point,
}

/// Where a profile stays within a threshold of the optimum: the connected range around
/// its lowest point, with its ends interpolated (in √ΔF) between grid points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Range {
    pub low: f64,
    pub high: f64,
    /// Whether the range reaches the bound on that side (the profile never rose
    /// above the threshold there).
    pub low_at_bound: bool,
    pub high_at_bound: bool,
    /// Whether some grid point outside the range is within the threshold too (a
    /// second valley).
    pub elsewhere: bool,
}

impl Range {
    /// Practically identified at this threshold: the range ends inside the bounds on
    /// both sides, with no second valley.
    pub fn identified(&self) -> bool {
        !self.low_at_bound && !self.high_at_bound && !self.elsewhere
    }

    /// What the data say of the parameter at this threshold: "identified", an "upper
    /// limit" or a "lower limit" only (the range reaches one bound), or "not" (both).
    pub fn verdict(&self) -> &'static str {
        match (self.low_at_bound, self.high_at_bound, self.elsewhere) {
            (false, false, false) => "identified",
            (true, false, false) => "upper limit",
            (false, true, false) => "lower limit",
            (true, true, _) => "not",
            _ => "two valleys",
        }
    }
}

/// The bounds of the fitted parameter `name`.
pub fn bounds(name: &str) -> Option<[f64; 2]> {
    FITTED.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// The `&'static` name in [`FITTED`] equal to `name`.
fn fitted_name(name: &str) -> Option<&'static str> {
    FITTED.iter().find(|(n, _)| *n == name).map(|(n, _)| *n)
}

fn field(name: &str) -> fn(&mut Params) -> &mut f64 {
    match by_name(name).map(|v| v.access) {
        Some(Access::Model(field)) => field,
        _ => unreachable!("{name} is a model parameter of the variable table"),
    }
}

fn value_of(params: &Params, name: &str) -> f64 {
    let mut p = *params;
    *field(name)(&mut p)
}

fn with(params: &Params, name: &str, value: f64) -> Params {
    let mut p = *params;
    *field(name)(&mut p) = value;
    p
}

/// The fitness and per-axis RMSE of `params` on `target`; `NO_GAIT` without a gait.
pub fn evaluate(target: &Target, params: &Params, fitness: &Fitness) -> (f64, [f64; 3]) {
    match target.errors(params) {
        Ok(e) => (fitness.of(&e), e.whole),
        Err(_) => (NO_GAIT, [0.0; 3]),
    }
}

/// Nelder–Mead on the unit cube (points projected onto it), from `start`, with initial
/// steps `step`, restarted from its best until a restart gains less than `tolerance`:
/// the best point, its value and the evaluations used (at most `budget`, plus one).
fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    start: &[f64],
    step: f64,
    budget: usize,
    tolerance: f64,
) -> (Vec<f64>, f64, usize) {
    let n = start.len();
    let clamp = |x: Vec<f64>| x.into_iter().map(|u| u.clamp(0.0, 1.0)).collect::<Vec<_>>();
    let mut best = clamp(start.to_vec());
    let mut best_value = f(&best);
    let mut used = 1;
    if n == 0 {
        return (best, best_value, used);
    }
    loop {
        let before = best_value;
        let mut simplex = vec![(best.clone(), best_value)];
        for i in 0..n {
            let mut x = best.clone();
            x[i] += if x[i] + step <= 1.0 { step } else { -step };
            let v = f(&x);
            simplex.push((x, v));
            used += 1;
        }
        let toward =
            |a: &[f64], b: &[f64], t: f64| clamp(a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect());
        while used < budget {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            let spread = simplex[n].1 - simplex[0].1;
            let size = simplex
                .iter()
                .flat_map(|(x, _)| x.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
                .fold(0.0, f64::max);
            if spread <= tolerance && size <= 1e-4 {
                break;
            }
            let centroid: Vec<f64> = (0..n)
                .map(|j| simplex[..n].iter().map(|(x, _)| x[j]).sum::<f64>() / n as f64)
                .collect();
            let worst = simplex[n].clone();
            let reflected = toward(&centroid, &worst.0, -1.0);
            let fr = f(&reflected);
            used += 1;
            if fr < simplex[0].1 {
                let expanded = toward(&centroid, &worst.0, -2.0);
                let fe = f(&expanded);
                used += 1;
                simplex[n] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
            } else if fr < simplex[n - 1].1 {
                simplex[n] = (reflected, fr);
            } else {
                let (contracted, limit) = if fr < worst.1 {
                    (toward(&centroid, &reflected, 0.5), fr)
                } else {
                    (toward(&centroid, &worst.0, 0.5), worst.1)
                };
                let fc = f(&contracted);
                used += 1;
                if fc < limit {
                    simplex[n] = (contracted, fc);
                } else {
                    let first = simplex[0].0.clone();
                    for vertex in simplex.iter_mut().skip(1) {
                        vertex.0 = toward(&first, &vertex.0, 0.5);
                        vertex.1 = f(&vertex.0);
                        used += 1;
                    }
                }
            }
        }
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[0].1 < best_value {
            (best, best_value) = simplex[0].clone();
        }
        if before - best_value < tolerance || used >= budget {
            return (best, best_value, used);
        }
    }
}

/// Polishes `start` by Nelder–Mead over the parameters `free` (names of [`FITTED`]),
/// the others kept at `start`'s: the polished parameters, their fitness, the walks used.
fn polish(
    target: &Target,
    start: &Params,
    free: &[&str],
    fitness: &Fitness,
    settings: &Settings,
) -> (Params, f64, usize) {
    let ranges: Vec<[f64; 2]> = free.iter().map(|n| bounds(n).expect("a fitted name")).collect();
    let params_at = |u: &[f64]| {
        let mut p = *start;
        for ((name, [lo, hi]), u) in free.iter().zip(&ranges).zip(u) {
            *field(name)(&mut p) = lo + u * (hi - lo);
        }
        p
    };
    let unit: Vec<f64> = free
        .iter()
        .zip(&ranges)
        .map(|(name, [lo, hi])| (value_of(start, name) - lo) / (hi - lo))
        .collect();
    let objective = |u: &[f64]| evaluate(target, &params_at(u), fitness).0;
    let (u, value, used) = nelder_mead(
        &objective,
        &unit,
        0.05,
        settings.polish_evaluations,
        settings.polish_tolerance,
    );
    (params_at(&u), value, used)
}

/// Fits the parameters `free` (names of [`FITTED`]) to `target`, the others at
/// `base`'s values: the GA of `search`, then the polish of the two best of its best and
/// `starts` (their `free` values; the others are replaced by `base`'s), the best kept.
fn fit_and_polish(
    target: &Target,
    base: &Params,
    free: &[&str],
    search: &Search,
    starts: &[Params],
    settings: &Settings,
) -> Point {
    let ga = calibrate::fit(target, base, search, free, |_| {});
    let mut evaluations = ga.evaluations;
    let mut best = (ga.params, ga.fitness);
    let mut candidates = vec![(ga.params, ga.fitness)];
    for s in starts {
        let mut p = *base;
        for name in free {
            *field(name)(&mut p) = value_of(s, name);
        }
        // The same start twice (the optimum is the first neighbour's refit) is one.
        if candidates.iter().all(|(q, _)| *q != p) {
            candidates.push((p, evaluate(target, &p, &search.fitness).0));
            evaluations += 1;
        }
    }
    // A start far worse than the others rarely polishes to the best, and one without a
    // gait not at all: two polishes are what the budget allows.
    candidates.retain(|(_, f)| *f < NO_GAIT);
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (start, _) in candidates.iter().take(2) {
        let (p, f, used) = polish(target, start, free, &search.fitness, settings);
        evaluations += used;
        if f < best.1 {
            best = (p, f);
        }
    }
    let params = target.fixing(&best.0);
    let (fitness, rmse) = evaluate(target, &params, &search.fitness);
    Point {
        params,
        fitness,
        rmse,
        ga_fitness: ga.fitness,
        evaluations,
    }
}

/// The full fit: every parameter of `free` fitted by the GA of `settings.fit` and
/// polished, the others at `base`'s values.
pub fn optimum(target: &Target, base: &Params, free: &[&str], settings: &Settings) -> Point {
    fit_and_polish(target, base, free, &settings.fit, &[], settings)
}

/// The grid of `points` values of `name` across its bounds, denser near `optimum`
/// (which is one of them): `optimum ± L (j/s)²`, j = 1…s, on each side of length L,
/// the points shared between the sides in proportion to their lengths.
pub fn grid(name: &str, optimum: f64, points: usize) -> Vec<f64> {
    let [lo, hi] = bounds(name).expect("a fitted name");
    let optimum = optimum.clamp(lo, hi);
    let others = points.saturating_sub(1);
    let width = hi - lo;
    let (below_length, above_length) = (optimum - lo, hi - optimum);
    // A side shorter than 1 % of the bounds' width (an optimum on its bound) gets no
    // points, a longer one at least one.
    let below = if below_length <= 0.01 * width {
        0
    } else if above_length <= 0.01 * width {
        others
    } else {
        ((others as f64 * below_length / width).round() as usize).clamp(1, others.saturating_sub(1).max(1))
    }
    .min(others);
    let above = others - below;
    // The last point of a side is its bound itself.
    let side = move |count: usize, sign: f64, bound: f64| {
        (1..=count).map(move |j| match j == count {
            true => bound,
            false => optimum + sign * (bound - optimum).abs() * (j as f64 / count as f64).powi(2),
        })
    };
    let mut values: Vec<f64> = side(below, -1.0, lo).collect();
    values.push(optimum);
    values.extend(side(above, 1.0, hi));
    values.sort_by(f64::total_cmp);
    values.dedup();
    values
}

/// The profile of `name` on `target` at the grid `values` (which should hold the
/// optimum's own value): at each, the other parameters of `free` refitted with `name`
/// fixed, the parameters outside `free` at `optimum`'s values. The value nearest
/// `optimum`'s is refitted first, from the GA alone; the others outward from it, each
/// polished from its neighbour's refit too. The two directions run in parallel.
pub fn profile(
    target: &Target,
    optimum: &Params,
    name: &str,
    values: &[f64],
    free: &[&str],
    settings: &Settings,
) -> Profile {
    let name = fitted_name(name).expect("a profiled parameter is one of FITTED");
    let others: Vec<&str> = free.iter().copied().filter(|n| *n != name).collect();
    let mut values = values.to_vec();
    values.sort_by(f64::total_cmp);
    let own = value_of(optimum, name);
    let at_optimum = (0..values.len())
        .min_by(|&a, &b| (values[a] - own).abs().total_cmp(&(values[b] - own).abs()))
        .expect("a grid of at least one value");
    let refit = |value: f64, starts: &[Params]| {
        fit_and_polish(
            target,
            &with(optimum, name, value),
            &others,
            &settings.refit,
            starts,
            settings,
        )
    };
    let unseeded = refit(values[at_optimum], &[]);
    // The optimum is itself a point of the profile at its own value.
    let centre = match values[at_optimum] == own {
        true => {
            let (fitness, rmse) = evaluate(target, optimum, &settings.refit.fitness);
            let own = Point {
                params: target.fixing(optimum),
                fitness,
                rmse,
                ga_fitness: fitness,
                evaluations: 1,
            };
            if own.fitness < unseeded.fitness {
                own
            } else {
                unseeded
            }
        }
        false => unseeded,
    };
    let chain = |indices: Vec<usize>| {
        let mut last = centre;
        let mut out = Vec::new();
        for i in indices {
            last = refit(values[i], &[last.params, *optimum]);
            out.push((values[i], last));
        }
        out
    };
    let (mut below, above) = rayon::join(
        || chain((0..at_optimum).rev().collect()),
        || chain((at_optimum + 1..values.len()).collect()),
    );
    below.reverse();
    let mut points = below;
    points.push((values[at_optimum], centre));
    points.extend(above);
    Profile {
        parameter: name,
        bounds: bounds(name).expect("a fitted name"),
        points,
        at_optimum,
        unseeded,
    }
}

/// The range of `profile` within `threshold` (BW) of `reference` (the optimum's
/// fitness).
pub fn within(profile: &Profile, reference: f64, threshold: f64) -> Range {
    let rise: Vec<f64> = profile
        .points
        .iter()
        .map(|(_, p)| p.fitness - reference)
        .collect();
    let value = |i: usize| profile.points[i].0;
    let lowest = (0..rise.len())
        .min_by(|&a, &b| rise[a].total_cmp(&rise[b]))
        .expect("a profile of at least one point");
    // Linear in √ΔF between an inside point a and an outside point b; where b has no
    // gait, its penalty says nothing of where the rise crosses: the range ends at a.
    let crossing = |a: usize, b: usize| {
        if !profile.points[b].1.walks() {
            return value(a);
        }
        let (ra, rb) = (rise[a].max(0.0).sqrt(), rise[b].sqrt());
        value(a) + (threshold.sqrt() - ra) / (rb - ra) * (value(b) - value(a))
    };
    let mut first = lowest;
    while first > 0 && rise[first - 1] <= threshold {
        first -= 1;
    }
    let mut last = lowest;
    while last + 1 < rise.len() && rise[last + 1] <= threshold {
        last += 1;
    }
    let low_at_bound = first == 0;
    let high_at_bound = last + 1 == rise.len();
    let outside = (0..rise.len()).filter(|&i| i < first || i > last);
    Range {
        low: if low_at_bound {
            value(0)
        } else {
            crossing(first, first - 1)
        },
        high: if high_at_bound {
            value(last)
        } else {
            crossing(last, last + 1)
        },
        low_at_bound,
        high_at_bound,
        elsewhere: outside.clone().any(|i| rise[i] <= threshold),
    }
}

/// A trial's profiles: the full fit and each profiled parameter's profile.
pub struct TrialProfiles {
    pub trial: String,
    pub optimum: Point,
    pub profiles: Vec<Profile>,
    /// The lowest fitness found anywhere (the full fit's or a refit's): the reference
    /// of the rises.
    pub reference: f64,
    /// How often the profiles were started again from a better optimum that a refit
    /// found.
    pub restarts: usize,
    pub seconds: f64,
}

/// The full fit of every parameter of [`FITTED`] to `target` and the profiles of
/// `profiled` (names of [`FITTED`]) on grids of `points` values, computed in parallel.
/// Where a refit finds a fitness lower than the full fit's by more than
/// `settings.restart_margin` (the GA stopped in another valley), that refit, polished
/// in every parameter, becomes the optimum and the profiles are computed again, at most
/// `settings.restarts` times.
pub fn profiles(target: &Target, profiled: &[&str], points: usize, settings: &Settings) -> TrialProfiles {
    let clock = Instant::now();
    let free = calibrate::all_fitted();
    let mut optimum = optimum(target, &Params::default(), &free, settings);
    let mut restarts = 0;
    loop {
        let profiles: Vec<Profile> = profiled
            .par_iter()
            .map(|name| {
                let values = grid(name, optimum.value(name), points);
                profile(target, &optimum.params, name, &values, &free, settings)
            })
            .collect();
        let lowest = profiles
            .iter()
            .flat_map(|p| p.points.iter().map(|(_, q)| *q))
            .min_by(|a, b| a.fitness.total_cmp(&b.fitness))
            .filter(|q| q.fitness < optimum.fitness - settings.restart_margin);
        match lowest {
            Some(better) if restarts < settings.restarts => {
                let (params, _, used) =
                    polish(target, &better.params, &free, &settings.fit.fitness, settings);
                let params = target.fixing(&params);
                let (fitness, rmse) = evaluate(target, &params, &settings.fit.fitness);
                optimum = Point {
                    params,
                    fitness,
                    rmse,
                    evaluations: optimum.evaluations + used,
                    ..optimum
                };
                restarts += 1;
            }
            _ => {
                let reference = profiles
                    .iter()
                    .flat_map(|p| p.points.iter().map(|(_, q)| q.fitness))
                    .fold(optimum.fitness, f64::min);
                return TrialProfiles {
                    trial: target.name.clone(),
                    optimum,
                    profiles,
                    reference,
                    restarts,
                    seconds: clock.elapsed().as_secs_f64(),
                };
            }
        }
    }
}

/// `walker3d profile`'s options.
#[derive(clap::Args, Debug, Clone)]
pub struct ProfileOptions {
    #[command(flatten)]
    pub data: crate::options::DataOption,
    /// The trials to profile, comma-separated, e.g. 2014004_C4_02,2014004_C5_01.
    #[arg(long, value_delimiter = ',', default_value = "2014004_C4_02")]
    pub trial: Vec<String>,
    /// The parameters to profile (each refitting the other five), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "k,zeta,alpha0,l0,R,phi0")]
    pub parameters: Vec<String>,
    /// Grid values per parameter across its bounds, the optimum's included, denser
    /// near it.
    #[arg(long, default_value_t = 9)]
    pub points: usize,
    /// Three-axis RMSE weighted by --weights (the fit command's default) or the
    /// vertical RMSE alone (the paper's).
    #[arg(long, value_parser = ["three-axis", "vertical"], default_value = "three-axis")]
    pub fitness: String,
    /// Weights of the fore-aft, lateral and vertical RMSE in the three-axis fitness.
    #[arg(long, value_delimiter = ',', num_args = 3, default_values_t = [1.0, 1.0, 1.0])]
    pub weights: Vec<f64>,
    /// Rises of the fitness above the optimum (BW) whose ranges are reported.
    #[arg(long, value_delimiter = ',', default_values_t = [0.001, 0.005])]
    pub thresholds: Vec<f64>,
    /// Population of each profile point's genetic algorithm.
    #[arg(long, default_value_t = Settings::default().refit.population)]
    pub population: usize,
    /// Generations of each profile point's genetic algorithm.
    #[arg(long, default_value_t = Settings::default().refit.generations)]
    pub generations: u64,
    /// Population of the full fit's genetic algorithm (then refined as `walker3d fit`
    /// does).
    #[arg(long, default_value_t = Settings::default().fit.population)]
    pub fit_population: usize,
    /// Generations of the full fit's genetic algorithm.
    #[arg(long, default_value_t = Settings::default().fit.generations)]
    pub fit_generations: u64,
    /// Most walks of each Nelder–Mead polish (one per start).
    #[arg(long, default_value_t = Settings::default().polish_evaluations)]
    pub polish: usize,
    /// How often the profiles may start again from a better optimum that a refit finds
    /// (the full fit's GA having stopped in another valley).
    #[arg(long, default_value_t = Settings::default().restarts)]
    pub restarts: usize,
    /// Seed of the genetic algorithms' random numbers.
    #[arg(long, default_value_t = Search::default().seed)]
    pub seed: u64,
    /// Folder for profile.csv, ranges.csv and a PNG per trial.
    #[arg(long, default_value = "target/profile")]
    pub out: PathBuf,
}

impl ProfileOptions {
    fn settings(&self) -> Result<Settings, String> {
        if self.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
            || self.weights.iter().sum::<f64>() <= 0.0
        {
            return Err(format!(
                "--weights {:?}: need three non-negative weights, not all zero",
                self.weights
            ));
        }
        if let Some(t) = self.thresholds.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
            return Err(format!("--thresholds: {t} is not a positive rise in BW"));
        }
        if self.points < 2 {
            return Err(format!("--points {}: a profile needs at least 2", self.points));
        }
        if self.population < 2 || self.fit_population < 2 {
            return Err("--population and --fit-population: at least 2".into());
        }
        let fitness = match self.fitness.as_str() {
            "vertical" => Fitness::Vertical,
            _ => Fitness::ThreeAxis([self.weights[0], self.weights[1], self.weights[2]]),
        };
        let defaults = Settings::default();
        let fit = Search {
            population: self.fit_population,
            generations: self.fit_generations,
            seed: self.seed,
            fitness,
            ..defaults.fit
        };
        Ok(Settings {
            fit,
            refit: Search {
                population: self.population,
                generations: self.generations,
                seed: self.seed,
                fitness,
                ..defaults.refit
            },
            polish_evaluations: self.polish,
            restarts: self.restarts,
            ..defaults
        })
    }

    fn profiled(&self) -> Result<Vec<&'static str>, String> {
        let mut names = Vec::new();
        for name in &self.parameters {
            let known = fitted_name(name).ok_or_else(|| {
                format!(
                    "--parameters: {name} is not a fitted parameter (the fitted ones: {})",
                    calibrate::all_fitted().join(", ")
                )
            })?;
            if !names.contains(&known) {
                names.push(known);
            }
        }
        Ok(names)
    }
}

/// `walker3d profile`: the full fit and the profiles of each trial, printed, as CSV and
/// as a PNG.
pub fn run(o: &ProfileOptions) -> Result<(), Box<dyn std::error::Error>> {
    let settings = o.settings()?;
    let profiled = o.profiled()?;
    let mut thresholds = o.thresholds.clone();
    thresholds.sort_by(f64::total_cmp);
    std::fs::create_dir_all(&o.out)?;
    let mut all = Vec::new();
    for name in &o.trial {
        let trial = read_trial(&o.data.schreiber()?, name).map_err(|e| format!("--trial {name}: {e}"))?;
        let target = Target::of_trial(&trial);
        eprintln!(
            "{name}: full fit and {} profiles of {} points ({} threads)…",
            profiled.len(),
            o.points,
            rayon::current_num_threads()
        );
        let result = profiles(&target, &profiled, o.points, &settings);
        print_summary(&result, &thresholds);
        let png = o.out.join(format!("profile_{name}.png"));
        plot_profiles(&png, &result, &thresholds, &o.fitness)?;
        all.push(result);
    }
    let csv = o.out.join("profile.csv");
    std::fs::write(&csv, profile_csv(&all))?;
    let ranges = o.out.join("ranges.csv");
    std::fs::write(&ranges, ranges_csv(&all, &thresholds))?;
    println!(
        "wrote {}, {} and a PNG per trial in {}",
        csv.display(),
        ranges.display(),
        o.out.display()
    );
    println!("Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0.");
    Ok(())
}

fn print_summary(r: &TrialProfiles, thresholds: &[f64]) {
    let o = &r.optimum;
    println!(
        "{}: optimum fitness {:.5} BW (its GA {:.5}), RMSE x / y / z {:.4} / {:.4} / {:.4} BW; lowest found {:.5} BW; \
         {} restart(s) from a better refit; {:.0} s",
        r.trial, o.fitness, o.ga_fitness, o.rmse[0], o.rmse[1], o.rmse[2], r.reference, r.restarts, r.seconds
    );
    let header: String = thresholds
        .iter()
        .map(|t| format!("  within +{t} BW{:>19}", ""))
        .collect();
    println!("  parameter   optimum  GA-started refit at it (ΔF){header}  max ΔF on grid");
    for p in &r.profiles {
        let own = o.value(p.parameter);
        let ranges: String = thresholds
            .iter()
            .map(|&t| {
                let range = within(p, r.reference, t);
                let end = |v: f64, bound: bool| format!("{}{}", if bound { "|" } else { "" }, short(v));
                format!(
                    "  {:>10} – {:<10} {:<11}",
                    end(range.low, range.low_at_bound),
                    end(range.high, range.high_at_bound),
                    range.verdict()
                )
            })
            .collect();
        let max_rise = p
            .points
            .iter()
            .map(|(_, q)| q.fitness - r.reference)
            .fold(f64::MIN, f64::max);
        println!(
            "  {:<9} {:>9}  {:+.5}                {ranges}  {:.4}",
            p.parameter,
            short(own),
            p.unseeded.fitness - o.fitness,
            max_rise
        );
    }
    println!(
        "  (| marks a range that reaches the bound: the profile stays within the threshold there; \
         a grid point without a gait scores {NO_GAIT} BW)"
    );
}

/// A value to four significant digits.
fn short(v: f64) -> String {
    if v.abs() >= 1000.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.4}")
    }
}

fn profile_csv(all: &[TrialProfiles]) -> String {
    let names = calibrate::all_fitted();
    let mut s = format!(
        "trial,parameter,value,fitness,rise,rmse_x,rmse_y,rmse_z,ga_fitness,evaluations,{}\n",
        names.join(",")
    );
    let mut row = |trial: &str, parameter: &str, value: String, p: &Point, reference: f64| {
        let values: Vec<String> = names.iter().map(|n| format!("{:?}", p.value(n))).collect();
        s += &format!(
            "{trial},{parameter},{value},{:?},{:?},{:?},{:?},{:?},{:?},{},{}\n",
            p.fitness,
            p.fitness - reference,
            p.rmse[0],
            p.rmse[1],
            p.rmse[2],
            p.ga_fitness,
            p.evaluations,
            values.join(",")
        );
    };
    for r in all {
        row(&r.trial, "optimum", String::new(), &r.optimum, r.reference);
        for profile in &r.profiles {
            for (v, p) in &profile.points {
                row(&r.trial, profile.parameter, format!("{v:?}"), p, r.reference);
            }
        }
    }
    s
}

fn ranges_csv(all: &[TrialProfiles], thresholds: &[f64]) -> String {
    let mut s = String::from(
        "trial,parameter,optimum,threshold,low,high,low_at_bound,high_at_bound,elsewhere,verdict,unseeded_refit_at_optimum_minus_fit,restarts,seconds\n",
    );
    for r in all {
        for p in &r.profiles {
            for &t in thresholds {
                let range = within(p, r.reference, t);
                s += &format!(
                    "{},{},{:?},{t},{:?},{:?},{},{},{},{},{:?},{},{:.1}\n",
                    r.trial,
                    p.parameter,
                    r.optimum.value(p.parameter),
                    range.low,
                    range.high,
                    range.low_at_bound,
                    range.high_at_bound,
                    range.elsewhere,
                    range.verdict(),
                    p.unseeded.fitness - r.optimum.fitness,
                    r.restarts,
                    r.seconds
                );
            }
        }
    }
    s
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The model's own forces at `truth` plus white noise of 0.005 BW on every axis, as
    /// in calibrate's identification test.
    fn synthetic_target(truth: &Params) -> Target {
        calibrate::synthetic_target("synthetic", truth, 0.005, 0x2545_f491_4f6c_dd1d)
    }

    fn truth() -> Params {
        Params {
            m: 70.0,
            k: 24_000.0,
            zeta: 0.06,
            alpha0: 0.36,
            f_step: 1.9,
            phi0: 1.0,
            ..Params::default()
        }
    }

    /// Small budgets: the tests' refits have two or three free parameters.
    fn small() -> Settings {
        let fit = Search {
            population: 16,
            generations: 5,
            fitness: Fitness::ThreeAxis([1.0, 1.0, 1.0]),
            refine: None,
            ..Search::default()
        };
        Settings {
            fit,
            refit: fit,
            polish_evaluations: 300,
            polish_tolerance: 1e-7,
            restart_margin: 2e-4,
            restarts: 0,
        }
    }

    #[test]
    fn the_stiffness_profile_has_a_sharp_minimum_at_the_truth() {
        let truth = truth();
        let target = synthetic_target(&truth);
        let values = [0.95 * truth.k, truth.k, 1.05 * truth.k];
        let p = profile(&target, &truth, "k", &values, &["k", "zeta", "alpha0"], &small());
        let fitness: Vec<f64> = p.points.iter().map(|(_, q)| q.fitness).collect();
        println!("k profile at -5 %, truth, +5 %: {fitness:?}");
        assert_eq!(p.at_optimum, 1);
        // At the truth the refit that does not start from it is at the noise, 0.005 BW
        // on each axis (measured 0.00504 BW), and finds the other two parameters back
        // (measured: zeta 0.0599, alpha0 0.36002 rad).
        let at_truth = p.unseeded;
        assert!((at_truth.fitness - 0.005).abs() < 2e-4, "{at_truth:?}");
        println!(
            "at the truth: zeta {}, alpha0 {}",
            at_truth.value("zeta"),
            at_truth.value("alpha0")
        );
        assert!(
            (at_truth.value("zeta") - truth.zeta).abs() < 0.005,
            "{at_truth:?}"
        );
        assert!(
            (at_truth.value("alpha0") - truth.alpha0).abs() < 1e-3,
            "{at_truth:?}"
        );
        // 5 % off, zeta and alpha0 refitted cannot make up for it: measured rises
        // 0.0038 and 0.0033 BW, against the 0.001 BW threshold.
        for f in [fitness[0], fitness[2]] {
            assert!(f - fitness[1] > 0.002, "{fitness:?}");
        }
        let range = within(&p, fitness[1], 0.001);
        assert!(range.identified(), "{range:?}");
        assert!(range.low > values[0] && range.high < values[2], "{range:?}");
    }

    /// θ0 = 0 puts the apex leg upright: the lateral offset l sin θ0 sin φ0
    /// (docs/model.md §7, eq. 6) is zero whatever φ0, the gait is planar, and φ0 cannot
    /// enter the forces. With θ0 = 0.04 the same profile rises: φ0 sets the lateral
    /// force.
    #[test]
    fn the_lateral_angle_profile_is_flat_when_the_gait_is_planar_and_not_otherwise() {
        let values = [0.2, 1.0, 1.4];
        let free = ["k", "phi0"];
        let planar = Params {
            theta0: 0.0,
            ..truth()
        };
        let target = synthetic_target(&planar);
        let p = profile(&target, &planar, "phi0", &values, &free, &small());
        let fitness: Vec<f64> = p.points.iter().map(|(_, q)| q.fitness).collect();
        let spread =
            fitness.iter().fold(f64::MIN, |a, &b| a.max(b)) - fitness.iter().fold(f64::MAX, |a, &b| a.min(b));
        println!("planar phi0 profile: {fitness:?}, spread {spread:e}");
        // Measured spread: 4.5e-9 BW (the same gait at every φ0; what is left is the
        // polish of k).
        assert!(spread < 1e-6, "{fitness:?}");
        let range = within(&p, fitness[1], 0.001);
        assert_eq!(range.verdict(), "not", "{range:?}");

        let lateral = truth();
        let target = synthetic_target(&lateral);
        let p = profile(&target, &lateral, "phi0", &values, &free, &small());
        let fitness: Vec<f64> = p.points.iter().map(|(_, q)| q.fitness).collect();
        println!("3D phi0 profile: {fitness:?}");
        // Measured: φ0 = 0.2 rises by 0.0063 BW above the truth's 1.0.
        assert!(fitness[0] - fitness[1] > 0.003, "{fitness:?}");
    }

    /// An exact parabola ΔF = c (v − v̂)² sampled on the grid: the interpolated range is
    /// v̂ ± √(t / c), and it reaches a bound only where the parabola stays below t.
    #[test]
    fn ranges_of_a_parabolic_profile_are_exact() {
        let (v_hat, c) = (0.31, 2.0);
        let values = grid("alpha0", v_hat, 9);
        assert_eq!(values.len(), 9, "{values:?}");
        assert_eq!(values.first(), Some(&0.2));
        assert_eq!(values.last(), Some(&0.6));
        assert!(values.contains(&v_hat));
        let point = |v: f64| Point {
            params: with(&Params::default(), "alpha0", v),
            fitness: 0.05 + c * (v - v_hat) * (v - v_hat),
            rmse: [0.0; 3],
            ga_fitness: 0.0,
            evaluations: 0,
        };
        let profile = Profile {
            parameter: "alpha0",
            bounds: [0.2, 0.6],
            points: values.iter().map(|&v| (v, point(v))).collect(),
            at_optimum: values.iter().position(|&v| v == v_hat).unwrap(),
            unseeded: point(v_hat),
        };
        for t in [0.001, 0.005] {
            let r = within(&profile, 0.05, t);
            let half = (t / c).sqrt();
            assert!((r.low - (v_hat - half)).abs() < 1e-12, "{r:?}");
            assert!((r.high - (v_hat + half)).abs() < 1e-12, "{r:?}");
            assert!(r.identified());
        }
        // 0.2 is 0.11 below v̂: ΔF = 0.0242 there, so at t = 0.03 the range reaches the
        // lower bound but not the upper (0.6 is 0.29 above: ΔF = 0.168).
        let r = within(&profile, 0.05, 0.03);
        assert!(r.low_at_bound && !r.high_at_bound && !r.identified(), "{r:?}");
        assert_eq!(r.verdict(), "upper limit");
        assert!((r.high - (v_hat + (0.03 / c).sqrt())).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn nelder_mead_finds_a_minimum_inside_and_one_on_a_bound() {
        let bowl = |u: &[f64]| (u[0] - 0.3).powi(2) + 10.0 * (u[1] - 0.7).powi(2) + (u[2] - 1.4).powi(2);
        let (u, value, used) = nelder_mead(&bowl, &[0.9, 0.1, 0.5], 0.05, 2000, 1e-12);
        println!("{u:?} {value:e} {used}");
        // The third coordinate's minimum is outside the cube: the projected optimum is
        // at its bound, 1, where the value is 0.4² = 0.16.
        assert!((u[0] - 0.3).abs() < 1e-4 && (u[1] - 0.7).abs() < 1e-4, "{u:?}");
        assert!((u[2] - 1.0).abs() < 1e-6, "{u:?}");
        assert!((value - 0.16).abs() < 1e-7, "{value}");
        assert!(used <= 2001);
    }
}
