//! Per-step balance feedback (docs/model.md §7). At every apex the deviation of the
//! state from the periodic orbit sets the next touchdown angle, lateral step offset
//! and push-off rate, u = −K δs, with K the discrete LQR gain of the linearised
//! apex-to-apex map. On the orbit δs = 0, so the feedback is silent there.

use nalgebra::{Complex, DMatrix, DVector};

use crate::dynamics::Constants;
use crate::gait::Control;
use crate::integrate::Settings;
use crate::orbit::{half_cycle, Apex, GaitError, Orbit};

/// Size of the feedback state: the apex state (d_x, d_y, d_z, w_x, w_y) and the
/// stance foot's lateral offset from the walking line, e (all mirrored).
pub const STATE: usize = 6;
/// Controls: touchdown angle α (rad), lateral step offset b (m), push-off rate ρ (m/s).
pub const CONTROLS: usize = 3;

/// Scales that make deviations comparable in the LQR cost: what counts as "large".
const STATE_SCALE: [f64; STATE] = [0.01, 0.01, 0.005, 0.05, 0.05, 0.02];
const CONTROL_SCALE: [f64; CONTROLS] = [0.05, 0.02, 0.05];
/// Bounds of the feedback's excursion from the orbit's control (saturation).
const CONTROL_LIMIT: [f64; CONTROLS] = [0.15, 0.08, 0.25];

/// The linearised step-to-step map and the feedback that stabilises it.
#[derive(Clone, Debug, PartialEq)]
pub struct Feedback {
    /// δs' = A δs + B δu (mirrored apex states, one half cycle apart).
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// u = u* − K (s − s*).
    pub gain: DMatrix<f64>,
    /// Eigenvalues of A: the passive walker's step-to-step multipliers.
    pub open_loop: Vec<Complex<f64>>,
    /// Eigenvalues of A − B K: the controlled walker's multipliers.
    pub closed_loop: Vec<Complex<f64>>,
    /// The orbit's feedback state s* and control u*.
    pub s_star: [f64; STATE],
    pub u_star: Control,
    /// Which controls are in use (push-off may be off).
    pub active: [bool; CONTROLS],
}

fn control_vector(c: &Control) -> [f64; CONTROLS] {
    [c.alpha, c.step_offset, c.push_rate]
}

fn control_from(u: &[f64; CONTROLS]) -> Control {
    Control {
        alpha: u[0],
        step_offset: u[1],
        push_rate: u[2],
    }
}

/// One half cycle of the feedback state: s at an apex on the right leg → s' mirrored.
fn step_map(
    k: &Constants,
    s: &[f64; STATE],
    u: &[f64; CONTROLS],
    push_enabled: bool,
    settings: &Settings,
) -> Result<[f64; STATE], GaitError> {
    let apex = Apex::from_slice(&s[..5]);
    let hc = half_cycle(k, &apex, &control_from(u), push_enabled, settings)?;
    let n = hc.next.to_array();
    // The right foot stood at e; the left one lands at e + step, mirrored: −(e + step).
    let e_next = -(s[5] + hc.foot_step.y);
    Ok([n[0], n[1], n[2], n[3], n[4], e_next])
}

