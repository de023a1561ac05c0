//! Gait metrics of sampled ground reaction forces: what a force-plate laboratory
//! reports of a walk (per-stance force peaks, stance and double-support times, step
//! frequency) and what a bridge engineer's load model is made of (dynamic load
//! factors of the total force). Pure functions over uniformly sampled series; they
//! work the same on the model's outputs and on a measurement (`crate::measured`).
//!
//! Axes are the project's: x forward (walking direction), y lateral to the walker's
//! left, z up; forces are ground reaction forces on the walker, N.
//!
//! # Definitions
//! * A *stance* is a maximal run of samples with the foot's contact flag set. It is
//!   *complete* if it touches neither end of the record. Its touchdown is taken half a
//!   sample before its first contact sample and its liftoff half a sample after its
//!   last, so the stance time is (number of contact samples) × dt, an unbiased
//!   estimate for any phase of the events relative to the samples.
//! * Per-stance metrics (in body weights G): first vertical peak = max F_z over the
//!   first half of the stance, second peak = max over the second half, valley = min F_z
//!   between the instants of the two peaks (for a single-humped force the valley equals
//!   the lower peak); braking = min F_x, propulsion = max F_x, lateral peak = max |F_y|,
//!   mean lateral = mean F_y over the stance (its sign tells the side: the lateral GRF
//!   points medially, so it is negative on the left foot and positive on the right).
//!   [`GaitMetrics`] reports their means over every complete stance of both feet.
//! * Step frequency f = 1 / (mean interval between successive touchdowns of
//!   alternate feet), over every touchdown in the record.
//! * Cycle metrics are taken over an analysis window of a whole number of gait
//!   cycles (a gait cycle is two steps): from a touchdown at which the other foot is
//!   on the ground (so a foot that walked off the instrumented area cannot fake a
//!   flight phase) to the latest touchdown of the same foot. Double-support fraction =
//!   (samples with both feet in contact) / (samples in the window).
//! * Dynamic load factors (Sétra 2006 / fib Bulletin 32 convention): the total force
//!   F = F_left + F_right is written as a Fourier series in the window,
//!   F_z(t) = G (1 + Σ_i α_i sin(2π i f t + φ_i)) vertically and
//!   F_x(t) = G Σ_i α_i sin(2π i f t + φ_i) longitudinally, with f the step frequency,
//!   and F_y(t) = G Σ_i α_i sin(2π (i − ½) f t + φ_i) laterally, whose fundamental is at
//!   half the step frequency because the lateral force changes sign with the foot.
//!   α_i = (amplitude of the DFT of F at that harmonic) / G, the DFT evaluated at the
//!   exact harmonic of the window: the window holds N_steps steps, so harmonic i of the
//!   step frequency makes exactly i·N_steps cycles in it (no leakage for a periodic
//!   force), and the lateral harmonics (i − ½)·N_steps cycles (N_steps is even).

use std::fmt;

/// One foot's force and contact flag, sampled uniformly.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FootSeries {
    /// Ground reaction force on the walker [F_x, F_y, F_z], N.
    pub force: Vec<[f64; 3]>,
    /// Whether the foot is on the ground at each sample.
    pub contact: Vec<bool>,
}

/// Both feet's forces, sampled every `dt` seconds from time `t0`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceSeries {
    pub t0: f64,
    pub dt: f64,
    pub left: FootSeries,
    pub right: FootSeries,
}

/// Left or right foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Foot {
    Left,
    Right,
}

impl Foot {
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }
}

impl fmt::Display for Foot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Foot::Left => "left",
            Foot::Right => "right",
        })
    }
}

impl ForceSeries {
    /// Number of samples (both feet must have the same).
    pub fn len(&self) -> usize {
        self.left.force.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn foot(&self, foot: Foot) -> &FootSeries {
        match foot {
            Foot::Left => &self.left,
            Foot::Right => &self.right,
        }
    }

    /// Time of sample `i`, s.
    pub fn time(&self, i: usize) -> f64 {
        self.t0 + i as f64 * self.dt
    }

    /// Total force (both feet) at sample `i`, N.
    pub fn total(&self, i: usize) -> [f64; 3] {
        let (a, b) = (self.left.force[i], self.right.force[i]);
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }

    /// Checks that the series is usable: a positive finite dt, equal lengths, finite forces.
    pub fn validate(&self) -> Result<(), MetricsError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(MetricsError::Input(format!(
                "the sample interval must be positive, not {}",
                self.dt
            )));
        }
        let n = self.len();
        for (name, s) in [("left", &self.left), ("right", &self.right)] {
            if s.force.len() != n || s.contact.len() != n {
                return Err(MetricsError::Input(format!(
                    "the {name} foot has {} forces and {} contact flags; the left foot has {n} samples",
                    s.force.len(),
                    s.contact.len()
                )));
            }
            if let Some(i) = s.force.iter().position(|f| !f.iter().all(|x| x.is_finite())) {
                return Err(MetricsError::Input(format!(
                    "the {name} foot's force at sample {i} is not finite"
                )));
            }
        }
        Ok(())
    }
}

