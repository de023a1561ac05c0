//! The source paper's genetic algorithm, in `metaheuristics-nature`'s framework (its
//! seeded random numbers, its bounds, its best-keeping), written out because the
//! crate's own real-coded GA differs from it where it matters here:
//! - the crate's RGA makes three children per pair and keeps the better two, so a
//!   generation of 100 scores about 143 candidates (7 250 a fit, not the paper's 5 000);
//! - it scores those three in parallel three at a time, which leaves one of two cores
//!   idle a quarter of the time (measured: 76 % use of the second core).
//!
//! This GA is the classic one of MATLAB's `ga`, which the paper's "population 100,
//! mutation rate 0.01, 50 generations" describe:
//! - **elitism**: the best [`PaperGa::elite`] individuals pass unchanged;
//! - **selection**: binary tournaments pick each parent;
//! - **crossover** (probability [`PaperGa::crossover`]): each gene of a child is a
//!   random convex combination a p1 + (1 − a) p2 of its parents' (its sibling gets
//!   (1 − a) p1 + a p2);
//! - **mutation**: each gene with probability `mutation` is drawn anew, uniformly within
//!   its bounds (MATLAB's `mutationuniform` at rate 0.01);
//! - the new generation is scored all at once, in parallel (rayon); an individual that
//!   neither crossover nor mutation changed keeps its score (the fitness is
//!   deterministic), so a fit scores at most 100 + 50 × 98 candidates.
//!
//! The random numbers are drawn in one sequence before the scoring, so the result does
//! not depend on how the scoring is shared among threads.

use metaheuristics_nature::random::Rng;
use metaheuristics_nature::{AlgCfg, Algorithm, Ctx, Fitness, ObjFunc};
use rayon::prelude::*;

/// The paper's GA settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperGa {
    /// Probability that a gene is drawn anew.
    pub mutation: f64,
    /// Probability that a pair of parents is crossed (else copied).
    pub crossover: f64,
    /// Individuals kept unchanged from one generation to the next.
    pub elite: usize,
}

impl Default for PaperGa {
    /// MATLAB's `ga` defaults (crossover fraction 0.8, two elite), the paper's mutation
    /// rate.
    fn default() -> Self {
        Self {
            mutation: 0.01,
            crossover: 0.8,
            elite: 2,
        }
    }
}

impl AlgCfg for PaperGa {
    type Algorithm<F: ObjFunc> = PaperGa;
    fn algorithm<F: ObjFunc>(self) -> Self::Algorithm<F> {
        self
    }
    fn pop_num() -> usize {
        100
    }
}

impl<F: ObjFunc> Algorithm<F> for PaperGa {
    fn generation(&mut self, ctx: &mut Ctx<F>, rng: &mut Rng) {
        let n = ctx.pop_num();
        let mut order: Vec<usize> = (0..n).collect();
        // A stable sort: ties (equal scores) keep the population's order.
        order.sort_by(|&a, &b| {
            let (x, y) = (ctx.pool_y[a].eval(), ctx.pool_y[b].eval());
            x.partial_cmp(&y).unwrap_or(std::cmp::Ordering::Equal)
        });
        let elite = self.elite.min(n);
        let tournament = |rng: &mut Rng| {
            let [a, b] = rng.array(0..n);
            if !ctx.pool_y[b].is_dominated(&ctx.pool_y[a]) {
                a
            } else {
                b
            }
        };
        // Children: (genes, the parent they copy if unchanged).
        let mut children: Vec<(Vec<f64>, Option<usize>)> = Vec::with_capacity(n);
        for &i in &order[..elite] {
            children.push((ctx.pool[i].clone(), Some(i)));
        }
        while children.len() < n {
            let (p1, p2) = (tournament(rng), tournament(rng));
            let crossed = rng.maybe(self.crossover);
            let (mut c1, mut c2) = (ctx.pool[p1].clone(), ctx.pool[p2].clone());
            if crossed {
                for g in 0..c1.len() {
                    let a = rng.rand();
                    let (x, y) = (ctx.pool[p1][g], ctx.pool[p2][g]);
                    c1[g] = a * x + (1.0 - a) * y;
                    c2[g] = (1.0 - a) * x + a * y;
                }
            }
            for (child, parent) in [(c1, p1), (c2, p2)] {
                if children.len() == n {
                    break;
                }
                let mut child = child;
                let mut mutated = false;
                for (g, &[lo, hi]) in ctx.func.bound().iter().enumerate() {
                    if rng.maybe(self.mutation) {
                        child[g] = rng.range(lo..=hi);
                        mutated = true;
                    }
                }
                let unchanged = (!crossed && !mutated).then_some(parent);
                children.push((child, unchanged));
            }
        }
        let scores: Vec<F::Ys> = children
            .par_iter()
            .map(|(xs, unchanged)| match unchanged {
                Some(i) => ctx.pool_y[*i].clone(),
                None => ctx.func.fitness(xs),
            })
            .collect();
        for (i, ((xs, _), ys)) in children.into_iter().zip(scores).enumerate() {
            ctx.set_from(i, xs, ys);
        }
        ctx.find_best();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use metaheuristics_nature::{Bounded, Solver};
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A shifted sphere in three dimensions, minimum 0 at (1, −2, 0.5), counting its
    /// evaluations.
    struct Sphere(AtomicUsize);

    impl Bounded for Sphere {
        fn bound(&self) -> &[[f64; 2]] {
            &[[-5.0, 5.0]; 3]
        }
    }

    impl ObjFunc for Sphere {
        type Ys = f64;
        fn fitness(&self, x: &[f64]) -> f64 {
            self.0.fetch_add(1, Ordering::Relaxed);
            (x[0] - 1.0).powi(2) + (x[1] + 2.0).powi(2) + (x[2] - 0.5).powi(2)
        }
    }

    fn solve(seed: u64) -> (Vec<f64>, f64, usize) {
        let s = Solver::build(PaperGa::default(), Sphere(AtomicUsize::new(0)))
            .pop_num(100)
            .seed(seed)
            .task(|ctx| ctx.gen >= 50)
            .solve();
        let count = s.func().0.load(Ordering::Relaxed);
        (s.as_best_xs().to_vec(), *s.as_best_fit(), count)
    }

    #[test]
    fn finds_a_minimum_reproducibly_scoring_only_what_changed() {
        let (x, f, count) = solve(7);
        println!("best {x:?} fitness {f:e}, {count} evaluations");
        // Measured: fitness 1.0e-4 at (0.990, −2.0005, 0.497) with 4 069 evaluations.
        assert!(f < 1e-3, "{f}");
        assert!((x[0] - 1.0).abs() < 0.05 && (x[1] + 2.0).abs() < 0.05 && (x[2] - 0.5).abs() < 0.05);
        // The first population, then at most the 98 non-elite children of 50 generations.
        assert!(count <= 100 + 50 * 98, "{count}");
        assert!(
            count > 100 + 50 * 70,
            "{count}: crossover at 0.8 changes most children"
        );
        // The same seed gives the same search, however rayon shares the scoring.
        let (again, g, _) = solve(7);
        assert_eq!((x.clone(), f), (again, g));
        let (other, _, _) = solve(8);
        assert_ne!(x, other);
    }
}
