//! The model at a point of the grid: its periodic gait, the left foot's stance and the
//! load of the two footfalls, or why it does not walk.

use rayon::prelude::*;
use walker3d::analysis::footfall::Load;
use walker3d::measured::fit::{model_footfall, Stance};
use walker3d::walker::gait_solve::Effort;
use walker3d::Params;

use super::grid::Grid;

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