/// Why metrics could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum MetricsError {
    /// Bad input (lengths, sample interval, body weight).
    Input(String),
    /// The record does not hold enough of a walk (e.g. no complete gait cycle).
    NotEnoughGait(String),
}

impl fmt::Display for MetricsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MetricsError::Input(s) | MetricsError::NotEnoughGait(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for MetricsError {}

/// One stance: the foot and the indices of its first and last contact samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stance {
    pub foot: Foot,
    pub first: usize,
    /// Last contact sample (inclusive).
    pub last: usize,
    /// Whether it touches neither end of the record.
    pub complete: bool,
}

impl Stance {
    /// Number of contact samples.
    pub fn samples(&self) -> usize {
        self.last - self.first + 1
    }

    /// Stance time, s: number of contact samples × dt.
    pub fn duration(&self, dt: f64) -> f64 {
        self.samples() as f64 * dt
    }

    /// Touchdown time (half a sample before the first contact sample), s.
    pub fn touchdown(&self, series: &ForceSeries) -> f64 {
        series.time(self.first) - 0.5 * series.dt
    }
}

/// Every stance of both feet, in order of touchdown.
pub fn stances(series: &ForceSeries) -> Vec<Stance> {
    let mut out = Vec::new();
    for foot in [Foot::Left, Foot::Right] {
        let c = &series.foot(foot).contact;
        let n = c.len();
        let mut i = 0;
        while i < n {
            if c[i] {
                let first = i;
                while i + 1 < n && c[i + 1] {
                    i += 1;
                }
                out.push(Stance {
                    foot,
                    first,
                    last: i,
                    complete: first > 0 && i + 1 < n,
                });
            }
            i += 1;
        }
    }
    out.sort_by_key(|s| (s.first, s.foot == Foot::Right));
    out
}

/// The analysis window: samples `start..end` (end exclusive) span `steps` steps,
/// an even number, from a touchdown to a later touchdown of the same foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    pub start: usize,
    pub end: usize,
    pub steps: usize,
}

impl Window {
    pub fn samples(&self) -> usize {
        self.end - self.start
    }

    pub fn gait_cycles(&self) -> usize {
        self.steps / 2
    }
}

/// The longest window of whole gait cycles (see the module's definitions): from the
/// first touchdown at which the other foot is in contact, to the last touchdown of the
/// same foot after an even number of steps.
pub fn analysis_window(series: &ForceSeries) -> Result<Window, MetricsError> {
    series.validate()?;
    let all = stances(series);
    // Touchdowns proper: stances that begin inside the record.
    let tds: Vec<&Stance> = all.iter().filter(|s| s.first > 0).collect();
    check_alternation(&tds)?;
    let start = tds
        .iter()
        .position(|s| series.foot(s.foot.other()).contact[s.first])
        .ok_or_else(|| {
            MetricsError::NotEnoughGait("no touchdown with the other foot on the ground".into())
        })?;
    let last = tds.len() - 1;
    let steps = (last - start) / 2 * 2;
    if steps < 2 {
        return Err(MetricsError::NotEnoughGait(format!(
            "the record holds {} touchdowns after the first one in double support; a whole gait cycle needs 3",
            tds.len() - start
        )));
    }
    Ok(Window {
        start: tds[start].first,
        end: tds[start + steps].first,
        steps,
    })
}

fn check_alternation(tds: &[&Stance]) -> Result<(), MetricsError> {
    for w in tds.windows(2) {
        if w[0].foot == w[1].foot {
            return Err(MetricsError::NotEnoughGait(format!(
                "two successive touchdowns of the {} foot (samples {} and {}): the feet must alternate",
                w[0].foot, w[0].first, w[1].first
            )));
        }
    }
    Ok(())
}

