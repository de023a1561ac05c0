//! The stance reflex (docs/model.md §12): a leg in contact resists deviations of its
//! length rate from the periodic gait's at the same time since its touchdown,
//! F_r = −c_r (l̇ − l̇*(σ)), σ = t − t_touchdown. On the gait the reflex is silent; on
//! a moving deck it damps the walker's bounce on its legs as the walking-human models
//! of human–structure interaction do.

use nalgebra::Vector2;

use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::{legs, Constants, Leg, StateVec};
use crate::mechanics::gait::{GaitEvent, Phase};
use crate::mechanics::integrate::{advance, Core, Flow, Observer, Settings};
use crate::mechanics::orbit::{GaitError, Orbit};

/// Points of the Chebyshev interpolation of each piece: the rate is smooth inside a
/// piece, and its series converges to round-off within about 24 terms at the defaults
/// (docs/model.md §12).
const DEGREE: usize = 64;
/// The series is cut after its last coefficient above this, m/s: what follows is
/// round-off, and every term costs the right-hand side two multiplications.
const NEGLIGIBLE: f64 = 1e-12;

/// How far beyond its ends a piece is continued by its second-order Taylor expansion
/// there, s: a step of the integrator that overshoots an event (before it is located)
/// sees a smooth reference, and a walker off its gait changes phase a little earlier
/// or later. Held beyond.
const CONTINUATION: f64 = 0.05;

/// One smooth piece of the gait's length rate on [a, b], as a Chebyshev series, with
/// its value and first two derivatives at each end (for the continuation).
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    a: f64,
    b: f64,
    coefficients: Vec<f64>,
    ends: [[f64; 3]; 2],
}

impl Piece {
    /// The Chebyshev–Gauss points of [a, b] (inside it: no sample at an event).
    fn nodes(a: f64, b: f64) -> impl Iterator<Item = f64> {
        (0..DEGREE).map(move |j| {
            let x = (std::f64::consts::PI * (j as f64 + 0.5) / DEGREE as f64).cos();
            0.5 * (a + b) + 0.5 * (b - a) * x
        })
    }

    /// The series through `values` at [`Piece::nodes`] (discrete cosine transform).
    fn fit(a: f64, b: f64, values: &[f64]) -> Self {
        let n = DEGREE as f64;
        let coefficients = (0..DEGREE)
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
            .rposition(|c| c.abs() > NEGLIGIBLE)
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
        }
    }

    /// Clenshaw's sum at `sigma` inside [a, b]; beyond, the end's Taylor expansion to
    /// second order (a series of this degree must not be extrapolated itself).
    #[inline]
    fn at(&self, sigma: f64) -> f64 {
        let taylor = |e: &[f64; 3], d: f64| {
            let d = d.clamp(-CONTINUATION, CONTINUATION);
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
    /// The reference of `orbit`'s stance: one half cycle from its apex holds the whole
    /// stance of a leg (the landing leg from touchdown to the apex, the stance leg
    /// from the mirrored apex to liftoff), sampled by the integrator's dense output.
    pub fn of(
        k: &Constants,
        orbit: &Orbit,
        push_enabled: bool,
        settings: &Settings,
    ) -> Result<Self, GaitError> {
        let hc = &orbit.half_cycle;
        let (period, touchdown, ds) = (hc.period, hc.touchdown, hc.double_support);
        let apex_age = period - touchdown;
        let bounds = [(0.0, ds), (ds, period), (period, period + ds)];
        // Each node's time in the half cycle and its leg: the left leg up to the apex
        // (σ = t − touchdown), the right leg after it (σ = t + apex_age).
        let mut wanted: Vec<(f64, usize, usize, Leg)> = Vec::new();
        for (p, &(a, b)) in bounds.iter().enumerate() {
            for (i, sigma) in Piece::nodes(a, b).enumerate() {
                let (t, leg) = if sigma <= apex_age {
                    (touchdown + sigma, Leg::Left)
                } else {
                    (sigma - apex_age, Leg::Right)
                };
                wanted.push((t, p, i, leg));
            }
        }
        wanted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut core = Core {
            t: 0.0,
            y: orbit.apex.state(Leg::Right, Vector2::zeros(), k.r_foot),
            phase: Phase::at_apex(Leg::Right, push_enabled),
            control: orbit.control,
            h: 1e-3,
            liftoff_loss: 0.0,
        };
        let mut sampler = Sampler {
            k,
            wanted: &wanted,
            next: 0,
            values: Vec::with_capacity(wanted.len()),
        };
        advance(&mut core, k, period, &Deck::STILL, settings, &mut sampler)?;
        let mut values = [[f64::NAN; DEGREE]; 3];
        for (&(_, p, i, _), value) in wanted.iter().zip(&sampler.values) {
            values[p][i] = *value;
        }
        if values.iter().flatten().any(|v| v.is_nan()) {
            return Err(GaitError::Sequence(
                "the stance reference misses a sample of its leg in contact".into(),
            ));
        }
        let pieces = [0, 1, 2].map(|p| Piece::fit(bounds[p].0, bounds[p].1, &values[p]));
        Ok(Self { pieces })
    }

    /// The gait's length rate at time `sigma` since touchdown, from the piece of the
    /// support phase the leg is in (its kinks are at the other leg's events, where the
    /// integration restarts, so the reflex is smooth between events).
    #[inline]
    pub fn rate(&self, sigma: f64, phase: StancePhase) -> f64 {
        self.pieces[phase as usize].at(sigma)
    }
}

/// Takes the length rate of the leg each wanted instant is for.
struct Sampler<'a> {
    k: &'a Constants,
    wanted: &'a [(f64, usize, usize, Leg)],
    next: usize,
    values: Vec<f64>,
}

impl Observer for Sampler<'_> {
    fn event(&mut self, _core: &mut Core, event: GaitEvent) -> Flow {
        match event {
            GaitEvent::Fall(_) => Flow::Stop,
            _ => Flow::Continue,
        }
    }
    fn next_sample(&self) -> Option<f64> {
        self.wanted.get(self.next).map(|w| w.0)
    }
    fn sample(&mut self, t: f64, y: &StateVec, core: &Core) {
        let leg = self.wanted[self.next].3;
        self.next += 1;
        let legs = legs(self.k, t, y, &core.phase.support, &Deck::STILL);
        self.values
            .push(legs[leg.index()].map_or(f64::NAN, |s| s.length_rate));
    }
}
