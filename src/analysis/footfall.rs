//! What one stance of each foot says of a pedestrian's load: each footfall's shape
//! (peaks, valley, stance time, braking, propulsion, lateral peak; `metrics::Footfall`)
//! and the periodic load that the two footfalls make when a walk repeats them at the
//! step frequency, with its dynamic load factors. A force plate records a footfall of
//! each foot (Schreiber & Moissenet 2019); the model's periodic gait is such a repeat
//! exactly; so the model and the measurement are compared on the same construction.
//!
//! # The periodic load
//! With step period T = 1/f, the left footfall L(t) (t from its touchdown) starting at
//! 0 and the right R(t) at T, repeated every gait cycle 2T, the total force is
//!
//! ```text
//! F(t) = Σ_n [L(t − 2nT) + R(t − T − 2nT)].
//! ```
//!
//! Its Fourier coefficient at ν_j = j / (2T) is
//!
//! ```text
//! c_j = (1 / 2T) [L̂(ν_j) + e^(−2πi ν_j T) R̂(ν_j)],   X̂(ν) = ∫ X(t) e^(−2πi ν t) dt,
//! ```
//!
//! the integrals over each footfall (a stance longer than a cycle wraps, which the sum
//! over n does for it). The load factor of a sine at ν_j is α = 2|c_j| / G, the
//! convention of `crate::analysis::metrics`: vertically and fore-aft at i f (j = 2i), laterally at
//! (i − ½) f (j = 2i − 1), i = 1, 2, 3. c_0 / G is the mean vertical force in body
//! weights: 1 when each step's vertical impulse is the body weight times the step
//! period, as on any periodic walk. The integrals are sums over the samples (rectangle
//! rule at the record's interval), exact for the DFT of a sampled repeat.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::analysis::metrics::Footfall;

/// The load of a pedestrian repeating one footfall of each foot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Load {
    pub left: Footfall,
    pub right: Footfall,
    /// Step frequency, Hz.
    pub step_frequency: f64,
    /// Time with both feet on the ground per step, s (mean stance minus step period;
    /// negative would be a flight phase).
    pub double_support: f64,
    /// Load factors of the total force: vertical and fore-aft at f, 2f, 3f, lateral at
    /// f/2, 3f/2, 5f/2.
    pub dlf_vertical: [f64; 3],
    pub dlf_longitudinal: [f64; 3],
    pub dlf_lateral: [f64; 3],
    /// Mean total vertical force, body weights.
    pub mean_vertical: f64,
}

impl Load {
    /// The load of the left footfall `left` and the right `right` (N on the walker,
    /// sampled every `dt` from touchdown) repeated at step frequency `f_step` (Hz), in
    /// body weights of `body_weight` (N).
    pub fn of(left: &[[f64; 3]], right: &[[f64; 3]], dt: f64, f_step: f64, body_weight: f64) -> Load {
        let period = 1.0 / f_step;
        let coefficient = |axis: usize, j: usize| {
            let nu = j as f64 * f_step / 2.0;
            let transform = |x: &[[f64; 3]], start: f64| {
                x.iter().enumerate().fold((0.0, 0.0), |(re, im), (n, f)| {
                    let w = -2.0 * PI * nu * (start + n as f64 * dt);
                    (re + f[axis] * w.cos() * dt, im + f[axis] * w.sin() * dt)
                })
            };
            let (lr, li) = transform(left, 0.0);
            let (rr, ri) = transform(right, period);
            (lr + rr).hypot(li + ri) / (2.0 * period)
        };
        let factors = |axis: usize, j: [usize; 3]| j.map(|j| 2.0 * coefficient(axis, j) / body_weight);
        let left_shape = Footfall::of(left, dt, body_weight);
        let right_shape = Footfall::of(right, dt, body_weight);
        Load {
            left: left_shape,
            right: right_shape,
            step_frequency: f_step,
            double_support: (left_shape.duration + right_shape.duration) / 2.0 - period,
            dlf_vertical: factors(2, [2, 4, 6]),
            dlf_longitudinal: factors(0, [2, 4, 6]),
            dlf_lateral: factors(1, [1, 3, 5]),
            mean_vertical: coefficient(2, 0) / body_weight,
        }
    }