/// Amplitude and phase of the component of `x` that makes exactly `cycles` cycles
/// over the samples, in the convention x_j ≈ mean + A sin(2π cycles j / n + φ):
/// returns (A, φ). For integer `cycles` below n/2 this is the DFT bin, exact for a
/// signal that is periodic in the window.
pub fn harmonic(x: &[f64], cycles: f64) -> (f64, f64) {
    let n = x.len() as f64;
    let (mut s, mut c) = (0.0, 0.0);
    for (j, &v) in x.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * cycles * j as f64 / n;
        s += v * w.sin();
        c += v * w.cos();
    }
    let (s, c) = (2.0 * s / n, 2.0 * c / n);
    (s.hypot(c), c.atan2(s))
}

/// The metrics of one stance, forces in body weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceMetrics {
    pub stance: Stance,
    /// Stance time, s.
    pub duration: f64,
    /// First and second peak of the vertical force and the valley between them.
    pub vertical_peaks: (f64, f64),
    pub valley: f64,
    /// Minimum (braking, negative) and maximum (propulsion) of the longitudinal force.
    pub braking: f64,
    pub propulsion: f64,
    /// Maximum |F_y| and mean F_y over the stance.
    pub lateral_peak: f64,
    pub lateral_mean: f64,
}

/// Metrics of one stance of `series` (see the module's definitions).
pub fn stance_metrics(series: &ForceSeries, stance: Stance, body_weight: f64) -> StanceMetrics {
    let f = &series.foot(stance.foot).force[stance.first..=stance.last];
    let shape = Footfall::of(f, series.dt, body_weight);
    StanceMetrics {
        stance,
        duration: shape.duration,
        vertical_peaks: shape.vertical_peaks,
        valley: shape.valley,
        braking: shape.braking,
        propulsion: shape.propulsion,
        lateral_peak: shape.lateral_peak,
        lateral_mean: shape.lateral_mean,
    }
}

/// The shape of one footfall's force (the module's per-stance definitions), forces in
/// body weights: what [`StanceMetrics`] reports of a stance within a record, for a
/// stance on its own (a force plate's single footfall, the model's stance).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Footfall {
    /// Stance time, s: samples × dt.
    pub duration: f64,
    pub vertical_peaks: (f64, f64),
    pub valley: f64,
    pub braking: f64,
    pub propulsion: f64,
    pub lateral_peak: f64,
    pub lateral_mean: f64,
}

impl Footfall {
    /// The shape of the force `f` (N, on the walker) sampled every `dt` over one
    /// stance, in body weights of `body_weight` (N).
    pub fn of(f: &[[f64; 3]], dt: f64, body_weight: f64) -> Footfall {
        let g = body_weight;
        let n = f.len();
        if n == 0 {
            return Footfall::default();
        }
        let mid = n / 2;
        let argmax = |r: std::ops::Range<usize>| {
            r.max_by(|&a, &b| f[a][2].total_cmp(&f[b][2]))
                .expect("a stance has a sample")
        };
        let i1 = argmax(0..(mid + 1).min(n));
        let i2 = argmax(mid..n);
        let valley = (i1.min(i2)..=i1.max(i2))
            .map(|i| f[i][2])
            .fold(f64::INFINITY, f64::min);
        let fold = |k: usize, init: f64, op: fn(f64, f64) -> f64| f.iter().map(|v| v[k]).fold(init, op);
        Footfall {
            duration: n as f64 * dt,
            vertical_peaks: (f[i1][2] / g, f[i2][2] / g),
            valley: valley / g,
            braking: fold(0, f64::INFINITY, f64::min) / g,
            propulsion: fold(0, f64::NEG_INFINITY, f64::max) / g,
            lateral_peak: f.iter().map(|v| v[1].abs()).fold(0.0, f64::max) / g,
            lateral_mean: f.iter().map(|v| v[1]).sum::<f64>() / n as f64 / g,
        }
    }
}

/// Mean, minimum and maximum of a set of values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Spread {
        let (mut sum, mut n, mut min, mut max) = (0.0, 0usize, f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            sum += v;
            n += 1;
            min = min.min(v);
            max = max.max(v);
        }
        Spread {
            mean: sum / n as f64,
            min,
            max,
        }
    }
}

