//! The stance reflex's law and its reference (docs/model.md §12): a leg in contact
//! resists deviations of its length rate from the periodic gait's at the same time
//! since its touchdown, F_r = −c_r (l̇ − l̇*(σ)), σ = t − t_touchdown, and the gait's
//! rate l̇*(σ) is held as Chebyshev series between the other leg's events. On the gait
//! the reflex is silent; on a moving deck it damps the walker's bounce on its legs as
//! the walking-human models of human–structure interaction do. The reference is taken
//! from the gait by `crate::balance::reflex`.

use std::sync::Arc;

/// The stance reflex of a walker: its damping coefficient c_r (N s/m) and the gait's
/// leg rate it refers to.
#[derive(Clone, Debug, PartialEq)]
pub struct Reflex {
    pub c: f64,
    pub reference: Arc<StanceReference>,
}

impl Reflex {
    /// The leg's axial force with the reflex, and the reflex's part of it, from the
    /// passive force, the leg's length rate, the time since its touchdown `sigma`,
    /// whether the other leg is down and the step period. The reflex can relax a
    /// loaded leg to no force, but a foot cannot pull on the deck:
    /// F = max(F_p + F_r, min(F_p, 0)).
    #[inline]
    pub fn force(
        &self,
        passive: f64,
        length_rate: f64,
        sigma: f64,
        other_down: bool,
        step_period: f64,
    ) -> (f64, f64) {
        let phase = StancePhase::of(other_down, sigma, step_period);
        let wanted = -self.c * (length_rate - self.reference.rate(sigma, phase));
        let force = (passive + wanted).max(passive.min(0.0));
        (force, force - passive)
    }
}

/// How the reference's series are made (docs/model.md §12): the gait's rate is
/// sampled at `points` Chebyshev–Gauss points a piece, and its series cut and
/// continued past the piece's ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReflexSeries {
    /// Points of the Chebyshev interpolation of each piece; 64. The rate is smooth
    /// inside a piece, and its series reaches round-off within about 24 terms at the
    /// defaults: 64 leaves room for stiffer or slower gaits.
    pub points: usize,
    /// The series is cut after its last coefficient above this, m/s; 1e-12. What
    /// follows is round-off, and every term costs the right-hand side two
    /// multiplications: at the defaults 13–19 terms are kept.
    pub negligible: f64,
    /// How far beyond its ends a piece is continued by its second-order Taylor
    /// expansion there, s; 0.05 (held beyond). A step of the integrator that overshoots
    /// an event (before it is located) sees a smooth reference, and a walker off its
    /// gait changes phase a little earlier or later than the gait.
    pub continuation: f64,
}

impl Default for ReflexSeries {
    fn default() -> Self {
        Self {
            points: 64,
            negligible: 1e-12,
            continuation: 0.05,
        }
    }
}

/// One smooth piece of the gait's length rate on [a, b], as a Chebyshev series, with
/// its value and first two derivatives at each end (for the continuation).
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    a: f64,
    b: f64,
    coefficients: Vec<f64>,
    ends: [[f64; 3]; 2],
    continuation: f64,
}

impl Piece {
    /// The Chebyshev–Gauss points of [a, b] (inside it: no sample at an event).
    fn nodes(a: f64, b: f64, points: usize) -> impl Iterator<Item = f64> {
        (0..points).map(move |j| {
            let x = (std::f64::consts::PI * (j as f64 + 0.5) / points as f64).cos();
            0.5 * (a + b) + 0.5 * (b - a) * x
        })
    }

