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

use std::sync::OnceLock;

use differential_equations::tableau::ButcherTableau;

use crate::deck::Deck;
use crate::dynamics::{self, rhs, rhs_of_legs, Constants, StateVec, Support, DYNAMIC, N};
use crate::gait::{
    apply_event, armed_events, event_value, event_values, overdue_margin, touchdown_height, Control, Fall,
    GaitEvent, Phase, MAX_EVENTS,
};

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
                crate::gait::COLLAPSE_FRACTION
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

/// Largest step the integrator may take, s (well below a stance phase).
const H_MAX: f64 = 0.05;

/// An embedded explicit Runge–Kutta pair with dense output: stages (c, a),
/// weights (b), error estimators (err5; err3 for DOP853's second one) and the
/// dense-output rows d (Hairer's d_ij).
struct Tableau {
    c: [f64; 16],
    a: [[f64; 16]; 16],
    b: [f64; 16],
    err5: [f64; 16],
    err3: [f64; 16],
    d: [[f64; 16]; 4],
    /// Stages before the new solution (12 for DOP853, 6 for DOPRI5).
    stages: usize,
    /// Whether the error estimate uses f(t + h, y1) (DOPRI5) or not (DOP853).
    error_uses_end: bool,
    /// Extra stages computed for the dense output only (DOP853's 14–16).
    extra: std::ops::Range<usize>,
    dense_rows: usize,
    /// Step-size control: exponent 1/(order), shrink and growth limits.
    exponent: f64,
    max_shrink: f64,
    max_growth: f64,
    /// Below this error the step grows by max_growth: (0.9 / max_growth)^order.
    tiny_error: f64,
}

impl Tableau {
    /// Where f(t + h, y1) is kept among the stages.
    fn end_stage(&self) -> usize {
        self.stages
    }
}

fn pad<const M: usize>(x: &[f64; M]) -> [f64; 16] {
    let mut out = [0.0; 16];
    out[..M].copy_from_slice(x);
    out
}

/// DOP853: 8th order, 12 stages, 7th-order dense output with three extra stages.
fn dop853() -> &'static Tableau {
    static TABLEAU: OnceLock<Tableau> = OnceLock::new();
    TABLEAU.get_or_init(|| {
        let t = ButcherTableau::<f64, 12, 16>::dop853();
        let (bh, er, bi) = (
            t.bh.expect("DOP853 has bh"),
            t.er.expect("DOP853 has er"),
            t.bi.expect("DOP853 has bi"),
        );
        let mut err3 = [0.0; 16];
        for i in 0..12 {
            err3[i] = t.b[i] - bh[i];
        }
        Tableau {
            c: t.c,
            a: t.a,
            b: pad(&t.b),
            err5: pad(&er),
            err3,
            d: [bi[4], bi[5], bi[6], bi[7]],
            stages: 12,
            error_uses_end: false,
            extra: 13..16,
            dense_rows: 4,
            exponent: 1.0 / 8.0,
            max_shrink: 3.0,
            max_growth: 6.0,
            tiny_error: (0.9f64 / 6.0).powi(8),
        }
    })
}

/// DOPRI5: 5th order, 6 stages plus the first-same-as-last, 4th-order dense output.
/// Cheaper where the communication step, not accuracy, limits the step.
fn dopri5() -> &'static Tableau {
    static TABLEAU: OnceLock<Tableau> = OnceLock::new();
    TABLEAU.get_or_init(|| {
        let t = ButcherTableau::<f64, 7, 7>::dopri5();
        let (er, bi) = (t.er.expect("DOPRI5 has er"), t.bi.expect("DOPRI5 has bi"));
        Tableau {
            c: pad(&t.c),
            a: std::array::from_fn(|i| if i < 7 { pad(&t.a[i]) } else { [0.0; 16] }),
            b: pad(&t.b),
            err5: pad(&er),
            err3: [0.0; 16],
            d: [pad(&bi[0]), [0.0; 16], [0.0; 16], [0.0; 16]],
            stages: 6,
            error_uses_end: true,
            extra: 0..0,
            dense_rows: 1,
            exponent: 1.0 / 5.0,
            max_shrink: 5.0,
            max_growth: 10.0,
            tiny_error: (0.9f64 / 10.0).powi(5),
        }
    })
}

