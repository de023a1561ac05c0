//! Identifiability profiles of the calibration: the profile likelihood of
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
//!
//! The parts: `refit` (one fit: the GA and the polish, on `nelder_mead`), `profiles`
//! (the grids and the chains of refits along them, and the restarts), `range` (where a
//! profile stays within a threshold), `report` (the printed summary and the CSVs) and
//! `figure` (the PNG).

use std::path::PathBuf;

use walker3d::measured::fit::Target;
use walker3d::measured::schreiber::read_trial;

use crate::calibrate::{self, Fitness, Search};

mod figure;
mod nelder_mead;
mod profiles;
mod range;
mod refit;
mod report;

pub use crate::calibrate::bounds;
pub use figure::plot_profiles;
pub use profiles::{grid, profile, profiles, Profile, TrialProfiles};
pub use range::{within, Range};
pub use refit::{evaluate, optimum, Point, Settings};

use crate::calibrate::fitted_name;
use report::{print_summary, profile_csv, ranges_csv};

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
