//! The Butcher tableaux: DOP853 and DOPRI5, padded to one shape, with their
//! dense-output coefficients and step-size-control constants.

use std::sync::OnceLock;

use differential_equations::tableau::ButcherTableau;

/// An embedded explicit Runge–Kutta pair with dense output: stages (c, a),
/// weights (b), error estimators (err5; err3 for DOP853's second one) and the
/// dense-output rows d (Hairer's d_ij).
pub(super) struct Tableau {
    pub(super) c: [f64; 16],
    pub(super) a: [[f64; 16]; 16],
    pub(super) b: [f64; 16],
    pub(super) err5: [f64; 16],
    pub(super) err3: [f64; 16],
    pub(super) d: [[f64; 16]; 4],
    /// Stages before the new solution (12 for DOP853, 6 for DOPRI5).
    pub(super) stages: usize,
    /// Whether the error estimate uses f(t + h, y1) (DOPRI5) or not (DOP853).
    pub(super) error_uses_end: bool,
    /// Extra stages computed for the dense output only (DOP853's 14–16).
    pub(super) extra: std::ops::Range<usize>,
    pub(super) dense_rows: usize,
    /// Step-size control: exponent 1/(order), shrink and growth limits.
    pub(super) exponent: f64,
    pub(super) max_shrink: f64,
    pub(super) max_growth: f64,
    /// Below this error the step grows by max_growth: (0.9 / max_growth)^order.
    pub(super) tiny_error: f64,
}

impl Tableau {
    /// Where f(t + h, y1) is kept among the stages.
    pub(super) fn end_stage(&self) -> usize {
        self.stages
    }
}

fn pad<const M: usize>(x: &[f64; M]) -> [f64; 16] {
    let mut out = [0.0; 16];
    out[..M].copy_from_slice(x);
    out
}

/// DOP853: 8th order, 12 stages, 7th-order dense output with three extra stages.
pub(super) fn dop853() -> &'static Tableau {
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
pub(super) fn dopri5() -> &'static Tableau {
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

/// DOPRI5's coefficients (Dormand & Prince 1980), the same numbers as the crate's
/// tableau (a unit test compares them), as constants for the written-out stepper.
pub(super) mod dopri5_coefficients {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