/// x += h Σ_j w_j k_j over the stages with a non-zero weight.
#[inline(always)]
/// (on the first M states).
fn axpy_stages<const M: usize>(x: &mut StateVec, h: f64, weights: &[f64], k: &[StateVec]) {
    for (w, kj) in weights.iter().zip(k) {
        if *w != 0.0 {
            let hw = h * w;
            for (xn, kn) in x[..M].iter_mut().zip(&kj[..M]) {
                *xn += hw * kn;
            }
        }
    }
}

/// DOPRI5's coefficients (Dormand & Prince 1980), the same numbers as the crate's
/// tableau (a unit test compares them).
mod dopri5_coefficients {
    pub const C2: f64 = 0.2;
    pub const C3: f64 = 0.3;
    pub const C4: f64 = 0.8;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 0.2;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const B1: f64 = 35.0 / 384.0;
    pub const B3: f64 = 500.0 / 1113.0;
    pub const B4: f64 = 125.0 / 192.0;
    pub const B5: f64 = -2187.0 / 6784.0;
    pub const B6: f64 = 11.0 / 84.0;
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
}

/// A call shorter than this is integrated with DOPRI5, a longer one with DOP853, s.
const SHORT_SPAN: f64 = 2.5e-3;

/// One Runge–Kutta integrator over a fixed right-hand side, from (t, y).
struct Stepper<'a, F: System, const S: usize> {
    f: F,
    tab: &'a Tableau,
    rtol: f64,
    atol: f64,
    t: f64,
    y: StateVec,
    /// f(t, y): the first stage (FSAL).
    f0: StateVec,
    /// The stages of the last accepted step, for its dense output.
    k: [StateVec; S],
    t_prev: f64,
    y_prev: StateVec,
    h_prev: f64,
    dense: Option<[StateVec; 8]>,
    /// The armed events' functions at the start, and at the end of the last accepted
    /// step (computed with the derivatives there, from the same leg kinematics).
    g0: [f64; MAX_EVENTS],
    g1: [f64; MAX_EVENTS],
}

/// A right-hand side for [`Stepper`], with the event functions evaluated alongside
/// the derivative at the ends of a step.
trait System {
    fn derivative(&self, t: f64, y: &StateVec, dy: &mut StateVec);
    fn derivative_and_events(&self, t: f64, y: &StateVec, dy: &mut StateVec, _g: &mut [f64; MAX_EVENTS]) {
        self.derivative(t, y, dy);
    }
}

/// The walker in one phase, on one deck motion, with its armed events.
struct Walk<'a> {
    k: &'a Constants,
    support: Support,
    deck: &'a Deck,
    events: &'a [GaitEvent],
    touchdown_height: f64,
}

impl System for Walk<'_> {
    fn derivative(&self, t: f64, y: &StateVec, dy: &mut StateVec) {
        rhs(self.k, t, y, &self.support, self.deck, dy);
    }
    fn derivative_and_events(&self, t: f64, y: &StateVec, dy: &mut StateVec, g: &mut [f64; MAX_EVENTS]) {
        let legs = dynamics::legs(self.k, t, y, &self.support, self.deck);
        rhs_of_legs(self.k, y, &self.support, &legs, self.deck, dy);
        event_values(
            self.events,
            self.k,
            t,
            y,
            &legs,
            self.touchdown_height,
            self.deck,
            g,
        );
    }
}

impl<'a, F: System, const S: usize> Stepper<'a, F, S> {
    fn new(f: F, tab: &'a Tableau, settings: &Settings, t: f64, y: StateVec) -> Self {
        let mut f0 = [0.0; N];
        let mut g0 = [0.0; MAX_EVENTS];
        f.derivative_and_events(t, &y, &mut f0, &mut g0);
        Self {
            g0,
            g1: g0,
            f,
            tab,
            rtol: settings.rtol,
            atol: settings.atol,
            t,
            y,
            f0,
            k: [[0.0; N]; S],
            t_prev: t,
            y_prev: y,
            h_prev: 0.0,
            dense: None,
        }
    }

