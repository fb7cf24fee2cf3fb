//! Bayesian optimisation (design §6): the first probes (e.g. the BC point), seeded random
//! points, then expected-improvement steps on the GP surrogate within a box that domain
//! reduction moves and shrinks. Deterministic for a given seed.

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::acquisition::expected_improvement;
use super::domain_reduction::{DomainReduction, DomainReductionParams};
use super::gp::{Gp, Theta};
use super::nelder_mead::nelder_mead;
use crate::limit_box;

/// The default [`BoOptions::refit_every`]. A fit is some 70 factorisations of the kernel
/// matrix and was two thirds of the optimiser's time on the rabbit; docs/BENCHMARKS.md
/// ("GP refits") has what 1, 3 and 5 cost and give on `bench refine` and Table I's BO column.
pub const REFIT_EVERY: usize = 5;

/// While the GP holds fewer points than this its hyperparameters are refitted at every step
/// whatever [`BoOptions::refit_every`] says: with few points they move most from step to
/// step, and such fits are cheap. Refitting every fifth step from the start left BO 0.155
/// from Hartmann-3's minimum after 45 evaluations (mean of 5 seeds; at every step 0.0006);
/// with this, 0.0006 again (Branin: 0.0096 both).
pub const REFIT_EVERY_STEP_BELOW: usize = 20;

/// Options of [`maximize`].
#[derive(Clone, Copy, Debug)]
pub struct BoOptions {
    /// Seeded random points after the first probes.
    pub initial_random: usize,
    /// Acquisition-driven evaluations after those.
    pub iterations: usize,
    /// Exploration margin of expected improvement (in units of the standardised objective).
    pub xi: f64,
    /// Random points scored per acquisition step before local polishing.
    pub acquisition_samples: usize,
    /// `None` switches domain reduction off.
    pub domain_reduction: Option<DomainReductionParams>,
    /// The GP's hyperparameters are fitted by marginal likelihood at every this many
    /// acquisition steps (1: at every step), and at every step while the GP holds fewer than
    /// [`REFIT_EVERY_STEP_BELOW`] points; in between, each new point extends the last fit's
    /// factor with the same hyperparameters.
    pub refit_every: usize,
    pub seed: u64,
}

impl Default for BoOptions {
    fn default() -> Self {
        BoOptions {
            initial_random: 5,
            iterations: 60,
            xi: 0.01,
            acquisition_samples: 384,
            domain_reduction: Some(DomainReductionParams::default()),
            refit_every: REFIT_EVERY,
            seed: 0,
        }
    }
}

/// All evaluations of one optimisation, best first available as `best`.
#[derive(Clone, Debug)]
pub struct BoResult {
    pub best_x: Vec<f64>,
    pub best_y: f64,
    /// Every evaluation in order.
    pub history: Vec<(Vec<f64>, f64)>,
}

impl BoResult {
    fn push(&mut self, x: Vec<f64>, y: f64) {
        if self.history.is_empty() || y > self.best_y {
            self.best_x = x.clone();
            self.best_y = y;
        }
        self.history.push((x, y));
    }
}

