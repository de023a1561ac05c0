//! A pedestrian who cannot walk on stops and stands (docs/model.md §12): its body a
//! mass on the deck through its two feet, vertically a standing person's resonance
//! (about 5 Hz with a damping ratio near 0.4: the apparent mass of standing people,
//! Matsumoto & Griffin 2003), horizontally held over the midpoint of its feet by a
//! critically damped 1 Hz spring and damper, which brings a walker moving at its
//! walking speed to rest in about a second with a force of about a third of its
//! weight. Each foot carries half the force.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::{com, com_velocity, foot, ix, Constants, Leg, StateVec};
use crate::mechanics::gait::Fall;
use crate::mechanics::integrate::IntegrationError;

/// Vertical natural frequency and damping ratio of the standing body, Hz and 1.
pub const VERTICAL_HZ: f64 = 5.0;
pub const VERTICAL_DAMPING: f64 = 0.4;
/// Horizontal natural frequency of the standing body (critically damped), Hz.
pub const HORIZONTAL_HZ: f64 = 1.0;
/// Longest integration step of the standing body, s (a tenth of its vertical period).
const MAX_STEP: f64 = 0.02 / VERTICAL_HZ;

/// Why a walker stopped walking.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// Its CoM sank too low to walk on.
    Stumbled,
    LegCollapsed,
    ComBelowFeet,
    LostFooting,
    /// The integrator could not go on (a step size that fell to nothing).
    Solver,
}

impl StopReason {
    pub fn of(error: &IntegrationError) -> Self {
        match error {
            IntegrationError::Fell { fall, .. } => match fall {
                Fall::LegCollapsed(_) => StopReason::LegCollapsed,
                Fall::ComBelowFeet => StopReason::ComBelowFeet,
                Fall::Stumbled => StopReason::Stumbled,
                Fall::LostFooting => StopReason::LostFooting,
            },
            IntegrationError::Solver { .. } => StopReason::Solver,
        }
    }

    /// The code the FMU reports (`stop_reason`; 0 while walking).
    pub fn code(self) -> i64 {
        match self {
            StopReason::Stumbled => 1,
            StopReason::LegCollapsed => 2,
            StopReason::ComBelowFeet => 3,
            StopReason::LostFooting => 4,
            StopReason::Solver => 5,
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::Stumbled => "its CoM sank too low to walk on",
            StopReason::LegCollapsed => "a leg collapsed to half its rest length",
            StopReason::ComBelowFeet => "its CoM sank to the height of its feet",
            StopReason::LostFooting => "its feet touched down and lifted off again and again",
            StopReason::Solver => "its integration could not go on",
        })
    }
}

/// When and why the walker stopped walking, and how high its CoM was above its foot
/// centres then (it stands up from there, `RISE`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    pub time: f64,
    pub reason: StopReason,
    pub height: f64,
}

/// How long the stopped walker takes to stand up from where its CoM was, s.
pub const RISE: f64 = 1.0;

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the walker could not walk on at t = {:.3} s ({}): it stopped and stands",
            self.time, self.reason
        )
    }
}

/// The standing body's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub m: f64,
    pub g: f64,
    k_h: f64,
    c_h: f64,
    k_v: f64,
    c_v: f64,
    /// Height of the CoM above the foot centres when standing, m.
    pub height: f64,
    /// How it stands up: from the CoM's height at the stop, at its time.
    rise_from: f64,
    rise_at: f64,
}

impl Body {
    pub fn new(k: &Constants) -> Self {
        let (w_h, w_v) = (
            2.0 * std::f64::consts::PI * HORIZONTAL_HZ,
            2.0 * std::f64::consts::PI * VERTICAL_HZ,
        );
        Self {
            m: k.m,
            g: k.g,
            k_h: k.m * w_h * w_h,
            c_h: 2.0 * k.m * w_h,
            k_v: k.m * w_v * w_v,
            c_v: 2.0 * VERTICAL_DAMPING * k.m * w_v,
            height: k.l0,
            rise_from: k.l0,
            rise_at: f64::MIN,
        }
    }