impl Feedback {
    /// Linearises the apex map about `orbit` by central differences and solves the
    /// discrete Riccati equation for the LQR gain.
    pub fn design(
        k: &Constants,
        orbit: &Orbit,
        push_enabled: bool,
        settings: &Settings,
    ) -> Result<Self, GaitError> {
        let a0 = orbit.apex.to_array();
        let s_star = [
            a0[0],
            a0[1],
            a0[2],
            a0[3],
            a0[4],
            -0.5 * orbit.half_cycle.foot_step.y,
        ];
        let u_star = control_vector(&orbit.control);
        let active = [true, true, push_enabled];
        let planar = orbit.apex.d.y == 0.0 && orbit.apex.w.y == 0.0;
        // Central differences of the map in each state and each active control.
        let derivative = |perturb: &dyn Fn(f64) -> ([f64; STATE], [f64; CONTROLS])| {
            let h = 1e-6;
            let ((sp, up), (sm, um)) = (perturb(h), perturb(-h));
            let fp = step_map(k, &sp, &up, push_enabled, settings)?;
            let fm = step_map(k, &sm, &um, push_enabled, settings)?;
            Ok::<_, GaitError>(DVector::from_iterator(
                STATE,
                (0..STATE).map(|i| (fp[i] - fm[i]) / (2.0 * h)),
            ))
        };
        let mut a = DMatrix::zeros(STATE, STATE);
        let mut b = DMatrix::zeros(STATE, CONTROLS);
        for j in 0..STATE {
            a.set_column(
                j,
                &derivative(&|h| {
                    let mut s = s_star;
                    s[j] += h;
                    (s, u_star)
                })?,
            );
        }
        for j in (0..CONTROLS).filter(|&j| active[j]) {
            b.set_column(
                j,
                &derivative(&|h| {
                    let mut u = u_star;
                    u[j] += h;
                    (s_star, u)
                })?,
            );
        }
        if planar {
            // Mirror symmetry decouples the sagittal (d_x, d_z, w_x; α, ρ) and lateral
            // (d_y, w_y, e; b) parts of a planar gait exactly: drop the round-off.
            let lateral = |i: usize| matches!(i, 1 | 4 | 5);
            for i in 0..STATE {
                for j in 0..STATE {
                    if lateral(i) != lateral(j) {
                        a[(i, j)] = 0.0;
                    }
                }
                for j in 0..CONTROLS {
                    if lateral(i) != (j == 1) {
                        b[(i, j)] = 0.0;
                    }
                }
            }
        }
        // Scaled coordinates: s = S s̃, u = U ũ; unit weights on s̃ and ũ.
        let s_scale = DMatrix::from_diagonal(&DVector::from_row_slice(&STATE_SCALE));
        let u_scale = DMatrix::from_diagonal(&DVector::from_row_slice(&CONTROL_SCALE));
        let s_inv = DMatrix::from_diagonal(&DVector::from_iterator(
            STATE,
            STATE_SCALE.iter().map(|x| 1.0 / x),
        ));
        let a_t = &s_inv * &a * &s_scale;
        let b_t = &s_inv * &b * &u_scale;
        let gain_t = lqr_gain(&a_t, &b_t).ok_or_else(|| {
            GaitError::Sequence("the gait cannot be stabilised by step-to-step feedback".into())
        })?;
        let gain = &u_scale * gain_t * &s_inv;
        let closed = &a - &b * &gain;
        Ok(Self {
            open_loop: a.complex_eigenvalues().iter().copied().collect(),
            closed_loop: closed.complex_eigenvalues().iter().copied().collect(),
            a,
            b,
            gain,
            s_star,
            u_star: orbit.control,
            active,
        })
    }

    /// The control for the half cycle that starts at this apex.
    pub fn control(&self, s: &[f64; STATE]) -> Control {
        let delta = DVector::from_iterator(STATE, s.iter().zip(&self.s_star).map(|(x, x0)| x - x0));
        let du = &self.gain * delta;
        let mut u = control_vector(&self.u_star);
        for j in 0..CONTROLS {
            if self.active[j] {
                u[j] -= du[j].clamp(-CONTROL_LIMIT[j], CONTROL_LIMIT[j]);
            }
        }
        control_from(&u)
    }

    /// Largest modulus of the controlled walker's step-to-step multipliers.
    pub fn spectral_radius(&self) -> f64 {
        self.closed_loop.iter().map(|z| z.norm()).fold(0.0, f64::max)
    }
}

/// Discount of future deviations in the LQR cost, Σ β^(2j) (|s̃_j|² + |ũ_j|²): it keeps
/// the Riccati equation solvable where a mode cannot be controlled but is neutral,
/// as the energy of the conservative walker is (no control does work there).
const DISCOUNT: f64 = 0.99;

/// Discrete LQR gain K = (I + BᵀPB)⁻¹ BᵀPA for unit weights and discount β, P from
/// iterating the Riccati equation; `None` if it does not converge (not stabilisable).
fn lqr_gain(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (a, b) = (&(a * DISCOUNT), &(b * DISCOUNT));
    let n = a.nrows();
    let m = b.ncols();
    let q = DMatrix::<f64>::identity(n, n);
    let r = DMatrix::<f64>::identity(m, m);
    let mut p = q.clone();
    for _ in 0..100_000 {
        let btp = b.transpose() * &p;
        let s = &r + &btp * b;
        let gain = s.clone().lu().solve(&(&btp * a))?;
        let next = &q + a.transpose() * &p * a - a.transpose() * &p * b * &gain;
        let change = (&next - &p).amax() / next.amax().max(1.0);
        p = next;
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        if change < 1e-13 {
            let btp = b.transpose() * &p;
            return (&r + &btp * b).lu().solve(&(&btp * a));
        }
    }
    None
}
