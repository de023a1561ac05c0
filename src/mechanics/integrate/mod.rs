//! Integration of the walker between events: Dormand & Prince's DOP853 (8th order,
//! embedded 5th- and 3rd-order error estimates, 7th-order dense output; Hairer,
//! Nørsett & Wanner, Solving ODEs I, §II.10), with the gait events located on its
//! dense output by an Illinois root search.
//!
//! The coefficients are those of the `differential-equations` crate's tableau; the
//! stepping is ours (docs/model.md §8 says why): it allocates nothing, computes
//! the three extra dense-output stages only for a step in which an event fires or
//! a sample is wanted, and evaluates the interpolant in Hairer's form.
//!
//! The integrator is restarted at every event and at every call (the deck's input may
//! change there), from a state that is plain data ([`Core`]): saving and restoring a
//! walker is copying that struct, and its continuation is bit-identical.
//!
//! Here the public face and the loop over phases ([`advance`]); `tableau` holds the
//! coefficients, `stepper` takes the steps and evaluates their dense output, and
//! `events` locates and applies the gait events.

mod events;
mod stepper;
mod tableau;

use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::{self, rhs, rhs_of_legs, Constants, StateVec, Support};
use crate::mechanics::gait::{
    armed_events, event_value, event_values, Control, Fall, GaitEvent, Landing, Phase, MAX_EVENTS,
};
use events::{fire, Burst};
use stepper::{Stepper, System, H_MAX_PACED, H_MAX_UNPACED};
use tableau::{dop853, dopri5, Tableau};

/// Everything that determines the walker's future: plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Core {
    pub t: f64,
    pub y: StateVec,
    pub phase: Phase,
    pub control: Control,
    /// The integrator's next step size, s.
    pub h: f64,
    /// Spring energy lost with legs at liftoff so far, J.
    pub liftoff_loss: f64,
}

/// What to do after an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Stop,
}

/// Where a call to [`advance`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reached {
    End,
    /// An observer stopped at this event.
    Stopped(GaitEvent),
}

/// Why integration failed.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegrationError {
    Fell { t: f64, fall: Fall },
    Solver { t: f64, message: String },
}

impl std::fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IntegrationError::Fell {
                t,
                fall: Fall::ComBelowFeet,
            } => {
                write!(
                    f,
                    "the walker fell at t = {t:.6} s: its CoM sank to the height of the foot centres"
                )
            }
            IntegrationError::Fell {
                t,
                fall: Fall::LegCollapsed(leg),
            } => write!(
                f,
                "the walker fell at t = {t:.6} s: the {leg:?} leg was compressed below {} of its rest length",
                crate::mechanics::gait::COLLAPSE_FRACTION
            ),
            IntegrationError::Fell {
                t,
                fall: Fall::Stumbled,
            } => write!(
                f,
                "the walker stumbled at t = {t:.6} s: its CoM sank below 0.8 l0 cos(alpha0) above its foot centres, too low to walk on"
            ),
            IntegrationError::Fell {
                t,
                fall: Fall::LostFooting,
            } => {
                write!(f, "the walker lost its footing at t = {t:.6} s: its feet touched down and lifted off again and again")
            }
            IntegrationError::Solver { t, message } => {
                write!(f, "integration failed at t = {t:.6} s: {message}")
            }
        }
    }
}

impl std::error::Error for IntegrationError {}

/// Watches a run: told of every event (after its change of phase, so it may set the
/// control for what follows) and handed the state at the sample times it asks for.
pub trait Observer {
    fn event(&mut self, _core: &mut Core, _event: GaitEvent) -> Flow {
        Flow::Continue
    }
    /// The next time at which a sample is wanted, if any.
    fn next_sample(&self) -> Option<f64> {
        None
    }
    /// The state at a sample time; `core` tells the phase and control in force then.
    fn sample(&mut self, _t: f64, _y: &StateVec, _core: &Core) {}
}

/// An observer that watches nothing.
pub struct Quiet;
impl Observer for Quiet {}

/// Integrator settings for one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub rtol: f64,
    pub atol: f64,
}

/// A call shorter than this is integrated with DOPRI5, a longer one with DOP853, s.
const SHORT_SPAN: f64 = 2.5e-3;

/// The walker in one phase, on one deck motion, with its armed events.
struct Walk<'a> {
    k: &'a Constants,
    support: Support,
    deck: &'a Deck,
    events: &'a [GaitEvent],
    landing: Landing,
}

