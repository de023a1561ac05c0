//! Pearson's r and its p-value. For a pair of quantities (x, y) over the n fits that
//! have both,
//!
//! ```text
//! r = Σ (x_i − x̄)(y_i − ȳ) / sqrt(Σ (x_i − x̄)² Σ (y_i − ȳ)²)
//! t = r sqrt((n − 2) / (1 − r²))            (Student's t, n − 2 degrees of freedom)
//! p = 2 P(T_{n−2} > |t|) = I_{(n−2)/((n−2)+t²)}((n − 2)/2, 1/2)
//! ```
//!
//! the two-sided p-value of the null hypothesis of no correlation, with I the
//! regularised incomplete beta function (statrs' Student t). |r| = 1 gives p = 0. r is
//! undefined where either quantity is constant over the fits, or where fewer than 3
//! fits have both: it is then reported as undefined, never as a NaN.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Why a correlation has no value.
#[derive(Clone, Debug, PartialEq)]
pub enum Undefined {
    /// Fewer than 3 fits have both quantities.
    TooFew(usize),
    /// A quantity takes one value over the fits (given): r is 0/0.
    Constant(&'static str, f64),
}

/// Pearson's r and its two-sided p-value over n pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pearson {
    pub n: usize,
    pub r: f64,
    pub p: f64,
}

/// Pearson's r of x and y (the same length), and its p-value ([`p_value`]).
pub fn pearson(x: &[f64], y: &[f64]) -> Result<Pearson, Undefined> {
    let n = x.len();
    assert_eq!(n, y.len(), "paired samples");
    if n < 3 {
        return Err(Undefined::TooFew(n));
    }
    // Exactly one value, tested as such: the centred sums of a constant need not be
    // exactly 0 (its mean is rounded), and r would be rounding noise.
    for (side, v) in [("x", x), ("y", y)] {
        if v.iter().all(|a| *a == v[0]) {
            return Err(Undefined::Constant(side, v[0]));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    // Rounding can put |r| a hair above 1.
    let r = (sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0);
    Ok(Pearson {
        n,
        r,
        p: p_value(r, n),
    })
}

/// The two-sided p-value of r over n ≥ 3 pairs: Student's t with n − 2 degrees of
/// freedom at t = r sqrt((n − 2)/(1 − r²)).
pub fn p_value(r: f64, n: usize) -> f64 {
    let dof = (n - 2) as f64;
    let one_minus_r2 = (1.0 - r) * (1.0 + r);
    if one_minus_r2 <= 0.0 {
        return 0.0;
    }
    let t = r.abs() * (dof / one_minus_r2).sqrt();
    let student = StudentsT::new(0.0, 1.0, dof).expect("n - 2 >= 1 degrees of freedom");
    2.0 * student.sf(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn t_of(r: f64, n: usize) -> f64 {
        r * ((n as f64 - 2.0) / (1.0 - r * r)).sqrt()
    }

    #[test]
    fn three_pairs_give_r_and_the_one_degree_of_freedom_p() {
        // Centred x (−1, 0, 1) and y (−1, 1, 0): Σxy = 1, Σx² = Σy² = 2, so r = 1/2.
        let c = pearson(&[0.0, 1.0, 2.0], &[0.0, 2.0, 1.0]).unwrap();
        assert!((c.r - 0.5).abs() < 1e-14, "{}", c.r); // measured 1.1e-16
                                                       // With 1 degree of freedom, Student's t is Cauchy: p = 1 − (2/π) atan|t|.
        let p = 1.0 - 2.0 / PI * t_of(c.r, 3).abs().atan();
        assert!((c.p - p).abs() < 1e-14, "{} against {p}", c.p); // measured 1.1e-16
        for r in [-0.99, -0.3, 0.0, 0.42, 0.9] {
            let p = 1.0 - 2.0 / PI * t_of(r, 3).abs().atan();
            assert!((p_value(r, 3) - p).abs() < 1e-14, "r {r}"); // measured 2.2e-16 at most
        }
    }

    #[test]
    fn four_pairs_give_r_and_the_two_degree_of_freedom_p() {
        // Centred x (−1.5, −0.5, 0.5, 1.5) and y (−0.5, −1.5, 1.5, 0.5): Σxy = 3,
        // Σx² = Σy² = 5, so r = 3/5.
        let c = pearson(&[1.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0]).unwrap();
        assert!((c.r - 0.6).abs() < 1e-14, "{}", c.r); // measured 1.1e-16
                                                       // With 2 degrees of freedom P(|T| > t) = 1 − |t| / sqrt(t² + 2).
        let t = t_of(c.r, 4);
        let p = 1.0 - t.abs() / (t * t + 2.0).sqrt();
        assert!((c.p - p).abs() < 1e-13, "{} against {p}", c.p); // measured 1.3e-15
        for r in [-0.95, -0.1, 0.25, 0.7, 0.999] {
            let t = t_of(r, 4);
            let p = 1.0 - t.abs() / (t * t + 2.0).sqrt();
            assert!((p_value(r, 4) - p).abs() < 5e-14, "r {r}"); // measured 8.3e-16 at most
        }
    }

    /// A spread of values without a random number generator.
    fn wiggle(n: usize, seed: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (seed * (i as f64 + 1.0)).sin() * 3.0 + 0.1 * i as f64)
            .collect()
    }

    #[test]
    fn exactly_linear_data_correlate_fully_with_p_zero() {
        let x = wiggle(10, 1.3);
        let up: Vec<f64> = x.iter().map(|v| 3.0 * v - 2.0).collect();
        let down: Vec<f64> = x.iter().map(|v| -0.5 * v + 7.0).collect();
        let c = pearson(&x, &up).unwrap();
        assert!((c.r - 1.0).abs() < 1e-14 && c.p < 1e-12, "{c:?}"); // measured r = 1 and p = 0 exactly
        let c = pearson(&x, &down).unwrap();
        assert!((c.r + 1.0).abs() < 1e-14 && c.p < 1e-12, "{c:?}"); // measured r + 1 = 1e-16, p 7e-64
    }

    #[test]
    fn r_is_invariant_under_affine_maps_and_changes_sign_with_one() {
        let x = wiggle(12, 0.7);
        let y: Vec<f64> = x.iter().zip(wiggle(12, 2.9)).map(|(a, b)| 0.5 * a + b).collect();
        let c = pearson(&x, &y).unwrap();
        assert!(c.r.abs() > 0.2 && c.r.abs() < 0.8, "a middling r: {}", c.r); // measured 0.446
        let map = |v: &[f64], a: f64, b: f64| v.iter().map(|u| a * u + b).collect::<Vec<_>>();
        let scaled = pearson(&map(&x, 2.5e4, -1e3), &map(&y, 1e-3, 0.04)).unwrap();
        assert!((scaled.r - c.r).abs() < 1e-14, "{} against {}", scaled.r, c.r); // measured 1.7e-16
        assert!((scaled.p - c.p).abs() < 1e-13); // measured 1.2e-15
        let flipped = pearson(&map(&x, -4.0, 1.0), &y).unwrap();
        assert!((flipped.r + c.r).abs() < 1e-14, "{}", flipped.r); // measured 0
    }

    #[test]
    fn a_constant_or_too_few_pairs_leave_r_undefined() {
        let x = wiggle(6, 1.1);
        assert_eq!(pearson(&x, &[0.04; 6]), Err(Undefined::Constant("y", 0.04)));
        assert_eq!(pearson(&[0.1; 6], &x), Err(Undefined::Constant("x", 0.1)));
        assert_eq!(pearson(&x[..2], &x[..2]), Err(Undefined::TooFew(2)));
    }
}
