//! Bayesian optimisation for the refinement stage (DESIGN.md §6): a Gaussian-process
//! surrogate with a Matérn 5/2 kernel whose length scales (one per dimension), signal and
//! noise variances are fitted to the data by maximising the marginal likelihood; expected
//! improvement as the acquisition; and sequential domain reduction (Stander & Craig 2002)
//! that shrinks the search box toward the best point.
//!
//! Why our own and not a crate: egobox-ego reached the optimum well but spent ~3 s of
//! optimiser overhead per 60-iteration run (measured for the refinement issue), and with
//! dozens of unfeasible poses per part that would dominate the planner's time; `friedrich`
//! has no acquisition or domain reduction and fixed kernels. This GP works on ≤ 70 points in
//! ≤ 10 dimensions, where a dense Cholesky on nalgebra costs microseconds.
//!
//! The domain reduction is written to keep its invariants — the paper's library broke them:
//! every bound stays inside the original box, lower < upper in every dimension, no window
//! narrower than a minimum share of the original width, and every proposal is clamped into
//! the current box.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Parameters of sequential domain reduction.
#[derive(Clone, Copy, Debug)]
pub struct DomainReductionParams {
    /// Shrink factor when the best point oscillates.
    pub gamma_osc: f64,
    /// Shrink factor when it pans in one direction.
    pub gamma_pan: f64,
    /// Zoom factor when the best point does not move.
    pub eta: f64,
    /// Smallest window, as a share of the original width of each dimension.
    pub min_window: f64,
}

impl Default for DomainReductionParams {
    fn default() -> Self {
        DomainReductionParams {
            gamma_osc: 0.7,
            gamma_pan: 1.0,
            eta: 0.9,
            min_window: 0.05,
        }
    }
}

/// The shrinking search box of sequential domain reduction.
#[derive(Clone, Debug)]
pub struct DomainReduction {
    original: Vec<[f64; 2]>,
    bounds: Vec<[f64; 2]>,
    params: DomainReductionParams,
    previous_best: Option<Vec<f64>>,
    previous_d: Vec<f64>,
}

impl DomainReduction {
    /// Starts from the original box (each `lo < hi`).
    pub fn new(original: &[[f64; 2]], params: DomainReductionParams) -> Self {
        assert!(
            original.iter().all(|[lo, hi]| lo < hi),
            "every dimension needs lo < hi"
        );
        assert!(params.min_window > 0.0 && params.min_window <= 1.0);
        DomainReduction {
            original: original.to_vec(),
            bounds: original.to_vec(),
            params,
            previous_best: None,
            previous_d: vec![0.0; original.len()],
        }
    }

    pub fn bounds(&self) -> &[[f64; 2]] {
        &self.bounds
    }

    pub fn original(&self) -> &[[f64; 2]] {
        &self.original
    }

    /// Clamps a point into the current box.
    pub fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.bounds)
            .map(|(v, [lo, hi])| v.clamp(*lo, *hi))
            .collect()
    }

    /// Moves and shrinks the box around the best point so far.
    pub fn update(&mut self, best: &[f64]) {
        let p = self.params;
        let Some(prev) = self.previous_best.replace(best.to_vec()) else {
            return;
        };
        for k in 0..self.bounds.len() {
            let [lo, hi] = self.bounds[k];
            let r = hi - lo;
            let [olo, ohi] = self.original[k];
            let full = ohi - olo;
            // Normalised move of the best point (in [−2, 2] when it stays in the box).
            let d = (2.0 * (best[k] - prev[k]) / r).clamp(-1.0, 1.0);
            let c = d * self.previous_d[k];
            self.previous_d[k] = d;
            let c_hat = c.abs().sqrt() * c.signum();
            let gamma = 0.5 * (p.gamma_pan * (1.0 + c_hat) + p.gamma_osc * (1.0 - c_hat));
            let rate = p.eta + d.abs() * (gamma - p.eta);
            let width = (rate * r).clamp(p.min_window * full, full);
            // Centre on the best point, then slide the window back inside the original box.
            let centre = best[k].clamp(olo, ohi);
            let new_lo = (centre - 0.5 * width).clamp(olo, ohi - width);
            let new_hi = (new_lo + width).min(ohi);
            self.bounds[k] = [new_lo, new_hi];
        }
    }
}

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

