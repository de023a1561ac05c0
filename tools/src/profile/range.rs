//! Where a profile stays within a threshold of the optimum: the range of a parameter
//! that the data cannot tell from the optimum's value.

use serde::Serialize;

use super::profiles::Profile;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::with;
    use crate::profile::profiles::grid;
    use crate::profile::refit::Point;
    use walker3d::Params;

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
}