    fn stage(&mut self, i: usize, h: f64) {
        // The stages need only the states the right-hand side reads.
        let mut ys = self.y;
        axpy_stages::<DYNAMIC>(&mut ys, h, &self.tab.a[i][..i], &self.k);
        let t = self.t + self.tab.c[i] * h;
        self.f.derivative(t, &ys, &mut self.k[i]);
    }

    /// Tries a step of size h (`clipped`: cut short to end the call); returns whether
    /// it was accepted and the next step size (NaN: keep the caller's).
    fn step(&mut self, h: f64, clipped: bool) -> (bool, f64) {
        let tab = self.tab;
        let mut f1 = [0.0; N];
        let mut g1 = [0.0; MAX_EVENTS];
        self.k[0] = self.f0;
        let (y1, err5, err3) = if tab.error_uses_end {
            let (y1, err5) = self.dopri5_stages(h, &mut f1, &mut g1);
            (y1, err5, 0.0)
        } else {
            self.general_stages(h)
        };
        // Hairer's norm (for DOPRI5, whose err3 is 0, the RMS of the 5th-order estimate).
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err5 * (1.0 / (deno * DYNAMIC as f64)).sqrt();
        // Hairer's controller: safety 0.9, bounded growth and shrink.
        // A tiny error grows the step by the most allowed: no power needed.
        // A step cut short to end the call, and accepted, says nothing new about the
        // step size: the caller keeps its own (NaN here).
        if clipped && err <= 1.0 {
            return self.accept(h, y1, f1, g1, f64::NAN);
        }
        let fac = if err < tab.tiny_error {
            1.0 / tab.max_growth
        } else {
            (err.powf(tab.exponent) / 0.9).clamp(1.0 / tab.max_growth, tab.max_shrink)
        };
        let h_next = (h / fac).min(H_MAX);
        if err > 1.0 || !err.is_finite() {
            let h_next = if err.is_finite() {
                h / fac.max(1.0)
            } else {
                0.25 * h
            };
            return (false, h_next);
        }
        self.accept(h, y1, f1, g1, h_next)
    }

    /// Takes the step: the end derivative (if the error estimate did not need it
    /// already) and events, and the new start.
    fn accept(
        &mut self,
        h: f64,
        y1: StateVec,
        mut f1: StateVec,
        mut g1: [f64; MAX_EVENTS],
        h_next: f64,
    ) -> (bool, f64) {
        if !self.tab.error_uses_end {
            self.f.derivative_and_events(self.t + h, &y1, &mut f1, &mut g1);
            self.k[self.tab.end_stage()] = f1;
        }
        self.g1 = g1;
        self.t_prev = self.t;
        self.y_prev = self.y;
        self.h_prev = h;
        self.t += h;
        self.y = y1;
        self.f0 = f1;
        self.dense = None;
        (true, h_next)
    }

    /// Stages, new solution and error sums (5th- and 3rd-order) of a tableau whose
    /// error estimate does not use the end derivative (DOP853).
    fn general_stages(&mut self, h: f64) -> (StateVec, f64, f64) {
        let tab = self.tab;
        let stages = tab.stages;
        for i in 1..stages {
            self.stage(i, h);
        }
        let mut y1 = self.y;
        axpy_stages::<N>(&mut y1, h, &tab.b[..stages], &self.k);
        let (mut e5, mut e3) = ([0.0; N], [0.0; N]);
        axpy_stages::<DYNAMIC>(&mut e5, 1.0, &tab.err5[..stages], &self.k);
        axpy_stages::<DYNAMIC>(&mut e3, 1.0, &tab.err3[..stages], &self.k);
        let (mut err5, mut err3) = (0.0, 0.0);
        for n in 0..DYNAMIC {
            let scale = self.atol + self.rtol * self.y[n].abs().max(y1[n].abs());
            err5 += (e5[n] / scale).powi(2);
            err3 += (e3[n] / scale).powi(2);
        }
        (y1, err5, err3)
    }

