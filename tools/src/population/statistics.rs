//! The statistics of a population: the spread of a quantity and least-squares lines,
//! pooled and within subjects.
//!
//! # The spread
//! Per quantity: min, quartiles and max over the n fits that have it. A quantile p is
//! interpolated linearly between the sorted values x_(0) ≤ … ≤ x_(n−1) (Hyndman & Fan's
//! type 7, numpy's default): with h = (n − 1) p and j = ⌊h⌋,
//!
//! ```text
//! q(p) = x_(j) + (h − j) (x_(j+1) − x_(j)).
//! ```
//!
//! # The regressions
//! Least squares y = a + b x over n pairs, with S_xy = Σ (x − x̄)(y − ȳ):
//!
//! ```text
//! b = S_xy / S_xx,   a = ȳ − b x̄,   r² = S_xy² / (S_xx S_yy),
//! s² = Σ (y − a − b x)² / (n − 2)                      (the residual spread),
//! SE(b) = s / sqrt(S_xx),   SE(a) = s sqrt(1/n + x̄² / S_xx),
//! p = 2 P(T_{n−2} > |b| / SE(b))                         (Student's t, statrs).
//! ```
//!
//! A crowd generator samples y = a + b x + ε with ε ~ N(0, s²). The within-subject
//! slope removes each subject's own level: over the subjects with two or more trials
//! (a subject is a trial name's part before its first `_`), b_w = Σ (x − x̄_i)(y − ȳ_i)
//! / Σ (x − x̄_i)², with x̄_i, ȳ_i subject i's means, N − G − 1 degrees of freedom for N
//! such trials of G subjects (the fixed-effects estimator). It is how one pedestrian's
//! stiffness changes when the same person walks faster; the pooled slope is how
//! stiffness changes across a crowd walking at different frequencies.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Min, quartiles and max of n values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub n: usize,
    pub min: f64,
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub max: f64,
}

/// The quantile `p` of sorted values, interpolated linearly (type 7).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let j = h.floor() as usize;
    match sorted.get(j + 1) {
        Some(next) => sorted[j] + (h - j as f64) * (next - sorted[j]),
        None => sorted[j],
    }
}

/// The spread of `values` (none for no value).
pub fn spread(values: &[f64]) -> Option<Spread> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Some(Spread {
        n: v.len(),
        min: v[0],
        q1: quantile(&v, 0.25),
        median: quantile(&v, 0.5),
        q3: quantile(&v, 0.75),
        max: v[v.len() - 1],
    })
}

/// A least-squares line y = intercept + slope x and its statistics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Line {
    pub n: usize,
    pub slope: f64,
    pub intercept: f64,
    pub r2: f64,
    pub slope_se: f64,
    pub intercept_se: f64,
    /// Two-sided p-value of slope 0.
    pub p: f64,
    /// Residual standard deviation s (n − 2 degrees of freedom).
    pub residual_sd: f64,
}