    /// The series through `values` at [`Piece::nodes`] (discrete cosine transform).
    fn fit(a: f64, b: f64, values: &[f64], series: &ReflexSeries) -> Self {
        let n = series.points as f64;
        let coefficients = (0..series.points)
            .map(|k| {
                let sum: f64 = values
                    .iter()
                    .enumerate()
                    .map(|(j, f)| f * (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / n).cos())
                    .sum();
                if k == 0 {
                    sum / n
                } else {
                    2.0 * sum / n
                }
            })
            .collect::<Vec<f64>>();
        let kept = coefficients
            .iter()
            .rposition(|c| c.abs() > series.negligible)
            .map_or(1, |k| k + 1);
        let coefficients = coefficients[..kept.max(4)].to_vec();
        // T_k(±1) = (±1)^k, T_k'(±1) = (±1)^(k+1) k², T_k''(±1) = (±1)^k k² (k² − 1) / 3,
        // and d/dσ = 2 / (b − a) d/dx.
        let scale = 2.0 / (b - a);
        let end = |sign: f64| {
            let mut e = [0.0; 3];
            for (k, c) in coefficients.iter().enumerate() {
                let kk = (k * k) as f64;
                let parity = if k % 2 == 0 { 1.0 } else { sign };
                e[0] += c * parity;
                e[1] += c * parity * sign * kk * scale;
                e[2] += c * parity * kk * (kk - 1.0) / 3.0 * scale * scale;
            }
            e
        };
        let ends = [end(-1.0), end(1.0)];
        Self {
            a,
            b,
            coefficients,
            ends,
            continuation: series.continuation,
        }
    }

    /// Clenshaw's sum at `sigma` inside [a, b]; beyond, the end's Taylor expansion to
    /// second order (a series of this degree must not be extrapolated itself).
    #[inline]
    fn at(&self, sigma: f64) -> f64 {
        let taylor = |e: &[f64; 3], d: f64| {
            let d = d.clamp(-self.continuation, self.continuation);
            e[0] + d * (e[1] + 0.5 * d * e[2])
        };
        if sigma < self.a {
            return taylor(&self.ends[0], sigma - self.a);
        }
        if sigma > self.b {
            return taylor(&self.ends[1], sigma - self.b);
        }
        let x = (2.0 * sigma - self.a - self.b) / (self.b - self.a);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.coefficients.iter().skip(1).rev() {
            let b0 = 2.0 * x * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        x * b1 - b2 + self.coefficients[0]
    }
}

/// Where in its stance a leg is: loading while the other leg still stands, alone, or
/// pushing off while the other leg has landed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StancePhase {
    Leading = 0,
    Single = 1,
    Trailing = 2,
}

impl StancePhase {
    /// The phase of a leg in contact `sigma` after its touchdown, the other leg in
    /// contact or not; `half` the gait's step period.
    #[inline]
    pub fn of(other_down: bool, sigma: f64, half: f64) -> Self {
        match (other_down, sigma < 0.5 * half) {
            (false, _) => StancePhase::Single,
            (true, true) => StancePhase::Leading,
            (true, false) => StancePhase::Trailing,
        }
    }
}

/// The periodic gait's leg length rate against the time since the leg's touchdown, in
/// the three pieces between which the other leg lifts off and lands (where the rate
/// has kinks): [0, DS], [DS, T], [T, T + DS], DS the double support, T the step.
#[derive(Clone, Debug, PartialEq)]
pub struct StanceReference {
    pieces: [Piece; 3],
}

impl StanceReference {
    /// The reference from the gait's length rate sampled at [`StanceReference::nodes`]
    /// of each piece (in that order): the leading leg's double support [0, DS], single
    /// support [DS, T] and the trailing leg's double support [T, T + DS], T the step.
    pub fn from_samples(bounds: [(f64, f64); 3], values: &[Vec<f64>; 3], series: &ReflexSeries) -> Self {
        let pieces = [0, 1, 2].map(|p| Piece::fit(bounds[p].0, bounds[p].1, &values[p], series));
        Self { pieces }
    }

    /// Where each piece is sampled: its Chebyshev–Gauss points (inside it: no sample at
    /// an event).
    pub fn nodes(a: f64, b: f64, series: &ReflexSeries) -> impl Iterator<Item = f64> {
        Piece::nodes(a, b, series.points)
    }

    /// The gait's length rate at time `sigma` since touchdown, from the piece of the
    /// support phase the leg is in (its kinks are at the other leg's events, where the
    /// integration restarts, so the reflex is smooth between events).
    #[inline]
    pub fn rate(&self, sigma: f64, phase: StancePhase) -> f64 {
        self.pieces[phase as usize].at(sigma)
    }
}