/// Standard normal CDF and PDF.
fn norm_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}
fn norm_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Expected improvement over `best` of a Gaussian prediction (maximisation).
pub fn expected_improvement(mu: f64, sigma: f64, best: f64, xi: f64) -> f64 {
    if sigma <= 1e-12 {
        return (mu - best - xi).max(0.0);
    }
    let z = (mu - best - xi) / sigma;
    (mu - best - xi) * norm_cdf(z) + sigma * norm_pdf(z)
}

/// A fitted Gaussian process on points in the unit cube.
pub struct Gp {
    x: Vec<Vec<f64>>,
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    alpha: DVector<f64>,
    inv_ls: Vec<f64>,
    sf2: f64,
    y_mean: f64,
    y_std: f64,
}

/// log-hyperparameters: `[ln ℓ_1 … ln ℓ_d, ln σ_f², ln σ_n²]`.
type Theta = Vec<f64>;

fn theta_bounds(d: usize) -> Vec<[f64; 2]> {
    let mut b = vec![[0.01f64.ln(), 5f64.ln()]; d];
    b.push([0.05f64.ln(), 20f64.ln()]);
    b.push([1e-8f64.ln(), 0.1f64.ln()]);
    b
}

fn matern52(r: f64) -> f64 {
    let s = 5f64.sqrt() * r;
    (1.0 + s + s * s / 3.0) * (-s).exp()
}

fn scaled_distance(a: &[f64], b: &[f64], inv_ls: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(inv_ls)
        .map(|((x, y), l)| ((x - y) * l).powi(2))
        .sum::<f64>()
        .sqrt()
}

impl Gp {
    /// Negative log marginal likelihood of standardised `y` under `theta`, with the factors.
    fn nll(
        x: &[Vec<f64>],
        y: &DVector<f64>,
        theta: &Theta,
    ) -> Option<(f64, nalgebra::Cholesky<f64, nalgebra::Dyn>, DVector<f64>)> {
        let d = x[0].len();
        let inv_ls: Vec<f64> = theta[..d].iter().map(|l| (-l).exp()).collect();
        let sf2 = theta[d].exp();
        let sn2 = theta[d + 1].exp();
        let n = x.len();
        let k = DMatrix::from_fn(n, n, |i, j| {
            sf2 * matern52(scaled_distance(&x[i], &x[j], &inv_ls)) + if i == j { sn2 + 1e-10 } else { 0.0 }
        });
        let chol = k.cholesky()?;
        let alpha = chol.solve(y);
        let logdet: f64 = chol.l_dirty().diagonal().iter().map(|v| v.ln()).sum::<f64>() * 2.0;
        let v = 0.5 * y.dot(&alpha) + 0.5 * logdet + 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        v.is_finite().then_some((v, chol, alpha))
    }

    /// Fits the GP to `(x, y)` (x in the unit cube), hyperparameters by maximum marginal
    /// likelihood (Nelder–Mead in log space from `start`). Returns the GP and its θ.
    pub fn fit(x: &[Vec<f64>], y: &[f64], start: Option<&Theta>, effort: usize) -> (Gp, Theta) {
        let d = x[0].len();
        let n = y.len() as f64;
        let y_mean = y.iter().sum::<f64>() / n;
        let var = y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / n;
        let y_std = if var > 1e-24 { var.sqrt() } else { 1.0 };
        let ys = DVector::from_iterator(y.len(), y.iter().map(|v| (v - y_mean) / y_std));
        let bounds = theta_bounds(d);
        let default: Theta = {
            let mut t = vec![0.3f64.ln(); d];
            t.push(0.0);
            t.push(1e-4f64.ln());
            t
        };
        let start = start.cloned().unwrap_or(default.clone());
        let f = |t: &[f64]| Gp::nll(x, &ys, &t.to_vec()).map(|r| r.0).unwrap_or(1e300);
        let (theta, _) = nelder_mead(&f, &start, &bounds, effort);
        let (_, chol, alpha) = Gp::nll(x, &ys, &theta)
            .or_else(|| Gp::nll(x, &ys, &default))
            .unwrap_or_else(|| {
                // A very large nugget always factors.
                let mut t = default.clone();
                t[d + 1] = 0.1f64.ln();
                Gp::nll(x, &ys, &t).expect("a GP with a large nugget factors")
            });
        let inv_ls = theta[..d].iter().map(|l| (-l).exp()).collect();
        (
            Gp {
                x: x.to_vec(),
                chol,
                alpha,
                inv_ls,
                sf2: theta[d].exp(),
                y_mean,
                y_std,
            },
            theta,
        )
    }