    /// The body of a walker that stopped as `stop` says.
    pub fn after(self, stop: &Stop) -> Self {
        Self {
            rise_from: stop.height,
            rise_at: stop.time,
            ..self
        }
    }

    /// The height it stands at, at `t`: from the stop's to its own along a smooth
    /// step (zero rate at both ends) over RISE.
    fn height_at(&self, t: f64) -> f64 {
        let s = ((t - self.rise_at) / RISE).clamp(0.0, 1.0);
        self.rise_from + (self.height - self.rise_from) * s * s * (3.0 - 2.0 * s)
    }

    /// The CoM's offset from where it stands: over the feet's midpoint, `height`
    /// above the foot centres (the deck plus the foot radius), less the static sag
    /// m g / k_v.
    fn offset(&self, k: &Constants, t: f64, y: &StateVec, deck: &Deck) -> Vector3<f64> {
        let mid = 0.5 * (foot(y, Leg::Left) + foot(y, Leg::Right));
        let r = com(y);
        Vector3::new(
            r.x - mid.x,
            r.y - mid.y,
            r.z - (deck.height(t) + k.r_foot + self.height_at(t)) + self.m * self.g / self.k_v,
        )
    }

    /// Total force of the deck on the body, N.
    pub fn force(&self, k: &Constants, t: f64, y: &StateVec, deck: &Deck) -> Vector3<f64> {
        let e = self.offset(k, t, y, deck);
        let w = com_velocity(y) - deck.velocity;
        Vector3::new(
            -self.k_h * e.x - self.c_h * w.x,
            -self.k_h * e.y - self.c_h * w.y,
            -self.k_v * e.z - self.c_v * w.z,
        )
    }

    /// Its spring energy, J.
    pub fn spring_energy(&self, k: &Constants, t: f64, y: &StateVec, deck: &Deck) -> f64 {
        let e = self.offset(k, t, y, deck);
        0.5 * (self.k_h * (e.x * e.x + e.y * e.y) + self.k_v * e.z * e.z)
    }

    /// ẏ of the standing body: the feet move with the deck.
    fn rhs(&self, k: &Constants, t: f64, y: &StateVec, deck: &Deck) -> StateVec {
        let f = self.force(k, t, y, deck);
        let w = com_velocity(y) - deck.velocity;
        let mut dy = [0.0; crate::mechanics::dynamics::N];
        dy[ix::R..ix::R + 3].copy_from_slice(&y[ix::V..ix::V + 3]);
        dy[ix::V] = f.x / self.m;
        dy[ix::V + 1] = f.y / self.m;
        dy[ix::V + 2] = f.z / self.m - self.g;
        for leg in Leg::BOTH {
            let i = ix::FOOT[leg.index()];
            dy[i] = deck.velocity.x;
            dy[i + 1] = deck.velocity.y;
        }
        dy[ix::DAMPER_LOSS] = self.c_h * (w.x * w.x + w.y * w.y) + self.c_v * w.z * w.z;
        dy[ix::DECK_WORK] = f.dot(&deck.velocity);
        dy
    }

    /// Advances the standing body from t0 to t1 (classical Runge–Kutta in steps of
    /// at most MAX_STEP).
    pub fn advance(&self, k: &Constants, y: &mut StateVec, t0: f64, t1: f64, deck: &Deck) {
        let n = ((t1 - t0) / MAX_STEP).ceil().max(1.0) as usize;
        let h = (t1 - t0) / n as f64;
        let axpy = |y: &StateVec, d: &StateVec, s: f64| {
            let mut out = *y;
            for (o, d) in out.iter_mut().zip(d) {
                *o += s * d;
            }
            out
        };
        for i in 0..n {
            let t = t0 + i as f64 * h;
            let k1 = self.rhs(k, t, y, deck);
            let k2 = self.rhs(k, t + 0.5 * h, &axpy(y, &k1, 0.5 * h), deck);
            let k3 = self.rhs(k, t + 0.5 * h, &axpy(y, &k2, 0.5 * h), deck);
            let k4 = self.rhs(k, t + h, &axpy(y, &k3, h), deck);
            for j in 0..y.len() {
                y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
}
