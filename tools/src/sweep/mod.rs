//! `walker3d sweep`: the source paper's parametric studies. One or two model
//! parameters, by their FMU names, take evenly spaced values; the others keep their
//! defaults or the values `--set` gives. At each point the model's periodic gait is
//! solved and its left foot's stance taken from touchdown to liftoff
//! (`walker3d::measured::fit::model_footfall`, the right foot's is its mirror image); the load
//! of the two footfalls repeated at the step frequency (`walker3d::analysis::footfall::Load`)
//! gives the point's metrics.
//!
//! A point where the model has no gait (or whose parameters no walker can have) keeps
//! its place in the results with the error instead of the metrics.
//!
//! The parts: `grid` (the swept axes and their points), `evaluation` (the model at
//! each point), `metrics` (what is reported of a point), `tables` (sweep.csv and the
//! printed table) and `figures` (the PNGs).

use std::path::PathBuf;
use std::time::Instant;

use walker3d::variables::Access;
use walker3d::Params;

use crate::options::{parse_setting, Setting, Value};

mod evaluation;
mod figures;
mod grid;
mod metrics;
mod tables;

pub use evaluation::{evaluate, sweep, Outcome, Point};
pub use figures::{plot_grid, plot_metrics, plot_stances};
pub use grid::{parse_axis, Axis, Grid};
pub use metrics::{metric, Metric, METRICS};
pub use tables::{csv, table};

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