    /// Posterior mean and standard deviation at `p` (unit cube), in the data's units.
    pub fn predict(&self, p: &[f64]) -> (f64, f64) {
        let k = DVector::from_iterator(
            self.x.len(),
            self.x
                .iter()
                .map(|xi| self.sf2 * matern52(scaled_distance(xi, p, &self.inv_ls))),
        );
        let mu = k.dot(&self.alpha);
        let v = self
            .chol
            .l_dirty()
            .solve_lower_triangular(&k)
            .unwrap_or_else(|| k.clone());
        let var = (self.sf2 - v.norm_squared()).max(1e-18);
        (self.y_mean + self.y_std * mu, self.y_std * var.sqrt())
    }
}

/// Bounded Nelder–Mead minimisation (points clamped into `bounds`), at most `max_evals`
/// evaluations. Deterministic.
pub fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    start: &[f64],
    bounds: &[[f64; 2]],
    max_evals: usize,
) -> (Vec<f64>, f64) {
    let n = start.len();
    let clamp = |x: &mut Vec<f64>| {
        for (v, [lo, hi]) in x.iter_mut().zip(bounds) {
            *v = v.clamp(*lo, *hi);
        }
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let mut x0 = start.to_vec();
    clamp(&mut x0);
    let mut evals = 0;
    let eval = |x: &Vec<f64>, evals: &mut usize| {
        *evals += 1;
        f(x)
    };
    let f0 = eval(&x0, &mut evals);
    simplex.push((x0.clone(), f0));
    for k in 0..n {
        let mut x = x0.clone();
        let step = 0.1 * (bounds[k][1] - bounds[k][0]);
        x[k] = if x[k] + step <= bounds[k][1] {
            x[k] + step
        } else {
            x[k] - step
        };
        let fx = eval(&x, &mut evals);
        simplex.push((x, fx));
    }
    while evals < max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|s| s.0[k]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| {
            let mut x: Vec<f64> = centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect();
            clamp(&mut x);
            x
        };
        let xr = along(1.0);
        let fr = eval(&xr, &mut evals);
        if fr < simplex[0].1 {
            let xe = along(2.0);
            let fe = eval(&xe, &mut evals);
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let xc = along(if fr < worst.1 { 0.5 } else { -0.5 });
            let fc = eval(&xc, &mut evals);
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                let best = simplex[0].0.clone();
                for s in simplex.iter_mut().skip(1) {
                    let mut x: Vec<f64> = best.iter().zip(&s.0).map(|(b, v)| b + 0.5 * (v - b)).collect();
                    clamp(&mut x);
                    s.1 = eval(&x, &mut evals);
                    s.0 = x;
                }
            }
        }
        let spread = simplex.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max)
            - simplex.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        if spread.abs() < 1e-12 {
            break;
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex.swap_remove(0)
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
    let clamp_full = |x: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(bounds)
            .map(|(v, [lo, hi])| v.clamp(*lo, *hi))
            .collect()
    };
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
        let s: Vec<f64> = sub.iter().map(|[lo, hi]| rng.random_range(*lo..*hi)).collect();
        let x = from_sub(&s);
        let y = f(&x);
        result.push(x, y);
    }
    let mut domain = opts.domain_reduction.map(|p| DomainReduction::new(&sub, p));
    let mut theta: Option<Theta> = None;
    for _ in 0..opts.iterations {
        let xs: Vec<Vec<f64>> = result.history.iter().map(|(x, _)| to_unit(x)).collect();
        let ys: Vec<f64> = result.history.iter().map(|(_, y)| *y).collect();
        let (gp, t) = Gp::fit(&xs, &ys, theta.as_ref(), 40 + 10 * free.len());
        theta = Some(t);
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
        let ei = |u: &[f64]| {
            let (mu, sd) = gp.predict(u);
            expected_improvement(mu, sd, best_y, opts.xi * gp.y_std)
        };
        // Score random points in the current box (half of them near the incumbent), then
        // polish the three best with Nelder–Mead.
        let incumbent = to_unit(&result.best_x);
        let mut scored: Vec<(f64, Vec<f64>)> = (0..opts.acquisition_samples)
            .map(|i| {
                let u: Vec<f64> = unit_box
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
                    .collect();
                (ei(&u), u)
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best_u = scored[0].1.clone();
        let mut best_ei = scored[0].0;
        for (_, u) in scored.iter().take(3) {
            let (x, v) = nelder_mead(&|p: &[f64]| -ei(p), u, &unit_box, 30 + 10 * free.len());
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
        let x: Vec<f64> = bounds
            .iter()
            .map(|[lo, hi]| if hi > lo { rng.random_range(*lo..*hi) } else { *lo })
            .collect();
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
    fn domain_reduction_keeps_its_invariants() {
        let original = [[-1.0, 2.0], [0.0, 0.5], [-3.0, 3.0], [10.0, 10.001]];
        let params = DomainReductionParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for trial in 0..200 {
            let mut dr = DomainReduction::new(&original, params);
            let mut best: Vec<f64> = original
                .iter()
                .map(|[lo, hi]| rng.random_range(*lo..*hi))
                .collect();
            for _ in 0..80 {
                // Best points anywhere, even outside the box or on its edges.
                for (k, b) in best.iter_mut().enumerate() {
                    let [lo, hi] = original[k];
                    *b = match rng.random_range(0..6) {
                        0 => lo,
                        1 => hi,
                        2 => lo - (hi - lo),
                        3 => *b,
                        _ => rng.random_range(lo..hi),
                    };
                }
                dr.update(&best);
                for (k, [lo, hi]) in dr.bounds().iter().enumerate() {
                    let [olo, ohi] = original[k];
                    assert!(lo < hi, "trial {trial}: inverted bounds {lo} {hi}");
                    assert!(*lo >= olo && *hi <= ohi, "trial {trial}: bounds leave the limits");
                    // Rounding of bounds near 10.0 costs a few ulps of their magnitude.
                    let ulps = 8.0 * f64::EPSILON * olo.abs().max(ohi.abs());
                    assert!(
                        hi - lo >= params.min_window * (ohi - olo) - ulps,
                        "trial {trial}: window {} below the minimum {} in dim {k}",
                        hi - lo,
                        params.min_window * (ohi - olo)
                    );
                }
                let p = dr.clamp(&[5.0, -5.0, 0.0, 0.0]);
                assert!(p.iter().zip(dr.bounds()).all(|(v, [lo, hi])| v >= lo && v <= hi));
            }
        }
    }

    #[test]
    fn gp_interpolates_and_is_uncertain_away_from_data() {
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![i as f64 / 7.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| (6.0 * p[0]).sin()).collect();
        let (gp, _) = Gp::fit(&x, &y, None, 80);
        for (p, v) in x.iter().zip(&y) {
            let (mu, sd) = gp.predict(p);
            assert!((mu - v).abs() < 0.02 && sd < 0.05, "{mu} vs {v}, sd {sd}");
        }
        let (mu, _) = gp.predict(&[0.5 / 7.0]);
        assert!((mu - (6.0 * 0.5f64 / 7.0).sin()).abs() < 0.05);
        assert!(expected_improvement(1.0, 0.0, 0.5, 0.0) == 0.5);
        assert!(expected_improvement(0.0, 1.0, 0.0, 0.0) > 0.39);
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