/// Maximises `f` over `bounds`: the `first` probes (e.g. the BC point), then
/// `initial_random` seeded random points, then `iterations` EI steps on the GP surrogate.
/// Dimensions with `lo == hi` are held fixed. Deterministic for a given seed.
pub fn maximize(
    f: &mut dyn FnMut(&[f64]) -> f64,
    bounds: &[[f64; 2]],
    first: &[Vec<f64>],
    opts: &BoOptions,
) -> BoResult {
    let free: Vec<usize> = (0..bounds.len())
        .filter(|&k| bounds[k][1] > bounds[k][0])
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut result = BoResult {
        best_x: Vec::new(),
        best_y: f64::NEG_INFINITY,
        history: Vec::new(),
    };
    let clamp_full = |x: &[f64]| limit_box::clamp_into(bounds, x);
    for p in first {
        let x = clamp_full(p);
        let y = f(&x);
        result.push(x, y);
    }
    if free.is_empty() {
        if result.history.is_empty() {
            let x: Vec<f64> = bounds.iter().map(|b| b[0]).collect();
            let y = f(&x);
            result.push(x, y);
        }
        return result;
    }
    let sub: Vec<[f64; 2]> = free.iter().map(|&k| bounds[k]).collect();
    // Unit-cube coordinates of the free dimensions over the original box.
    let to_unit = |x: &[f64]| -> Vec<f64> {
        free.iter()
            .map(|&k| (x[k] - bounds[k][0]) / (bounds[k][1] - bounds[k][0]))
            .collect()
    };
    // Held (zero-width) dimensions keep the first probe's value, or the lower bound.
    let template: Vec<f64> = match first.first() {
        Some(p) => clamp_full(p),
        None => bounds.iter().map(|b| b[0]).collect(),
    };
    let from_sub = |s: &[f64]| -> Vec<f64> {
        let mut x = template.clone();
        for (i, &k) in free.iter().enumerate() {
            x[k] = s[i];
        }
        clamp_full(&x)
    };
    for _ in 0..opts.initial_random {
        // Every dimension of `sub` is free (lo < hi), so each draws one number.
        let s = limit_box::uniform_in(&sub, &mut rng);
        let x = from_sub(&s);
        let y = f(&x);
        result.push(x, y);
    }
    let mut domain = opts.domain_reduction.map(|p| DomainReduction::new(&sub, p));
    let mut theta: Option<Theta> = None;
    // The last step's GP: extended by the point that step evaluated until the next refit.
    let mut last: Option<Gp> = None;
    for step in 0..opts.iterations {
        let xs: Vec<Vec<f64>> = result.history.iter().map(|(x, _)| to_unit(x)).collect();
        let ys: Vec<f64> = result.history.iter().map(|(_, y)| *y).collect();
        let extended = match (&last, xs.last()) {
            (Some(g), Some(x))
                if xs.len() >= REFIT_EVERY_STEP_BELOW && step % opts.refit_every.max(1) != 0 =>
            {
                g.extended(x, &ys)
            }
            _ => None,
        };
        let gp = match extended {
            Some(g) => g,
            None => {
                let (g, t) = Gp::fit(&xs, &ys, theta.as_ref(), 40 + 10 * free.len());
                theta = Some(t);
                g
            }
        };
        let box_now: Vec<[f64; 2]> = domain
            .as_ref()
            .map(|d| d.bounds().to_vec())
            .unwrap_or(sub.clone());
        let unit_box: Vec<[f64; 2]> = box_now
            .iter()
            .zip(&sub)
            .map(|([lo, hi], [olo, ohi])| [(lo - olo) / (ohi - olo), (hi - olo) / (ohi - olo)])
            .collect();
        let best_y = result.best_y;
        let ei = |u: &[f64], work: &mut DVector<f64>| {
            let (mu, sd) = gp.predict_with(u, work);
            expected_improvement(mu, sd, best_y, opts.xi * gp.y_std)
        };
        let work = || DVector::zeros(xs.len());
        // Score random points in the current box (half of them near the incumbent), then
        // polish the three best with Nelder–Mead.
        // The points are drawn in sequence (the seed fixes them), scored and polished in
        // parallel: the same scores and polished points at any thread count.
        let incumbent = to_unit(&result.best_x);
        let samples: Vec<Vec<f64>> = (0..opts.acquisition_samples)
            .map(|i| {
                unit_box
                    .iter()
                    .enumerate()
                    .map(|(k, [lo, hi])| {
                        if i % 2 == 0 {
                            rng.random_range(*lo..=*hi)
                        } else {
                            let w = 0.15 * (hi - lo);
                            (incumbent[k] + rng.random_range(-w..=w)).clamp(*lo, *hi)
                        }
                    })
                    .collect()
            })
            .collect();
        let mut scored: Vec<(f64, Vec<f64>)> = samples
            .into_par_iter()
            .map_init(work, |w, u| (ei(&u, w), u))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best_u = scored[0].1.clone();
        let mut best_ei = scored[0].0;
        let polished: Vec<(Vec<f64>, f64)> = scored[..scored.len().min(3)]
            .par_iter()
            .map(|(_, u)| {
                let w = std::cell::RefCell::new(work());
                nelder_mead(
                    &|p: &[f64]| -ei(p, &mut w.borrow_mut()),
                    u,
                    &unit_box,
                    30 + 10 * free.len(),
                )
            })
            .collect();
        for (x, v) in polished {
            if -v > best_ei {
                best_ei = -v;
                best_u = x;
            }
        }
        // Never re-evaluate a known point (a flat EI): take a random one instead.
        if xs
            .iter()
            .any(|p| p.iter().zip(&best_u).all(|(a, b)| (a - b).abs() < 1e-9))
        {
            best_u = unit_box
                .iter()
                .map(|[lo, hi]| rng.random_range(*lo..=*hi))
                .collect();
        }
        let s: Vec<f64> = best_u
            .iter()
            .zip(&sub)
            .map(|(u, [lo, hi])| lo + u * (hi - lo))
            .collect();
        let s = match &domain {
            Some(d) => d.clamp(&s),
            None => s,
        };
        let x = from_sub(&s);
        let y = f(&x);
        result.push(x, y);
        if let Some(d) = domain.as_mut() {
            let b: Vec<f64> = free.iter().map(|&k| result.best_x[k]).collect();
            d.update(&b);
        }
        last = Some(gp);
    }
    result
}