    /// DOPRI5's stages written out with its coefficients as constants (the call of
    /// every co-simulation step; the general loop costs twice as much here), the end
    /// derivative and events, and the error sum.
    fn dopri5_stages(&mut self, h: f64, f1: &mut StateVec, g1: &mut [f64; MAX_EVENTS]) -> (StateVec, f64) {
        use dopri5_coefficients::*;
        let (t, y) = (self.t, self.y);
        let k = &mut self.k;
        let f = &self.f;
        let mut ys = y;
        macro_rules! stage {
            ($i:expr, $c:expr, [$($a:expr => $j:expr),+]) => {
                for n in 0..DYNAMIC {
                    ys[n] = y[n] + h * (0.0 $(+ $a * k[$j][n])+);
                }
                f.derivative(t + $c * h, &ys, &mut k[$i]);
            };
        }
        stage!(1, C2, [A21 => 0]);
        stage!(2, C3, [A31 => 0, A32 => 1]);
        stage!(3, C4, [A41 => 0, A42 => 1, A43 => 2]);
        stage!(4, C5, [A51 => 0, A52 => 1, A53 => 2, A54 => 3]);
        stage!(5, 1.0, [A61 => 0, A62 => 1, A63 => 2, A64 => 3, A65 => 4]);
        let mut y1 = y;
        for n in 0..N {
            y1[n] = y[n] + h * (B1 * k[0][n] + B3 * k[2][n] + B4 * k[3][n] + B5 * k[4][n] + B6 * k[5][n]);
        }
        f.derivative_and_events(t + h, &y1, f1, g1);
        k[6] = *f1;
        let mut err5 = 0.0;
        for n in 0..DYNAMIC {
            let e = E1 * k[0][n] + E3 * k[2][n] + E4 * k[3][n] + E5 * k[4][n] + E6 * k[5][n] + E7 * k[6][n];
            let scale = self.atol + self.rtol * y[n].abs().max(y1[n].abs());
            err5 += (e / scale).powi(2);
        }
        (y1, err5)
    }

    /// Coefficients of the last step's interpolant (DOP853: three more stages, once).
    fn dense(&mut self) -> &[StateVec; 8] {
        if self.dense.is_none() {
            let tab = self.tab;
            let h = self.h_prev;
            if !tab.extra.is_empty() {
                // The extra stages are evaluated from the step's start.
                let (t, y) = (self.t, self.y);
                self.t = self.t_prev;
                self.y = self.y_prev;
                for i in tab.extra.clone() {
                    self.stage(i, h);
                }
                self.t = t;
                self.y = y;
            }
            let end = tab.end_stage();
            let mut cont = [[0.0; N]; 8];
            for n in 0..N {
                let diff = self.y[n] - self.y_prev[n];
                let bspl = h * self.k[0][n] - diff;
                cont[0][n] = self.y_prev[n];
                cont[1][n] = diff;
                cont[2][n] = bspl;
                cont[3][n] = diff - h * self.k[end][n] - bspl;
                for (row, d) in tab.d.iter().enumerate().take(tab.dense_rows) {
                    let sum: f64 = d.iter().zip(&self.k).map(|(dj, kj)| dj * kj[n]).sum();
                    cont[4 + row][n] = h * sum;
                }
            }
            self.dense = Some(cont);
        }
        self.dense.as_ref().expect("just computed")
    }

