//! Event location: which armed gait events fired in a step, found by an Illinois
//! root search on its dense output, and their application (with the check for a
//! burst of events, a walker that has lost its footing).

use super::{Core, Flow, IntegrationError, Observer, Reached};
use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::Constants;
use crate::mechanics::gait::{apply_event, overdue_margin, Fall, GaitEvent, MAX_EVENTS};

// `overdue` and `earliest` are `#[inline]` for the segment loop in the parent
// module: the hint keeps them in its codegen unit, as before the split into files.
/// The first armed event already past its threshold at the start of a phase (the
/// inputs jumped): it fires at once, there being no crossing to locate.
#[inline]
pub(super) fn overdue(events: &[GaitEvent], g0: &[f64; MAX_EVENTS], k: &Constants) -> Option<usize> {
    (0..events.len()).find(|&i| g0[i] < -overdue_margin(events[i], k))
}

/// The earliest of the first `n` events whose function fell from g0 > 0 to g1 ≤ 0
/// over a step [t0, t1], and its time; `g(i, t)` is event i's function on the step's
/// dense output.
#[inline]
pub(super) fn earliest(
    n: usize,
    t0: f64,
    t1: f64,
    g0: &[f64; MAX_EVENTS],
    g1: &[f64; MAX_EVENTS],
    mut g: impl FnMut(usize, f64) -> f64,
) -> Option<(f64, usize)> {
    let mut hit: Option<(f64, usize)> = None;
    for i in 0..n {
        if g0[i] > 0.0 && g1[i] <= 0.0 {
            let te = locate(|t| g(i, t), t0, t1, g0[i], g1[i]);
            if hit.is_none_or(|(th, _)| te < th) {
                hit = Some((te, i));
            }
        }
    }
    hit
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

/// Counts events that follow each other within [`Constants::chatter_window`]: a walker whose
/// feet touch down and lift off again and again at once has lost its footing.
pub(super) struct Burst {
    t: f64,
    count: u32,
}

impl Burst {
    /// No event yet.
    pub(super) fn new() -> Self {
        Burst {
            t: f64::NEG_INFINITY,
            count: 0,
        }
    }

    fn chatters(&mut self, t: f64, k: &Constants) -> bool {
        self.count = if t - self.t < k.chatter_window {
            self.count + 1
        } else {
            0
        };
        self.t = t;
        self.count > k.chatter_events
    }
}

/// Applies an event at core's instant and tells the observer; `Some` if it stops.
pub(super) fn fire(
    burst: &mut Burst,
    core: &mut Core,
    k: &Constants,
    deck: &Deck,
    event: GaitEvent,
    observer: &mut dyn Observer,
) -> Result<Option<Reached>, IntegrationError> {
    if let GaitEvent::Fall(fall) = event {
        return Err(IntegrationError::Fell { t: core.t, fall });
    }
    if burst.chatters(core.t, k) {
        return Err(IntegrationError::Fell {
            t: core.t,
            fall: Fall::LostFooting,
        });
    }
    core.liftoff_loss += apply_event(
        event,
        k,
        core.t,
        &mut core.y,
        &mut core.phase,
        &core.control,
        deck,
    );
    Ok((observer.event(core, event) == Flow::Stop).then_some(Reached::Stopped(event)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_the_root_to_rounding() {
        let root = locate(|t| 0.3 - t * t, 0.0, 1.0, 0.3, -0.7);
        assert!((root - 0.3f64.sqrt()).abs() < 1e-15);
    }
}