/// A walk's gait metrics (module's definitions); forces in body weights.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitMetrics {
    /// Body weight G used for normalisation, N.
    pub body_weight: f64,
    /// First and second vertical peak, mean over every complete stance.
    pub vertical_peaks: (f64, f64),
    pub valley: f64,
    /// Longitudinal minimum (braking) and maximum (propulsion), mean over stances.
    pub braking: f64,
    pub propulsion: f64,
    /// Max |F_y| per stance, mean over stances.
    pub lateral_peak: f64,
    /// Stance time, mean over stances, s.
    pub stance_time: f64,
    /// Fraction of the gait cycle (two steps) with both feet on the ground.
    pub double_support_fraction: f64,
    /// Steps per second, Hz.
    pub step_frequency: f64,
    /// Dynamic load factors of the total vertical force at 1, 2, 3 × f.
    pub dlf_vertical: [f64; 3],
    /// ... of the total lateral force at ½, 3/2, 5/2 × f.
    pub dlf_lateral: [f64; 3],
    /// ... of the total longitudinal force at 1, 2, 3 × f.
    pub dlf_longitudinal: [f64; 3],
    /// Mean total vertical force over the window, body weights (1 for a periodic walk
    /// whose body weight is G).
    pub mean_vertical: f64,
    /// Whether the mean lateral force of successive complete stances alternates in sign.
    pub lateral_alternates: bool,
    /// The window of the cycle metrics.
    pub window: Window,
    /// Every complete stance's metrics, in order of touchdown.
    pub stances: Vec<StanceMetrics>,
}

impl GaitMetrics {
    /// Computes every metric of `series`, normalised by `body_weight` (N).
    pub fn compute(series: &ForceSeries, body_weight: f64) -> Result<GaitMetrics, MetricsError> {
        if !(body_weight.is_finite() && body_weight > 0.0) {
            return Err(MetricsError::Input(format!(
                "the body weight must be positive, not {body_weight}"
            )));
        }
        let window = analysis_window(series)?;
        let all = stances(series);
        let stance_list: Vec<StanceMetrics> = all
            .iter()
            .filter(|s| s.complete)
            .map(|&s| stance_metrics(series, s, body_weight))
            .collect();
        if stance_list.is_empty() {
            return Err(MetricsError::NotEnoughGait(
                "no complete stance in the record".into(),
            ));
        }
        let tds: Vec<usize> = all.iter().filter(|s| s.first > 0).map(|s| s.first).collect();
        let step_period = (tds[tds.len() - 1] - tds[0]) as f64 * series.dt / (tds.len() - 1) as f64;

        let range = window.start..window.end;
        let both = range
            .clone()
            .filter(|&i| series.left.contact[i] && series.right.contact[i])
            .count();
        let total: Vec<[f64; 3]> = range.map(|i| series.total(i)).collect();
        let axis = |k: usize| total.iter().map(|v| v[k]).collect::<Vec<f64>>();
        let (fx, fy, fz) = (axis(0), axis(1), axis(2));
        let steps = window.steps as f64;
        let dlf = |x: &[f64], offset: f64| {
            [1.0, 2.0, 3.0].map(|i| harmonic(x, (i - offset) * steps).0 / body_weight)
        };
        let mean =
            |f: fn(&StanceMetrics) -> f64| stance_list.iter().map(f).sum::<f64>() / stance_list.len() as f64;
        let lateral_alternates = stance_list
            .windows(2)
            .all(|w| w[0].lateral_mean * w[1].lateral_mean < 0.0);
        Ok(GaitMetrics {
            body_weight,
            vertical_peaks: (mean(|s| s.vertical_peaks.0), mean(|s| s.vertical_peaks.1)),
            valley: mean(|s| s.valley),
            braking: mean(|s| s.braking),
            propulsion: mean(|s| s.propulsion),
            lateral_peak: mean(|s| s.lateral_peak),
            stance_time: mean(|s| s.duration),
            double_support_fraction: both as f64 / window.samples() as f64,
            step_frequency: 1.0 / step_period,
            dlf_vertical: dlf(&fz, 0.0),
            dlf_lateral: dlf(&fy, 0.5),
            dlf_longitudinal: dlf(&fx, 0.0),
            mean_vertical: fz.iter().sum::<f64>() / fz.len() as f64 / body_weight,
            lateral_alternates,
            window,
            stances: stance_list,
        })
    }

