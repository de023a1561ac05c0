//! The joint fit of the parameters the data do not identify (α0, l0, R trade off): one
//! set minimising the mean fitness over a group of trials J (by default the
//! comfortable `_C4_` ones), each at its own mass m_j and step frequency f_j and the
//! laws' k_j = m_j (a + b f_j), d_y,j = a' + b' f_j,
//!
//! ```text
//! Φ(α0, l0, R) = (1 / |J|) Σ_j F_j(α0, l0, R; m_j, f_j, k_j, ζ, d_y,j)
//!              + w |mean_j (L_model,j / L_j) − 1|,
//! ```
//!
//! with the fits' fitness F_j (`calibrate::Fitness`) and trial j's measured step
//! length L_j: the forces leave α0, l0 and R on a valley of near-equal fitness, and
//! the step length, which they do not see, picks a point on it (w BW per unit of
//! relative error; 0: the forces alone). The search is the paper's genetic algorithm
//! (`crate::ga`) and a Nelder–Mead refinement, like `calibrate::fit`.

use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::State;
use metaheuristics_nature as mh;
use serde::Serialize;
use walker3d::measured::fit::{errors, model_footfall, Target, FIT_EFFORT};
use walker3d::walker::gait_solve::Effort;
use walker3d::Params;

use super::lateral::{lateral_angles, THETA0};
use crate::calibrate::{bounds, field};
use crate::calibrate::{Fitness, FITTED};

/// A candidate of the joint fit that some trial cannot walk scores this (BW), as in
/// `calibrate`: worse than any walking candidate.
const PENALTY: f64 = 10.0;

/// The parameters a joint fit moves by default: those the data do not identify.
pub const UNIDENTIFIED: [&str; 3] = ["alpha0", "l0", "R"];

/// One trial of a joint fit: its target, its parameters outside the joint fit's (k, ζ
/// and the rest), the lateral offset its θ0 and φ0 are to give (none: as `base` has
/// them) and its measured step length (m; none: no step-length term).
pub struct Member {
    pub target: Target,
    pub base: Params,
    pub lateral_offset: Option<f64>,
    pub step_length: Option<f64>,
}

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
        bounds: free
            .iter()
            .map(|n| bounds(n).expect("a fitted parameter"))
            .collect(),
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
