//! The embedded Runge–Kutta stepper: one step with its error norm, Hairer's
//! step-size control, and the dense output of the last accepted step.

use super::tableau::{dopri5_coefficients, Tableau};
use super::Settings;
use crate::mechanics::dynamics::{StateVec, DYNAMIC, N};
use crate::mechanics::gait::MAX_EVENTS;

/// Largest step the integrator may take for a walker that keeps a pace, s (well below
/// a stance phase: longer steps locate an apex, where v_z is flat, to no better than
/// 1e-8 s on the reflex walker).
pub(super) const H_MAX_PACED: f64 = 0.02;
/// Largest step for the paper's walker, s: the paper's walker as it always was.
pub(super) const H_MAX_UNPACED: f64 = 0.05;

/// x += h Σ_j w_j k_j over the stages with a non-zero weight (on the first M states).
#[inline(always)]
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

/// One Runge–Kutta integrator over a fixed right-hand side, from (t, y).
pub(super) struct Stepper<'a, F: System, const S: usize> {
    f: F,
    tab: &'a Tableau,
    rtol: f64,
    atol: f64,
    pub(super) t: f64,
    pub(super) y: StateVec,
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
    pub(super) g0: [f64; MAX_EVENTS],
    pub(super) g1: [f64; MAX_EVENTS],
    /// The largest step, s.
    h_max: f64,
}

/// A right-hand side for [`Stepper`], with the event functions evaluated alongside
/// the derivative at the ends of a step.
pub(super) trait System {
    fn derivative(&self, t: f64, y: &StateVec, dy: &mut StateVec);
    fn derivative_and_events(&self, t: f64, y: &StateVec, dy: &mut StateVec, _g: &mut [f64; MAX_EVENTS]) {
        self.derivative(t, y, dy);
    }
}

// Every method `#[inline]`: the hint keeps the stepper in the codegen unit of the
// segment loop (the parent module), as it was before the split into files; without
// it, the calls cost a few per cent.
impl<'a, F: System, const S: usize> Stepper<'a, F, S> {
    #[inline]
    pub(super) fn new(f: F, tab: &'a Tableau, settings: &Settings, t: f64, y: StateVec, h_max: f64) -> Self {
        let mut f0 = [0.0; N];
        let mut g0 = [0.0; MAX_EVENTS];
        f.derivative_and_events(t, &y, &mut f0, &mut g0);
        Self {
            h_max,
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

    #[inline]
    fn stage(&mut self, i: usize, h: f64) {
        // The stages need only the states the right-hand side reads.
        let mut ys = self.y;
        axpy_stages::<DYNAMIC>(&mut ys, h, &self.tab.a[i][..i], &self.k);
        let t = self.t + self.tab.c[i] * h;
        self.f.derivative(t, &ys, &mut self.k[i]);
    }

    /// Tries a step of size h (`clipped`: cut short to end the call); returns whether
    /// it was accepted and the next step size (NaN: keep the caller's).
    #[inline]
    pub(super) fn step(&mut self, h: f64, clipped: bool) -> (bool, f64) {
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
        let h_next = (h / fac).min(self.h_max);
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
    #[inline]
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
    #[inline]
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
    #[inline]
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
    #[inline]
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
    #[inline]
    pub(super) fn at(&mut self, t: f64) -> StateVec {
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

#[cfg(test)]
mod tests {
    use super::super::tableau::{dop853, dopri5};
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
            let mut stepper = Stepper::<_, 16>::new(Oscillator, tab, &settings, 0.0, y0, H_MAX_PACED);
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
}
