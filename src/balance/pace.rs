//! The pace a walker keeps (docs/model.md §12): its swing leg lands at
//! t_start + T_td + n / f_step + δ_n, the orbit's touchdown instant after the start apex
//! T_td, one step period apart, delayed by the step-to-step control's δ_n. The pace's
//! schedule moves on one step period at each touchdown (`crate::mechanics::gait`); how
//! late an apex is against it, τ, is a state of the step-to-step control. One
//! definition here for the walker and for the control's design.

use crate::mechanics::dynamics::Leg;
use crate::mechanics::gait::Phase;
use crate::mechanics::orbit::Orbit;

/// The pace of a half cycle: the orbit's touchdown time after its apex and its period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pace {
    /// Time from an apex on time to the pace's touchdown, s.
    pub touchdown: f64,
    /// The step period of the orbit, s.
    pub period: f64,
}

impl Pace {
    pub fn of(orbit: &Orbit) -> Self {
        Self {
            touchdown: orbit.half_cycle.touchdown,
            period: orbit.half_cycle.period,
        }
    }

    /// How late an apex at `time` is, τ, when the pace's coming touchdown is at
    /// `schedule`: on time the touchdown follows the apex by [`Pace::touchdown`].
    pub fn lateness(&self, time: f64, schedule: f64) -> f64 {
        time - (schedule - self.touchdown)
    }

    /// τ at the next apex: one half cycle of `period` later against the pace's one.
    pub fn next_lateness(&self, lateness: f64, period: f64) -> f64 {
        lateness + period - self.period
    }

    /// The phase at an apex at `time` on `stance`, `lateness` late: the pace's coming
    /// touchdown comes that much sooner, and the stance leg landed by the pace one
    /// step period before it.
    pub fn phase_at_apex(&self, stance: Leg, push_enabled: bool, time: f64, lateness: f64) -> Phase {
        Phase::paced_at_apex(
            stance,
            push_enabled,
            time + self.touchdown - lateness,
            time + self.touchdown - self.period - lateness,
        )
    }
}
