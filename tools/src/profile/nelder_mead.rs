//! Nelder–Mead on the unit cube, restarted from its best: the polish of every refit, in
//! coordinates scaled to the parameters' bounds.

/// Nelder–Mead on the unit cube (points projected onto it), from `start`, with initial
/// steps `step`, restarted from its best until a restart gains less than `tolerance`:
/// the best point, its value and the evaluations used (at most `budget`, plus one).
pub(super) fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    start: &[f64],
    step: f64,
    budget: usize,
    tolerance: f64,
) -> (Vec<f64>, f64, usize) {
    let n = start.len();
    let clamp = |x: Vec<f64>| x.into_iter().map(|u| u.clamp(0.0, 1.0)).collect::<Vec<_>>();
    let mut best = clamp(start.to_vec());
    let mut best_value = f(&best);
    let mut used = 1;
    if n == 0 {
        return (best, best_value, used);
    }
    loop {
        let before = best_value;
        let mut simplex = vec![(best.clone(), best_value)];
        for i in 0..n {
            let mut x = best.clone();
            x[i] += if x[i] + step <= 1.0 { step } else { -step };
            let v = f(&x);
            simplex.push((x, v));
            used += 1;
        }
        let toward =
            |a: &[f64], b: &[f64], t: f64| clamp(a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect());
        while used < budget {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            let spread = simplex[n].1 - simplex[0].1;
            let size = simplex
                .iter()
                .flat_map(|(x, _)| x.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
                .fold(0.0, f64::max);
            if spread <= tolerance && size <= 1e-4 {
                break;
            }
            let centroid: Vec<f64> = (0..n)
                .map(|j| simplex[..n].iter().map(|(x, _)| x[j]).sum::<f64>() / n as f64)
                .collect();
            let worst = simplex[n].clone();
            let reflected = toward(&centroid, &worst.0, -1.0);
            let fr = f(&reflected);
            used += 1;
            if fr < simplex[0].1 {
                let expanded = toward(&centroid, &worst.0, -2.0);
                let fe = f(&expanded);
                used += 1;
                simplex[n] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
            } else if fr < simplex[n - 1].1 {
                simplex[n] = (reflected, fr);
            } else {
                let (contracted, limit) = if fr < worst.1 {
                    (toward(&centroid, &reflected, 0.5), fr)
                } else {
                    (toward(&centroid, &worst.0, 0.5), worst.1)
                };
                let fc = f(&contracted);
                used += 1;
                if fc < limit {
                    simplex[n] = (contracted, fc);
                } else {
                    let first = simplex[0].0.clone();
                    for vertex in simplex.iter_mut().skip(1) {
                        vertex.0 = toward(&first, &vertex.0, 0.5);
                        vertex.1 = f(&vertex.0);
                        used += 1;
                    }
                }
            }
        }
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[0].1 < best_value {
            (best, best_value) = simplex[0].clone();
        }
        if before - best_value < tolerance || used >= budget {
            return (best, best_value, used);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_minimum_inside_and_one_on_a_bound() {
        let bowl = |u: &[f64]| (u[0] - 0.3).powi(2) + 10.0 * (u[1] - 0.7).powi(2) + (u[2] - 1.4).powi(2);
        let (u, value, used) = nelder_mead(&bowl, &[0.9, 0.1, 0.5], 0.05, 2000, 1e-12);
        println!("{u:?} {value:e} {used}");
        // The third coordinate's minimum is outside the cube: the projected optimum is
        // at its bound, 1, where the value is 0.4² = 0.16.
        assert!((u[0] - 0.3).abs() < 1e-4 && (u[1] - 0.7).abs() < 1e-4, "{u:?}");
        assert!((u[2] - 1.0).abs() < 1e-6, "{u:?}");
        assert!((value - 0.16).abs() < 1e-7, "{value}");
        assert!(used <= 2001);
    }
}