    /// The mean of the two footfalls' value of `f`.
    pub fn mean(&self, f: impl Fn(&Footfall) -> f64) -> f64 {
        (f(&self.left) + f(&self.right)) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::metrics::{FootSeries, ForceSeries, GaitMetrics};

    /// A stance of `n` samples: a two-humped vertical force, braking then propulsion,
    /// a medial lateral force of sign `side`.
    fn stance(n: usize, side: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                let s = (i as f64 + 0.5) / n as f64;
                // Two peaks, the second higher, as people's.
                let z = 900.0 * ((PI * s).sin() + 0.25 * (3.0 * PI * s).sin()) * (1.0 + 0.1 * s);
                [-120.0 * (2.0 * PI * s).sin(), side * 40.0 * (PI * s).sin(), z]
            })
            .collect()
    }

    #[test]
    fn the_load_of_two_footfalls_equals_the_dft_of_the_walk_they_repeat() {
        // A walk that repeats the footfalls exactly: 25 steps of 500 samples at 1 ms
        // (2 Hz), stances of 620 samples. Its record's load factors by the DFT over a
        // window of whole cycles (crate::analysis::metrics) are an independent computation.
        let (dt, step, length) = (1e-3, 500, 620);
        let (left, right) = (stance(length, -1.0), stance(length, 1.0));
        let n = 26 * step + length;
        let mut series = ForceSeries {
            t0: 0.0,
            dt,
            left: FootSeries::default(),
            right: FootSeries::default(),
        };
        for j in 0..n {
            for (k, foot, shape) in [(0, &mut series.left, &left), (1, &mut series.right, &right)] {
                // Foot k touches down at samples (2m + k)·step + 1.
                let since = (j as i64 - 1 - k * step as i64).rem_euclid(2 * step as i64) as usize;
                let on = since < length && j > k as usize * step;
                foot.contact.push(on);
                foot.force.push(if on { shape[since] } else { [0.0; 3] });
            }
        }
        let weight = 700.0 * 1.2;
        let record = GaitMetrics::compute(&series, weight).unwrap();
        let load = Load::of(&left, &right, dt, 2.0, weight);
        println!(
            "{load:?}\n{:?} {:?} {:?}",
            record.dlf_vertical, record.dlf_lateral, record.dlf_longitudinal
        );
        for i in 0..3 {
            // Measured: agreement to 1e-13 (sums of the same samples in another order).
            assert!((load.dlf_vertical[i] - record.dlf_vertical[i]).abs() < 1e-11);
            assert!((load.dlf_lateral[i] - record.dlf_lateral[i]).abs() < 1e-11);
            assert!((load.dlf_longitudinal[i] - record.dlf_longitudinal[i]).abs() < 1e-11);
        }
        assert!((load.mean_vertical - record.mean_vertical).abs() < 1e-11);
        assert!((load.double_support - 0.12).abs() < 1e-12);
        assert!(
            (load.mean(|f| f.duration) - record.stance_time).abs() < 1e-12,
            "{} {}",
            load.mean(|f| f.duration),
            record.stance_time
        );
        assert!((load.left.vertical_peaks.0 - record.vertical_peaks.0).abs() < 1e-12);
        assert!((load.right.vertical_peaks.1 - record.vertical_peaks.1).abs() < 1e-12);
        assert!(load.left.vertical_peaks.1 > load.left.vertical_peaks.0 + 0.01);
        assert!(load.left.valley < load.left.vertical_peaks.0 - 0.05);
        // Something to compare: the load factors are not all zero.
        assert!(load.dlf_vertical[0] > 0.01 && load.dlf_vertical[1] > 0.01 && load.dlf_lateral[0] > 0.01);
    }

    #[test]
    fn mirrored_lateral_forces_add_at_half_the_step_frequency_and_same_sided_ones_cancel() {
        let (dt, length) = (1e-3, 620);
        let left = stance(length, -1.0);
        let right = stance(length, 1.0);
        let weight = 840.0;
        let symmetric = Load::of(&left, &right, dt, 2.0, weight);
        // Medial forces of opposite sign one step apart add at f/2: twice one foot's.
        let alone = Load::of(&left, &[], dt, 2.0, weight);
        assert!((symmetric.dlf_lateral[0] - 2.0 * alone.dlf_lateral[0]).abs() < 1e-12);
        assert!((symmetric.mean_vertical - 2.0 * alone.mean_vertical).abs() < 1e-12);
        // Both feet pushing the same way: the f/2 component cancels.
        let same_side = Load::of(&left, &left, dt, 2.0, weight);
        assert!(same_side.dlf_lateral[0] < 1e-12, "{:?}", same_side.dlf_lateral);
    }
}
