//! The profiles: each parameter's grid across its bounds, refitted outward from the
//! optimum in two chains, and a trial's profiles started again from a better optimum
//! that a refit finds.

use std::time::Instant;

use rayon::prelude::*;
use walker3d::measured::fit::Target;
use walker3d::Params;

use super::refit::{evaluate, fit_and_polish, optimum, polish, Point, Settings};
use crate::calibrate;
use crate::calibrate::{bounds, fitted_name, value_of, with};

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

/// The full fit of every parameter of [`calibrate::FITTED`] to `target` and the profiles
/// of `profiled` (names of [`calibrate::FITTED`]) on grids of `points` values, computed
/// in parallel. Where a refit finds a fitness lower than the full fit's by more than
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::{Fitness, Search};
    use crate::profile::range::within;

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
}