impl Line {
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// The two-sided p-value of a t statistic with `dof` degrees of freedom (0 for an
/// infinite t: an exact fit).
pub fn two_sided_p(t: f64, dof: f64) -> f64 {
    if !t.is_finite() {
        return 0.0;
    }
    let student = StudentsT::new(0.0, 1.0, dof).expect("at least one degree of freedom");
    2.0 * student.sf(t.abs())
}

/// The least-squares line of y on x (the same length, n ≥ 3, x not constant).
pub fn regress(x: &[f64], y: &[f64]) -> Result<Line, String> {
    let n = x.len();
    assert_eq!(n, y.len(), "paired samples");
    if n < 3 {
        return Err(format!("{n} pairs: a regression with a residual spread needs 3"));
    }
    if x.iter().all(|v| *v == x[0]) {
        return Err(format!("x is constant ({}) over the pairs", x[0]));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let dof = (n - 2) as f64;
    let s = (sse / dof).sqrt();
    let slope_se = s / sxx.sqrt();
    Ok(Line {
        n,
        slope,
        intercept,
        r2: if syy > 0.0 { sxy * sxy / (sxx * syy) } else { 1.0 },
        slope_se,
        intercept_se: s * (1.0 / n as f64 + mx * mx / sxx).sqrt(),
        p: two_sided_p(slope / slope_se, dof),
        residual_sd: s,
    })
}

/// The within-subject (fixed-effects) slope of y on x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Within {
    /// Subjects with two or more trials, and their trials.
    pub subjects: usize,
    pub n: usize,
    pub slope: f64,
    pub slope_se: f64,
    pub p: f64,
    /// Residual standard deviation about the subjects' own lines (N − G − 1 degrees of
    /// freedom).
    pub residual_sd: f64,
}

/// The within-subject slope of y on x over the subjects (labels) with two or more
/// trials.
pub fn within_subject(x: &[f64], y: &[f64], subject: &[&str]) -> Result<Within, String> {
    let mut names: Vec<&str> = subject.to_vec();
    names.sort_unstable();
    names.dedup();
    let (mut sxy, mut sxx, mut groups, mut n) = (0.0, 0.0, Vec::new(), 0);
    for name in names {
        let members: Vec<usize> = (0..x.len()).filter(|&i| subject[i] == name).collect();
        if members.len() < 2 {
            continue;
        }
        let mean = |v: &[f64]| members.iter().map(|&i| v[i]).sum::<f64>() / members.len() as f64;
        let (mx, my) = (mean(x), mean(y));
        for &i in &members {
            sxy += (x[i] - mx) * (y[i] - my);
            sxx += (x[i] - mx) * (x[i] - mx);
        }
        n += members.len();
        groups.push((members, mx, my));
    }
    let dof = n as f64 - groups.len() as f64 - 1.0;
    if dof < 1.0 || sxx == 0.0 {
        return Err(format!(
            "{} subjects with two or more trials ({n} trials) and x varying within them: too few for a within-subject slope",
            groups.len()
        ));
    }
    let slope = sxy / sxx;
    let sse: f64 = groups
        .iter()
        .flat_map(|(members, mx, my)| {
            members
                .iter()
                .map(move |&i| (y[i] - my - slope * (x[i] - mx)).powi(2))
        })
        .sum();
    let s = (sse / dof).sqrt();
    let slope_se = s / sxx.sqrt();
    Ok(Within {
        subjects: groups.len(),
        n,
        slope,
        slope_se,
        p: two_sided_p(slope / slope_se, dof),
        residual_sd: s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        // Sorted 1, 2, 4, 8, 16: h = 4 p, so q1 = x_1 = 2, the median x_2 = 4, q3 = 8.
        let s = spread(&[16.0, 1.0, 8.0, 2.0, 4.0]).unwrap();
        assert_eq!(
            (s.n, s.min, s.q1, s.median, s.q3, s.max),
            (5, 1.0, 2.0, 4.0, 8.0, 16.0)
        );
        // Four values: h = 0.75 for q1, so 1 + 0.75 (2 − 1); the median halfway 2–4.
        let s = spread(&[1.0, 2.0, 4.0, 8.0]).unwrap();
        assert!(
            (s.q1 - 1.75).abs() < 1e-15 && (s.median - 3.0).abs() < 1e-15,
            "{s:?}"
        );
        assert!((s.q3 - 5.0).abs() < 1e-15, "{s:?}"); // 4 + 0.25 (8 − 4)
        assert_eq!(spread(&[]), None);
        assert_eq!(spread(&[3.0]).unwrap().q3, 3.0);
    }

    #[test]
    fn three_points_give_the_hand_computed_line_and_the_cauchy_p_value() {
        // x 0, 1, 2 and y 1, 2, 4: S_xx = 2, S_xy = 3, so b = 1.5, a = 7/3 − 1.5 = 5/6;
        // residuals 1/6, −1/3, 1/6: SSE = 1/6, s² = 1/6 (one degree of freedom);
        // S_yy = 14/3, r² = 9 / (2 · 14/3) = 27/28.
        let l = regress(&[0.0, 1.0, 2.0], &[1.0, 2.0, 4.0]).unwrap();
        assert!((l.slope - 1.5).abs() < 1e-14, "{l:?}"); // measured 0
        assert!((l.intercept - 5.0 / 6.0).abs() < 1e-14, "{l:?}"); // measured 1.1e-16
        assert!((l.r2 - 27.0 / 28.0).abs() < 1e-14, "{l:?}"); // measured 1.1e-16
        let s = (1.0f64 / 6.0).sqrt();
        assert!((l.residual_sd - s).abs() < 1e-14);
        assert!((l.slope_se - s / 2f64.sqrt()).abs() < 1e-14);
        // SE(a) = s sqrt(1/3 + 1/2).
        assert!((l.intercept_se - s * (5.0f64 / 6.0).sqrt()).abs() < 1e-14);
        // One degree of freedom: Student's t is Cauchy, p = 1 − (2/π) atan|t|.
        let t = 1.5 / (s / 2f64.sqrt());
        let p = 1.0 - 2.0 / PI * t.atan();
        assert!((l.p - p).abs() < 1e-13, "{} against {p}", l.p); // measured 2.8e-17
    }

    #[test]
    fn the_p_value_of_two_degrees_of_freedom_is_the_closed_form() {
        // x 1…4, y 2, 1, 4, 3: S_xx = 5, S_xy = 3, S_yy = 5, so b = 0.6, a = 2.5 − 1.5.
        let l = regress(&[1.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0]).unwrap();
        assert!((l.slope - 0.6).abs() < 1e-14, "{l:?}");
        assert!((l.intercept - 1.0).abs() < 1e-14, "{l:?}");
        // Two degrees of freedom: P(|T| > t) = 1 − t / sqrt(t² + 2).
        let t = l.slope / l.slope_se;
        let p = 1.0 - t / (t * t + 2.0).sqrt();
        assert!((l.p - p).abs() < 1e-13, "{} against {p}", l.p); // measured 1.1e-16
                                                                 // r² = S_xy² / (S_xx S_yy) = 9 / 25.
        assert!((l.r2 - 0.36).abs() < 1e-14);
    }

    #[test]
    fn an_exact_line_has_no_residual_and_a_constant_x_none() {
        let x = [1.7, 1.8, 2.0, 2.3, 2.6];
        let y: Vec<f64> = x.iter().map(|f| 9000.0 * f + 4000.0).collect();
        let l = regress(&x, &y).unwrap();
        assert!(
            (l.slope - 9000.0).abs() < 1e-8 && (l.intercept - 4000.0).abs() < 1e-8,
            "{l:?}"
        );
        assert!(
            l.residual_sd < 1e-8 && l.p < 1e-12 && (l.r2 - 1.0).abs() < 1e-14,
            "{l:?}"
        );
        assert!(regress(&[2.0; 4], &[1.0, 2.0, 3.0, 4.0])
            .unwrap_err()
            .contains("constant"));
        assert!(regress(&[1.0, 2.0], &[1.0, 2.0]).unwrap_err().contains("3"));
    }

    #[test]
    fn the_within_subject_slope_is_the_paired_differences_slope() {
        // Two trials a subject: the fixed-effects slope is Σ Δx Δy / Σ Δx², with the
        // residuals Δy − b Δx over √2, on G − 1 degrees of freedom.
        let x = [1.7, 2.1, 1.9, 2.4, 1.6, 2.0, 1.8];
        let y = [20.0, 27.0, 31.0, 40.0, 15.0, 19.0, 60.0];
        let subject = ["a", "a", "b", "b", "c", "c", "alone"];
        let w = within_subject(&x, &y, &subject).unwrap();
        let pairs = [(0.4, 7.0), (0.5, 9.0), (0.4, 4.0)];
        let b = pairs.iter().map(|(dx, dy)| dx * dy).sum::<f64>()
            / pairs.iter().map(|(dx, _)| dx * dx).sum::<f64>();
        let sse: f64 = pairs.iter().map(|(dx, dy)| (dy - b * dx).powi(2) / 2.0).sum();
        let s = (sse / 2.0).sqrt();
        let se = s / (pairs.iter().map(|(dx, _)| dx * dx / 2.0).sum::<f64>()).sqrt();
        assert_eq!((w.subjects, w.n), (3, 6));
        assert!((w.slope - b).abs() < 1e-12, "{} against {b}", w.slope); // measured 1.8e-15
        assert!((w.slope_se - se).abs() < 1e-12, "{} against {se}", w.slope_se);
        let t = b / se;
        assert!((w.p - (1.0 - t / (t * t + 2.0).sqrt())).abs() < 1e-12, "{w:?}");
        // A level for each subject: the pooled slope sees the "alone" subject, this one
        // does not.
        assert!(within_subject(&x[..3], &y[..3], &subject[..3]).is_err());
    }
}