    /// The spread over stances of one per-stance metric.
    pub fn spread(&self, f: impl Fn(&StanceMetrics) -> f64) -> Spread {
        Spread::of(self.stances.iter().map(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn harmonic_recovers_a_sum_of_sines() {
        let n = 1000;
        let x: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 / n as f64;
                3.0 + 0.4 * (2.0 * PI * 4.0 * t + 0.3).sin()
                    + 0.1 * (2.0 * PI * 8.0 * t - 1.2).sin()
                    + 0.05 * (2.0 * PI * 2.0 * t + 2.0).sin()
            })
            .collect();
        // Amplitudes measured to 1.2e-15, phases to 6.7e-15 rad, the empty bin 1.0e-16.
        let (amplitude, phase) = (1e-13, 1e-12);
        let (a, p) = harmonic(&x, 4.0);
        assert!((a - 0.4).abs() < amplitude && (p - 0.3).abs() < phase, "{a} {p}");
        let (a, p) = harmonic(&x, 8.0);
        assert!((a - 0.1).abs() < amplitude && (p + 1.2).abs() < phase, "{a} {p}");
        let (a, p) = harmonic(&x, 2.0);
        assert!((a - 0.05).abs() < amplitude && (p - 2.0).abs() < phase, "{a} {p}");
        assert!(harmonic(&x, 6.0).0 < 1e-14);
    }

    /// A synthetic walk sampled every `dt`: each foot's stance lasts `ts` samples and a
    /// step `tp` samples; the left foot touches down at sample 2k·tp, the right at
    /// (2k+1)·tp. Forces during a stance are a given function of the time since
    /// touchdown.
    fn synthetic(dt: f64, n: usize, tp: usize, ts: usize, f: impl Fn(f64, Foot) -> [f64; 3]) -> ForceSeries {
        let mut s = ForceSeries {
            t0: 0.0,
            dt,
            ..Default::default()
        };
        for j in 0..n as i64 {
            for foot in [Foot::Left, Foot::Right] {
                let parity = if foot == Foot::Left { 0 } else { 1 };
                let since = (j - parity * tp as i64).rem_euclid(2 * tp as i64);
                let on = since < ts as i64;
                let fs = if foot == Foot::Left {
                    &mut s.left
                } else {
                    &mut s.right
                };
                fs.contact.push(on);
                fs.force
                    .push(if on { f(since as f64 * dt, foot) } else { [0.0; 3] });
            }
        }
        s
    }

    #[test]
    fn trapezoid_contacts_give_known_timing() {
        // Step period 0.5 s, stance 0.6 s: double support 0.1 s twice per 1 s cycle = 20 %.
        let (dt, tp, ts) = (1e-3, 500, 600);
        let s = synthetic(dt, 6000, tp, ts, |t, _| [0.0, 0.0, 500.0 + 100.0 * t]);
        let m = GaitMetrics::compute(&s, 700.0).unwrap();
        // Every value here measured exact or within 1.1e-16 (one rounding).
        let tol = 1e-14;
        assert!((m.step_frequency - 2.0).abs() < tol, "{}", m.step_frequency);
        assert!((m.stance_time - 0.6).abs() < tol, "{}", m.stance_time);
        assert!(
            (m.double_support_fraction - 0.2).abs() < tol,
            "{}",
            m.double_support_fraction
        );
        assert_eq!(m.window.steps % 2, 0);
        assert!(m.window.steps >= 8);
        // A linear ramp: first peak at mid-stance, second at the end, valley = first peak.
        let p2 = (500.0 + 100.0 * 0.599) / 700.0;
        assert!((m.vertical_peaks.1 - p2).abs() < tol, "{:?}", m.vertical_peaks);
        assert!(
            (m.vertical_peaks.0 - (500.0 + 100.0 * 0.3) / 700.0).abs() < tol,
            "{:?}",
            m.vertical_peaks
        );
        assert!((m.valley - m.vertical_peaks.0).abs() < tol);
    }

    #[test]
    fn sinusoidal_walk_gives_its_load_factors() {
        // Feet forces designed so that the total force is an exact Fourier series:
        // stance = step period (no double support, no gap): one foot always on.
        let (dt, f) = (1e-3, 2.0);
        let tp = 500;
        let g = 750.0;
        let (a1, a2, a3, b1, c1) = (0.3, 0.1, 0.05, 0.04, 0.2);
        let w = 2.0 * PI * f;
        // The force is a function of absolute time, put on whichever foot is down.
        let mut s = synthetic(dt, 4000, tp, tp, |_, _| [0.0; 3]);
        for j in 0..s.len() {
            let t = j as f64 * dt;
            let vert =
                g * (1.0 + a1 * (w * t).sin() + a2 * (2.0 * w * t + 0.5).sin() + a3 * (3.0 * w * t).sin());
            let lat = g * b1 * (0.5 * w * t).sin();
            let lon = g * c1 * (w * t + 1.0).sin();
            let on_left = s.left.contact[j];
            let fs = if on_left { &mut s.left } else { &mut s.right };
            fs.force[j] = [lon, lat, vert];
        }
        // The window must start at a touchdown in double support: with no double
        // support, give each stance one extra sample of overlap (zero force).
        for j in 1..s.len() {
            if s.left.contact[j] && !s.left.contact[j - 1] {
                s.right.contact[j] = true;
            }
            if s.right.contact[j] && !s.right.contact[j - 1] {
                s.left.contact[j] = true;
            }
        }
        let m = GaitMetrics::compute(&s, g).unwrap();
        // Load factors measured to 5.8e-16, the mean to 1.7e-15, the empty bins 2.9e-17.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-13;
        assert!(
            close(m.dlf_vertical[0], a1) && close(m.dlf_vertical[1], a2) && close(m.dlf_vertical[2], a3),
            "{:?}",
            m.dlf_vertical
        );
        assert!(
            close(m.dlf_lateral[0], b1) && m.dlf_lateral[1] < 3e-15,
            "{:?}",
            m.dlf_lateral
        );
        assert!(
            close(m.dlf_longitudinal[0], c1) && m.dlf_longitudinal[1] < 3e-15,
            "{:?}",
            m.dlf_longitudinal
        );
        // The mean of a force built as G (1 + sines) over whole periods, normalised by
        // the G given, not by that mean.
        assert!(close(m.mean_vertical, 1.0));
        assert!((m.step_frequency - f).abs() < 1e-13); // measured exact
        assert!(m.lateral_alternates);
    }

    #[test]
    fn stance_shape_metrics() {
        // A two-humped vertical force: G (0.9 + 0.2 sin²(2π t / T)) ... with known
        // peaks 1.1 G at T/4 and 3T/4 and valley 0.9 G at T/2; F_x = -0.2 G sin(2π t/T);
        // F_y = ∓0.05 G medially (left foot negative).
        let (dt, tp, ts) = (1e-3, 550, 650);
        let g = 800.0;
        let s = synthetic(dt, 5000, tp, ts, |t, foot| {
            let ph = 2.0 * PI * t / (ts as f64 * dt);
            let side = if foot == Foot::Left { -1.0 } else { 1.0 };
            [
                -0.2 * g * ph.sin(),
                side * 0.05 * g * (0.5 * ph).sin(),
                g * (0.9 + 0.2 * ph.sin().powi(2)),
            ]
        });
        let m = GaitMetrics::compute(&s, g).unwrap();
        // The peaks fall between samples: measured 4.7e-6 off (braking and propulsion
        // 2.3e-6); 100 times that would be looser than this bound.
        let tol = 1e-4;
        assert!(
            (m.vertical_peaks.0 - 1.1).abs() < tol && (m.vertical_peaks.1 - 1.1).abs() < tol,
            "{:?}",
            m.vertical_peaks
        );
        // The valley falls on a sample: measured 1.1e-16.
        assert!((m.valley - 0.9).abs() < 1e-14, "{}", m.valley);
        assert!((m.braking + 0.2).abs() < tol && (m.propulsion - 0.2).abs() < tol);
        assert!((m.lateral_peak - 0.05).abs() < 1e-15); // measured 6.9e-18
        assert!(m.lateral_alternates);
        for st in &m.stances {
            assert_eq!(st.lateral_mean < 0.0, st.stance.foot == Foot::Left);
        }
        // Both measured exact.
        assert!((m.double_support_fraction - (ts - tp) as f64 / tp as f64).abs() < 1e-14);
        assert!((m.stance_time - 0.65).abs() < 1e-14);
    }

    #[test]
    fn incomplete_records_are_refused() {
        let s = synthetic(1e-3, 800, 500, 600, |_, _| [0.0, 0.0, 700.0]);
        assert!(matches!(
            GaitMetrics::compute(&s, 700.0),
            Err(MetricsError::NotEnoughGait(_))
        ));
        let mut s = synthetic(1e-3, 3000, 500, 600, |_, _| [0.0, 0.0, 700.0]);
        s.right.contact.pop();
        assert!(matches!(
            GaitMetrics::compute(&s, 700.0),
            Err(MetricsError::Input(_))
        ));
    }
}