    /// The dense output at t within the last step; its end state at its end.
    fn at(&mut self, t: f64) -> StateVec {
        if t >= self.t {
            return self.y;
        }
        let s = (t - self.t_prev) / self.h_prev;
        let s1 = 1.0 - s;
        let rows = self.tab.dense_rows;
        let c = self.dense();
        // DOP853 adds its higher-order part; DOPRI5 has only the first.
        let mut conpar = c[4];
        if rows > 1 {
            for (((p, c5), c6), c7) in conpar.iter_mut().zip(&c[5]).zip(&c[6]).zip(&c[7]) {
                *p += s * (c5 + s1 * (c6 + s * c7));
            }
        }
        let mut out = [0.0; N];
        let terms = c[0].iter().zip(&c[1]).zip(&c[2]).zip(&c[3]).zip(&conpar);
        for (o, ((((c0, c1), c2), c3), p)) in out.iter_mut().zip(terms) {
            *o = c0 + s * (c1 + s1 * (c2 + s * (c3 + s1 * p)));
        }
        out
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
    let mut burst = Burst {
        t: f64::NEG_INFINITY,
        count: 0,
    };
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
            touchdown_height: if core.phase.swing.is_some() {
                touchdown_height(k, &core.control)
            } else {
                0.0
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
    let mut stepper = Stepper::<_, S>::new(walk, tab, settings, core.t, core.y);
    let mut g_prev = stepper.g0;
    // An armed event already past its threshold (the inputs jumped) fires now.
    if let Some(i) = (0..n).find(|&i| g_prev[i] < -overdue_margin(events[i], k)) {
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
        let mut hit: Option<(f64, usize)> = None;
        for i in 0..n {
            if g_prev[i] > 0.0 && g_new[i] <= 0.0 {
                let (phase, control) = (core.phase, core.control);
                let g = |t: f64| {
                    let yt = stepper.at(t);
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
/// Counts events that follow each other within [`Burst::WINDOW`]: a walker whose
/// feet touch down and lift off again and again at once has lost its footing.
struct Burst {
    t: f64,
    count: u32,
}

impl Burst {
    const WINDOW: f64 = 1e-4;
    const MAX: u32 = 12;
    fn chatters(&mut self, t: f64) -> bool {
        self.count = if t - self.t < Self::WINDOW {
            self.count + 1
        } else {
            0
        };
        self.t = t;
        self.count > Self::MAX
    }
}

/// Applies an event at core's instant and tells the observer; `Some` if it stops.
fn fire(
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
    if burst.chatters(core.t) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// ẍ = −ω² x in the first two states; the rest stay still.
    struct Oscillator;
    impl System for Oscillator {
        fn derivative(&self, _t: f64, y: &StateVec, dy: &mut StateVec) {
            *dy = [0.0; N];
            dy[0] = y[1];
            dy[1] = -250.0 * y[0];
        }
    }

    #[test]
    fn dense_output_is_as_accurate_as_the_steps() {
        let omega = 250f64.sqrt();
        for (tab, rtol) in [dop853(), dopri5()]
            .into_iter()
            .flat_map(|t| [(t, 1e-8), (t, 1e-10), (t, 1e-12)])
        {
            let settings = Settings {
                rtol,
                atol: rtol * 1e-2,
            };
            let mut y0 = [0.0; N];
            y0[0] = 1.0;
            let mut stepper = Stepper::<_, 16>::new(Oscillator, tab, &settings, 0.0, y0);
            let (mut h, mut end_error, mut dense_error) = (1e-3, 0.0f64, 0.0f64);
            while stepper.t < 5.0 {
                let t0 = stepper.t;
                let (accepted, next) = stepper.step(h, false);
                h = next;
                if !accepted {
                    continue;
                }
                end_error = end_error.max((stepper.y[0] - (omega * stepper.t).cos()).abs());
                for f in [0.2, 0.5, 0.9] {
                    let t = t0 + f * (stepper.t - t0);
                    dense_error = dense_error.max((stepper.at(t)[0] - (omega * t).cos()).abs());
                }
            }
            assert!(
                end_error < 100.0 * rtol,
                "rtol {rtol}: global error {end_error:.2e}"
            );
            assert!(
                dense_error < 2.0 * end_error + 10.0 * rtol,
                "rtol {rtol}: dense {dense_error:.2e} vs {end_error:.2e}"
            );
        }
    }

    #[test]
    fn written_out_dopri5_coefficients_are_the_tableau_s() {
        use dopri5_coefficients::*;
        let t = dopri5();
        let a = [
            [A21, 0.0, 0.0, 0.0, 0.0],
            [A31, A32, 0.0, 0.0, 0.0],
            [A41, A42, A43, 0.0, 0.0],
            [A51, A52, A53, A54, 0.0],
            [A61, A62, A63, A64, A65],
        ];
        for (i, row) in a.iter().enumerate() {
            assert_eq!(&t.a[i + 1][..5], row, "row {}", i + 2);
        }
        assert_eq!(&t.c[1..5], &[C2, C3, C4, C5]);
        assert_eq!(&t.b[..6], &[B1, 0.0, B3, B4, B5, B6]);
        assert_eq!(&t.err5[..7], &[E1, 0.0, E3, E4, E5, E6, E7]);
    }

    #[test]
    fn illinois_finds_the_root_to_rounding() {
        let root = locate(|t| 0.3 - t * t, 0.0, 1.0, 0.3, -0.7);
        assert!((root - 0.3f64.sqrt()).abs() < 1e-15);
    }
}