impl System for Walk<'_> {
    fn derivative(&self, t: f64, y: &StateVec, dy: &mut StateVec) {
        rhs(self.k, t, y, &self.support, self.deck, dy);
    }
    fn derivative_and_events(&self, t: f64, y: &StateVec, dy: &mut StateVec, g: &mut [f64; MAX_EVENTS]) {
        let legs = dynamics::legs(self.k, t, y, &self.support, self.deck);
        rhs_of_legs(self.k, y, &self.support, &legs, self.deck, dy);
        event_values(self.events, self.k, t, y, &legs, self.landing, self.deck, g);
    }
}

/// Advances `core` to `t_end` (or until the observer stops at an event), the deck
/// moving as `deck` says throughout.
pub fn advance(
    core: &mut Core,
    k: &Constants,
    t_end: f64,
    deck: &Deck,
    settings: &Settings,
    observer: &mut dyn Observer,
) -> Result<Reached, IntegrationError> {
    let mut burst = Burst::new();
    while core.t < t_end {
        let (events, n) = armed_events(&core.phase);
        let events = &events[..n];
        let support = core.phase.support;
        let walk = Walk {
            k,
            support,
            deck,
            events,
            // cos α only while a swing leg can land.
            landing: if core.phase.swing.is_some() {
                core.phase.landing(k, &core.control)
            } else {
                Landing::Height(0.0)
            },
        };
        let segment = if t_end - core.t <= SHORT_SPAN {
            segment::<7>(
                core,
                k,
                t_end,
                deck,
                settings,
                observer,
                &mut burst,
                walk,
                dopri5(),
            )?
        } else {
            segment::<16>(
                core,
                k,
                t_end,
                deck,
                settings,
                observer,
                &mut burst,
                walk,
                dop853(),
            )?
        };
        if let Some(reached) = segment {
            return Ok(reached);
        }
    }
    Ok(Reached::End)
}

/// Integrates one phase (until an event changes it, or to `t_end`) with a method of
/// S stages (DOPRI5: 7, DOP853: 16); `None` when a new phase begins.
#[allow(clippy::too_many_arguments)]
fn segment<const S: usize>(
    core: &mut Core,
    k: &Constants,
    t_end: f64,
    deck: &Deck,
    settings: &Settings,
    observer: &mut dyn Observer,
    burst: &mut Burst,
    walk: Walk,
    tab: &Tableau,
) -> Result<Option<Reached>, IntegrationError> {
    let events = walk.events;
    let n = events.len();
    let h_max = if core.phase.paced {
        H_MAX_PACED
    } else {
        H_MAX_UNPACED
    };
    let mut stepper = Stepper::<_, S>::new(walk, tab, settings, core.t, core.y, h_max);
    let mut g_prev = stepper.g0;
    // An armed event already past its threshold (the inputs jumped) fires now.
    if let Some(i) = events::overdue(events, &g_prev, k) {
        match fire(burst, core, k, deck, events[i], observer)? {
            Some(stop) => return Ok(Some(stop)),
            None => return Ok(None),
        }
    }
    let mut rejects = 0;
    loop {
        let t0 = stepper.t;
        let remaining = t_end - t0;
        let clipped = core.h >= remaining;
        let h = core.h.min(remaining);
        let (accepted, h_next) = stepper.step(h, clipped);
        if !accepted {
            rejects += 1;
            if rejects > 50 || h_next < 1e-14 * t0.abs().max(1.0) {
                return Err(IntegrationError::Solver {
                    t: t0,
                    message: format!("step size fell to {h_next:.3e} s"),
                });
            }
            core.h = h_next;
            continue;
        }
        rejects = 0;
        core.h = if clipped { core.h.min(h_next) } else { h_next };
        let (t1, y1) = (stepper.t, stepper.y);
        let g_new = stepper.g1;
        // The earliest event that fired in this step, located on the dense output.
        let hit = events::earliest(n, t0, t1, &g_prev, &g_new, |i, t| {
            let yt = stepper.at(t);
            event_value(events[i], k, t, &yt, &core.phase, &core.control, deck)
        });
        let t_seg = hit.map_or(t1, |(te, _)| te);
        while let Some(ts) = observer.next_sample() {
            if ts > t_seg {
                break;
            }
            let ys = stepper.at(ts.max(t0));
            observer.sample(ts, &ys, core);
        }
        match hit {
            None => {
                core.t = t1;
                core.y = y1;
                g_prev = g_new;
                if t1 >= t_end {
                    return Ok(Some(Reached::End));
                }
            }
            Some((te, i)) => {
                core.y = stepper.at(te);
                core.t = te;
                match fire(burst, core, k, deck, events[i], observer)? {
                    Some(stop) => return Ok(Some(stop)),
                    None => return Ok(None),
                }
            }
        }
    }
}
