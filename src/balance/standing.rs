//! A pedestrian who cannot walk on stops and stands (docs/model.md §12): its body a
//! mass on the deck through its two feet, vertically a standing person's resonance
//! (about 5 Hz with a damping ratio near 0.4: the apparent mass of standing people,
//! Matsumoto & Griffin 2003), horizontally held over the midpoint of its feet by a
//! critically damped 1 Hz spring and damper, which brings a walker moving at its
//! walking speed to rest in about a second: from v its braking force starts at
//! 2 ω m v (1.5 body weights from 1.19 m/s), and on the violent deck of
//! `tests/moving_deck.rs` the vertical force after the stop peaks at 6.3 body weights
//! (docs/model.md §12 on what that means for a structure). Each foot carries half the
//! force. Its constants are [`crate::balance::tuning::Standing`].

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::balance::tuning::Standing;
use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::{com, com_velocity, foot, ix, Constants, Leg, StateVec};
use crate::mechanics::gait::Fall;
use crate::mechanics::integrate::IntegrationError;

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
/// centres then (it stands up from there, [`Standing::rise`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    pub time: f64,
    pub reason: StopReason,
    pub height: f64,
}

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
    /// How it stands up: from the CoM's height at the stop, at its time, over `rise`.
    rise_from: f64,
    rise_at: f64,
    rise: f64,
    /// The longest integration step, s.
    max_step: f64,
}

impl Body {
    pub fn new(k: &Constants, standing: &Standing) -> Self {
        let (w_h, w_v) = (
            2.0 * std::f64::consts::PI * standing.horizontal_hz,
            2.0 * std::f64::consts::PI * standing.vertical_hz,
        );
        Self {
            m: k.m,
            g: k.g,
            k_h: k.m * w_h * w_h,
            c_h: 2.0 * k.m * w_h,
            k_v: k.m * w_v * w_v,
            c_v: 2.0 * standing.vertical_damping * k.m * w_v,
            height: k.l0,
            rise_from: k.l0,
            rise_at: f64::MIN,
            rise: standing.rise,
            max_step: standing.max_step / standing.vertical_hz,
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
    /// step (zero rate at both ends) over its rise time.
    fn height_at(&self, t: f64) -> f64 {
        let s = ((t - self.rise_at) / self.rise).clamp(0.0, 1.0);
        self.rise_from + (self.height - self.rise_from) * s * s * (3.0 - 2.0 * s)
    }

    /// The CoM's offset from where its spring is at rest: over the feet's midpoint,
    /// `height` above the foot centres (the deck plus the foot radius) plus the static
    /// deflection m g / k_v, so that the body's weight holds it at `height`.
    fn offset(&self, k: &Constants, t: f64, y: &StateVec, deck: &Deck) -> Vector3<f64> {
        let mid = 0.5 * (foot(y, Leg::Left) + foot(y, Leg::Right));
        let r = com(y);
        Vector3::new(
            r.x - mid.x,
            r.y - mid.y,
            r.z - (deck.height(t) + k.r_foot + self.height_at(t)) - self.m * self.g / self.k_v,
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
    /// at most a fiftieth of its vertical period, [`Standing::max_step`]).
    pub fn advance(&self, k: &Constants, y: &mut StateVec, t0: f64, t1: f64, deck: &Deck) {
        let n = ((t1 - t0) / self.max_step).ceil().max(1.0) as usize;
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

#[cfg(test)]
mod tests {
    //! The standing body against the closed-form responses of its oscillators.

    use super::*;
    use crate::mechanics::dynamics::{set_foot, N};
    use crate::params::Params;
    use nalgebra::Vector2;

    /// A body standing on a still deck, its feet ±0.1 m either side of the origin,
    /// its CoM displaced from where it stands by `offset` and moving at `velocity`.
    fn displaced(offset: Vector3<f64>, velocity: Vector3<f64>) -> (Constants, Body, StateVec) {
        let k = Constants::new(&Params::default());
        let body = Body::new(&k, &Standing::default());
        let mut y = [0.0; N];
        set_foot(&mut y, Leg::Left, Vector2::new(0.0, 0.1));
        set_foot(&mut y, Leg::Right, Vector2::new(0.0, -0.1));
        let rest = k.r_foot + body.height;
        for a in 0..3 {
            y[ix::R + a] = offset[a] + if a == 2 { rest } else { 0.0 };
            y[ix::V + a] = velocity[a];
        }
        (k, body, y)
    }

    #[test]
    fn vertically_it_is_a_5_hz_oscillator_damped_at_0_4() {
        let standing = Standing::default();
        let (w, zeta) = (
            2.0 * std::f64::consts::PI * standing.vertical_hz,
            standing.vertical_damping,
        );
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let e0 = 0.01;
        let (k, body, mut y) = displaced(Vector3::new(0.0, 0.0, e0), Vector3::zeros());
        let rest = y[ix::R + 2] - e0;
        let mut worst = 0.0f64;
        for i in 0..400 {
            let t = i as f64 * 1e-3;
            let exact = e0 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            worst = worst.max((y[ix::R + 2] - rest - exact).abs());
            body.advance(&k, &mut y, t, t + 1e-3, &Deck::STILL);
        }
        // Measured: 2e-10 m of a 1 cm start (classical Runge-Kutta at 1 ms).
        assert!(worst < 2e-9, "vertical response off by {worst:.2e} m");
    }

    #[test]
    fn horizontally_it_is_critically_damped_at_1_hz_and_brakes_at_2_omega_m_v() {
        let w = 2.0 * std::f64::consts::PI * Standing::default().horizontal_hz;
        let v0 = 1.19;
        let (k, body, mut y) = displaced(Vector3::zeros(), Vector3::new(v0, 0.0, 0.0));
        // What the stop puts into the deck at once: the braking force 2 ω m v0.
        let braking = -body.force(&k, 0.0, &y, &Deck::STILL).x / (k.m * k.g);
        assert!(
            (braking - 2.0 * w * v0 / k.g).abs() < 1e-12,
            "braking {braking} BW"
        );
        assert!((braking - 1.524).abs() < 1e-3, "braking {braking} BW");
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let t = i as f64 * 1e-3;
            let exact = v0 * t * (-w * t).exp();
            worst = worst.max((y[ix::R] - exact).abs());
            body.advance(&k, &mut y, t, t + 1e-3, &Deck::STILL);
        }
        // Measured: 1e-13 m.
        assert!(worst < 1e-11, "horizontal response off by {worst:.2e} m");
    }
}
