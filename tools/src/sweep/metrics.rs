//! The metrics of a point (forces in body weights G = m g; `walker3d::analysis::metrics`):
//! * stance time = samples × dt from touchdown to liftoff; double support per step =
//!   stance time − 1 / f_step;
//! * first vertical peak = max F_z over the stance's first half, second = max over its
//!   second half, valley = min F_z between the two peaks' instants;
//! * braking = min F_x, propulsion = max F_x, lateral peak = max |F_y|, lateral mean =
//!   mean F_y of the left foot (negative: medial);
//! * load factors α = 2 |c_j| / G of the total force's Fourier coefficients at f, 2f, 3f
//!   (vertical, fore-aft) and f/2, 3f/2, 5f/2 (lateral); mean vertical force c_0 / G;
//! * the gait's speed, step length and step width.

use super::evaluation::Outcome;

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
