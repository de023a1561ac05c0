//! Integration of the walker between events: DOP853 (8th order, embedded error
//! estimate, 7th-order dense output) from the `differential-equations` crate, with
//! the gait events located on its dense output by an Illinois root search.
//!
//! The integrator is restarted at every event and at every call (the deck's input may
//! change there), from a state that is plain data ([`Core`]): saving and restoring a
//! walker is copying that struct, and its continuation is bit-identical.

use differential_equations::interpolate::Interpolation;
use differential_equations::methods::{DormandPrince, ExplicitRungeKutta, Ordinary};
use differential_equations::ode::{OrdinaryNumericalMethod, ODE};
use differential_equations::status::Status;

use crate::deck::Deck;
use crate::dynamics::{rhs, Constants, StateVec};
use crate::gait::{apply_event, armed_events, event_value, Control, Fall, GaitEvent, Phase, MAX_EVENTS};

type Dop853 = ExplicitRungeKutta<Ordinary, DormandPrince, f64, StateVec, 8, 12, 16>;

/// Everything that determines the walker's future: plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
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
            IntegrationError::Fell { t, fall: Fall::ComBelowFeet } => {
                write!(f, "the walker fell at t = {t:.6} s: its CoM sank to the height of the foot centres")
            }
            IntegrationError::Fell { t, fall: Fall::LegCollapsed(leg) } => write!(
                f,
                "the walker fell at t = {t:.6} s: the {leg:?} leg was compressed below {} of its rest length",
                crate::gait::COLLAPSE_FRACTION
            ),
            IntegrationError::Solver { t, message } => write!(f, "integration failed at t = {t:.6} s: {message}"),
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

struct Model<'a> {
    k: &'a Constants,
    phase: Phase,
    deck: Deck,
}

impl ODE<f64, StateVec> for Model<'_> {
    fn diff(&self, t: f64, y: &StateVec, dydt: &mut StateVec) {
        rhs(self.k, t, y, &self.phase.support, &self.deck, dydt);
    }
}

fn event_values(
    events: &[GaitEvent],
    k: &Constants,
    t: f64,
    y: &StateVec,
    phase: &Phase,
    control: &Control,
    deck: &Deck,
    out: &mut [f64; MAX_EVENTS],
) {
    for (value, &event) in out.iter_mut().zip(events) {
        *value = event_value(event, k, t, y, phase, control, deck);
    }
}

/// Largest step the integrator may take, s (well below a stance phase).
const H_MAX: f64 = 0.05;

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
    let template: Dop853 = ExplicitRungeKutta::dop853()
        .rtol(settings.rtol)
        .atol(settings.atol)
        .h_max(H_MAX)
        .max_steps(usize::MAX);
    let mut g_prev = [0.0; MAX_EVENTS];
    let mut g_new = [0.0; MAX_EVENTS];
    while core.t < t_end {
        let (events, n) = armed_events(&core.phase);
        let events = &events[..n];
        let model = Model { k, phase: core.phase, deck: *deck };
        let mut solver = template.clone();
        let remaining = t_end - core.t;
        solver.h0 = core.h.min(remaining);
        solver
            .init(&model, core.t, t_end, &core.y)
            .map_err(|e| IntegrationError::Solver { t: core.t, message: format!("{e:?}") })?;
        event_values(events, k, core.t, &core.y, &core.phase, &core.control, deck, &mut g_prev);
        loop {
            let t0 = solver.t();
            let remaining = t_end - t0;
            let clipped = core.h >= remaining;
            solver.set_h(core.h.min(remaining));
            solver
                .step(&model)
                .map_err(|e| IntegrationError::Solver { t: t0, message: format!("{e:?}") })?;
            if matches!(solver.status(), Status::RejectedStep) {
                core.h = solver.h();
                continue;
            }
            let t1 = solver.t();
            core.h = if clipped { core.h.min(solver.h()) } else { solver.h() };
            let y1 = *solver.y();
            event_values(events, k, t1, &y1, &core.phase, &core.control, deck, &mut g_new);
            // The earliest event that fired in this step, located on the dense output.
            let mut hit: Option<(f64, usize)> = None;
            for i in 0..n {
                if g_prev[i] > 0.0 && g_new[i] <= 0.0 {
                    let (phase, control) = (core.phase, core.control);
                    let g = |t: f64| {
                        let yt = interpolate(&mut solver, t, t1, &y1);
                        event_value(events[i], k, t, &yt, &phase, &control, deck)
                    };
                    let te = locate(g, t0, t1, g_prev[i], g_new[i]);
                    if hit.is_none_or(|(th, _)| te < th) {
                        hit = Some((te, i));
                    }
                }
            }
            let t_seg = hit.map_or(t1, |(te, _)| te);
            while let Some(ts) = observer.next_sample() {
                if ts > t_seg {
                    break;
                }
                let ys = interpolate(&mut solver, ts.max(t0), t1, &y1);
                observer.sample(ts, &ys, core);
            }
            match hit {
                None => {
                    core.t = t1;
                    core.y = y1;
                    g_prev = g_new;
                    if t1 >= t_end {
                        return Ok(Reached::End);
                    }
                }
                Some((te, i)) => {
                    core.y = interpolate(&mut solver, te, t1, &y1);
                    core.t = te;
                    let event = events[i];
                    if let GaitEvent::Fall(fall) = event {
                        return Err(IntegrationError::Fell { t: te, fall });
                    }
                    core.liftoff_loss +=
                        apply_event(event, k, te, &mut core.y, &mut core.phase, &core.control, deck);
                    if observer.event(core, event) == Flow::Stop {
                        return Ok(Reached::Stopped(event));
                    }
                    break;
                }
            }
        }
    }
    Ok(Reached::End)
}

/// The dense output at t; the step's own end state at its end, so that a run cut at
/// a communication point continues from exactly what it reported.
fn interpolate(solver: &mut Dop853, t: f64, t1: f64, y1: &StateVec) -> StateVec {
    if t >= t1 {
        return *y1;
    }
    solver.interpolate(t).unwrap_or(*y1)
}

/// Root of a function that falls from g0 > 0 at t0 to g1 ≤ 0 at t1: the Illinois
/// variant of regula falsi (superlinear, bracketing), to a time tolerance near
/// rounding.
fn locate(mut g: impl FnMut(f64) -> f64, mut t0: f64, mut t1: f64, mut g0: f64, mut g1: f64) -> f64 {
    if g1 == 0.0 {
        return t1;
    }
    let tol = 4.0 * f64::EPSILON * t1.abs().max(1.0);
    let mut side = 0;
    for _ in 0..200 {
        if t1 - t0 <= tol {
            break;
        }
        let mut t = t1 - g1 * (t1 - t0) / (g1 - g0);
        if !(t > t0 && t < t1) {
            t = 0.5 * (t0 + t1);
        }
        let gt = g(t);
        if gt > 0.0 {
            t0 = t;
            g0 = gt;
            if side == -1 {
                g1 *= 0.5;
            }
            side = -1;
        } else {
            t1 = t;
            g1 = gt;
            if gt == 0.0 {
                break;
            }
            if side == 1 {
                g0 *= 0.5;
            }
            side = 1;
        }
    }
    // The first instant at which the event has fired (g ≤ 0).
    t1
}