/// Seeded uniform random search with `n` evaluations (the baseline BO must beat).
pub fn random_search(f: &mut dyn FnMut(&[f64]) -> f64, bounds: &[[f64; 2]], n: usize, seed: u64) -> BoResult {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut result = BoResult {
        best_x: Vec::new(),
        best_y: f64::NEG_INFINITY,
        history: Vec::new(),
    };
    for _ in 0..n {
        let x = limit_box::uniform_in(bounds, &mut rng);
        let y = f(&x);
        result.push(x, y);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn branin(x: &[f64]) -> f64 {
        let (a, b, c) = (
            1.0,
            5.1 / (4.0 * std::f64::consts::PI.powi(2)),
            5.0 / std::f64::consts::PI,
        );
        let (r, s, t) = (6.0, 10.0, 1.0 / (8.0 * std::f64::consts::PI));
        a * (x[1] - b * x[0] * x[0] + c * x[0] - r).powi(2) + s * (1.0 - t) * x[0].cos() + s
    }

    fn hartmann3(x: &[f64]) -> f64 {
        let alpha = [1.0, 1.2, 3.0, 3.2];
        let a = [
            [3.0, 10.0, 30.0],
            [0.1, 10.0, 35.0],
            [3.0, 10.0, 30.0],
            [0.1, 10.0, 35.0],
        ];
        let p = [
            [0.3689, 0.1170, 0.2673],
            [0.4699, 0.4387, 0.7470],
            [0.1091, 0.8732, 0.5547],
            [0.0381, 0.5743, 0.8828],
        ];
        -(0..4)
            .map(|i| alpha[i] * (-(0..3).map(|j| a[i][j] * (x[j] - p[i][j]).powi(2)).sum::<f64>()).exp())
            .sum::<f64>()
    }

    const BRANIN_MIN: f64 = 0.397887;
    const HARTMANN3_MIN: f64 = -3.86278;

    /// BO (1 random start + 4 seeded random + iterations) against random search with the same
    /// number of evaluations, over 5 seeds: BO's mean gap to the optimum is within the
    /// tolerance and smaller than random search's.
    fn compare(f: fn(&[f64]) -> f64, bounds: &[[f64; 2]], optimum: f64, iterations: usize, tol: f64) {
        let mut bo_gap = 0.0;
        let mut rs_gap = 0.0;
        let seeds = 5;
        for seed in 0..seeds {
            let opts = BoOptions {
                iterations,
                seed,
                ..BoOptions::default()
            };
            let mut neg = |x: &[f64]| -f(x);
            let r = maximize(&mut neg, bounds, &[], &opts);
            assert_eq!(r.history.len(), opts.initial_random + iterations);
            for (x, _) in &r.history {
                assert!(
                    x.iter().zip(bounds).all(|(v, [lo, hi])| v >= lo && v <= hi),
                    "proposal outside the bounds"
                );
            }
            bo_gap += -r.best_y - optimum;
            let rs = random_search(&mut neg, bounds, r.history.len(), 100 + seed);
            rs_gap += -rs.best_y - optimum;
        }
        bo_gap /= seeds as f64;
        rs_gap /= seeds as f64;
        assert!(bo_gap < tol, "BO's mean gap {bo_gap} exceeds {tol}");
        assert!(bo_gap < rs_gap, "BO {bo_gap} should beat random search {rs_gap}");
    }

    #[test]
    fn bo_finds_branin() {
        // 45 evaluations, mean gap to the optimum 0.397887 below 0.05.
        compare(branin, &[[-5.0, 10.0], [0.0, 15.0]], BRANIN_MIN, 40, 0.05);
    }

    #[test]
    fn bo_finds_hartmann3() {
        // 45 evaluations, mean gap to the optimum −3.86278 below 0.05.
        compare(hartmann3, &[[0.0, 1.0]; 3], HARTMANN3_MIN, 40, 0.05);
    }

    #[test]
    fn same_result_for_the_same_seed() {
        let opts = BoOptions {
            iterations: 10,
            seed: 4,
            ..BoOptions::default()
        };
        let mut f = |x: &[f64]| -branin(x);
        let a = maximize(&mut f, &[[-5.0, 10.0], [0.0, 15.0]], &[vec![0.0, 0.0]], &opts);
        let b = maximize(&mut f, &[[-5.0, 10.0], [0.0, 15.0]], &[vec![0.0, 0.0]], &opts);
        assert_eq!(a.history, b.history);
        assert_eq!(a.history[0].0, vec![0.0, 0.0], "the first probe comes first");
    }
}
