//! The Gaussian-process surrogate of the BO of design §6: a Matérn 5/2 kernel whose length
//! scales (one per dimension), signal and noise variances are fitted to the data by maximising
//! the marginal likelihood (Nelder–Mead in log space). It works on ≤ 70 points in ≤ 10
//! dimensions, where a dense Cholesky on nalgebra costs microseconds. Between refits of the
//! hyperparameters a new point extends the factor by one row ([`Gp::extended`]), `O(n²)`
//! instead of the fit's some 70 factorisations.

use nalgebra::{DMatrix, DVector};

use super::nelder_mead::nelder_mead;

/// A fitted Gaussian process on points in the unit cube.
pub struct Gp {
    x: Vec<Vec<f64>>,
    chol: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    alpha: DVector<f64>,
    inv_ls: Vec<f64>,
    sf2: f64,
    /// Noise variance (with the `1e-10` jitter): the kernel matrix's diagonal is `sf2 + sn2`.
    sn2: f64,
    y_mean: f64,
    pub(crate) y_std: f64,
}

/// log-hyperparameters: `[ln ℓ_1 … ln ℓ_d, ln σ_f², ln σ_n²]`.
pub type Theta = Vec<f64>;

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

/// The data standardised: mean, standard deviation (1 for constant data) and `(y − mean)/sd`.
fn standardised(y: &[f64]) -> (f64, f64, DVector<f64>) {
    let n = y.len() as f64;
    let y_mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / n;
    let y_std = if var > 1e-24 { var.sqrt() } else { 1.0 };
    let ys = DVector::from_iterator(y.len(), y.iter().map(|v| (v - y_mean) / y_std));
    (y_mean, y_std, ys)
}

fn scaled_distance(a: &[f64], b: &[f64], inv_ls: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(inv_ls)
        .map(|((x, y), l)| ((x - y) * l).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The noise variance on the kernel matrix's diagonal, with a jitter that keeps it definite.
fn jittered(sn2: f64) -> f64 {
    sn2 + 1e-10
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
        // Symmetric: each entry above the diagonal computed once and mirrored (the distance
        // is the same either way round, bit for bit), half the exponentials.
        let mut k = DMatrix::zeros(n, n);
        for j in 0..n {
            for i in 0..j {
                let v = sf2 * matern52(scaled_distance(&x[i], &x[j], &inv_ls));
                k[(i, j)] = v;
                k[(j, i)] = v;
            }
            k[(j, j)] = sf2 * matern52(0.0) + jittered(sn2);
        }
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
        let (_, _, ys) = standardised(y);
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
        // The factor is made with the fit's θ, else the default, else a very large nugget,
        // which always factors.
        let gp = Gp::with_theta(x, y, &theta)
            .or_else(|| Gp::with_theta(x, y, &default))
            .unwrap_or_else(|| {
                let mut t = default.clone();
                t[d + 1] = 0.1f64.ln();
                Gp::with_theta(x, y, &t).expect("a GP with a large nugget factors")
            });
        (gp, theta)
    }

    /// The GP of `(x, y)` with the hyperparameters `theta`, not fitted; `None` where its
    /// kernel matrix does not factor.
    fn with_theta(x: &[Vec<f64>], y: &[f64], theta: &Theta) -> Option<Gp> {
        let d = x[0].len();
        let (y_mean, y_std, ys) = standardised(y);
        let (_, chol, alpha) = Gp::nll(x, &ys, theta)?;
        Some(Gp {
            x: x.to_vec(),
            chol,
            alpha,
            inv_ls: theta[..d].iter().map(|l| (-l).exp()).collect(),
            sf2: theta[d].exp(),
            sn2: theta[d + 1].exp(),
            y_mean,
            y_std,
        })
    }

    /// The GP with the same hyperparameters and one point more: `x` (unit cube) joins the
    /// data, and `y` is every value, the new one last (the data is standardised anew). The
    /// factor gains one row, `l = L⁻¹k` and `√(k(x, x) − ‖l‖²)`, which is the row a full
    /// factorisation computes (the sums in another order, so equal to rounding). `None` when
    /// that diagonal is not positive: the point is too close to the data for this θ, and
    /// the caller fits afresh.
    pub fn extended(&self, x: &[f64], y: &[f64]) -> Option<Gp> {
        let n = self.x.len();
        debug_assert_eq!(y.len(), n + 1);
        let k = DVector::from_iterator(
            n + 1,
            self.x
                .iter()
                .map(|xi| self.sf2 * matern52(scaled_distance(xi, x, &self.inv_ls)))
                .chain(std::iter::once(self.sf2 * matern52(0.0) + jittered(self.sn2))),
        );
        let chol = self.chol.insert_column(n, k);
        let diagonal = chol.l_dirty()[(n, n)];
        if !(diagonal.is_finite() && diagonal > 0.0) {
            return None;
        }
        let (y_mean, y_std, ys) = standardised(y);
        let alpha = chol.solve(&ys);
        let mut data = self.x.clone();
        data.push(x.to_vec());
        Some(Gp {
            x: data,
            chol,
            alpha,
            inv_ls: self.inv_ls.clone(),
            sf2: self.sf2,
            sn2: self.sn2,
            y_mean,
            y_std,
        })
    }

    /// Posterior mean and standard deviation at `p` (unit cube), in the data's units.
    pub fn predict(&self, p: &[f64]) -> (f64, f64) {
        self.predict_with(p, &mut DVector::zeros(self.x.len()))
    }

    /// [`predict`](Self::predict) with `work` as its space for the kernel vector (resized
    /// to the data): the same arithmetic — `L⁻¹k` solved in place, as `solve_lower_triangular`
    /// does on its copy — without the two allocations per call, for the thousands of calls of
    /// each acquisition step.
    pub fn predict_with(&self, p: &[f64], work: &mut DVector<f64>) -> (f64, f64) {
        let n = self.x.len();
        if work.len() != n {
            *work = DVector::zeros(n);
        }
        let kernel = |k: &mut DVector<f64>| {
            for (v, xi) in k.iter_mut().zip(&self.x) {
                *v = self.sf2 * matern52(scaled_distance(xi, p, &self.inv_ls));
            }
        };
        kernel(work);
        let mu = work.dot(&self.alpha);
        // A failed solve (a zero on the factor's diagonal) leaves the kernel vector itself,
        // as before.
        if !self.chol.l_dirty().solve_lower_triangular_mut(work) {
            kernel(work);
        }
        let var = (self.sf2 - work.norm_squared()).max(1e-18);
        (self.y_mean + self.y_std * mu, self.y_std * var.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_joining_the_factor_gives_the_gp_fitted_with_it() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let x: Vec<Vec<f64>> = (0..14)
            .map(|_| (0..3).map(|_| rng.random_range(0.0..1.0)).collect())
            .collect();
        let y: Vec<f64> = x.iter().map(|p| (4.0 * p[0]).sin() + p[1] * p[2]).collect();
        let theta: Theta = vec![0.4f64.ln(), 0.2f64.ln(), 0.7f64.ln(), 0.3, 1e-5f64.ln()];
        let mut grown = Gp::with_theta(&x[..10], &y[..10], &theta).unwrap();
        for n in 10..14 {
            grown = grown.extended(&x[n], &y[..=n]).unwrap();
        }
        let whole = Gp::with_theta(&x, &y, &theta).unwrap();
        assert_eq!((grown.y_mean, grown.y_std), (whole.y_mean, whole.y_std));
        for _ in 0..50 {
            let p: Vec<f64> = (0..3).map(|_| rng.random_range(0.0..1.0)).collect();
            let ((m1, s1), (m2, s2)) = (grown.predict(&p), whole.predict(&p));
            assert!(
                (m1 - m2).abs() < 1e-9 && (s1 - s2).abs() < 1e-9,
                "{m1} {s1} vs {m2} {s2}"
            );
        }
        // At a data point the two agree on the (small) posterior spread too.
        let ((_, s1), (_, s2)) = (grown.predict(&x[12]), whole.predict(&x[12]));
        assert!(s1 < 0.05 * whole.y_std && (s1 - s2).abs() < 1e-9);
    }

    #[test]
    fn a_prediction_in_a_reused_work_space_is_the_allocating_one_bit_for_bit() {
        // One work space, too short at first, carried across GPs of 5 to 30 points: each
        // prediction equals the one computed with a fresh kernel vector and nalgebra's
        // allocating triangular solve.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut work = DVector::zeros(2);
        for n in [5, 30, 12] {
            let x: Vec<Vec<f64>> = (0..n)
                .map(|_| (0..4).map(|_| rng.random_range(0.0..1.0)).collect())
                .collect();
            let y: Vec<f64> = x
                .iter()
                .map(|p| (3.0 * p[0]).cos() + p[1] - p[2] * p[3])
                .collect();
            let (gp, _) = Gp::fit(&x, &y, None, 60);
            for _ in 0..40 {
                let p: Vec<f64> = (0..4).map(|_| rng.random_range(0.0..1.0)).collect();
                let k = DVector::from_iterator(
                    n,
                    gp.x.iter()
                        .map(|xi| gp.sf2 * matern52(scaled_distance(xi, &p, &gp.inv_ls))),
                );
                let v = gp.chol.l_dirty().solve_lower_triangular(&k).unwrap();
                let var = (gp.sf2 - v.norm_squared()).max(1e-18);
                let want = (gp.y_mean + gp.y_std * k.dot(&gp.alpha), gp.y_std * var.sqrt());
                assert_eq!(gp.predict_with(&p, &mut work), want);
                assert_eq!(gp.predict(&p), want);
            }
        }
    }

    #[test]
    fn gp_interpolates_and_is_uncertain_away_from_data() {
        // Data on the left half of the unit interval only.
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![0.5 * i as f64 / 7.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| (6.0 * p[0]).sin()).collect();
        let (gp, _) = Gp::fit(&x, &y, None, 80);
        let mut sd_at_data: f64 = 0.0;
        for (p, v) in x.iter().zip(&y) {
            let (mu, sd) = gp.predict(p);
            assert!((mu - v).abs() < 0.02 && sd < 0.05, "{mu} vs {v}, sd {sd}");
            sd_at_data = sd_at_data.max(sd);
        }
        // Between two data points the mean follows the function.
        let (mu, _) = gp.predict(&[0.25 / 7.0]);
        assert!((mu - (6.0 * 0.25f64 / 7.0).sin()).abs() < 0.05);
        // Far from every data point the posterior is uncertain: a standard deviation of the
        // order of the data's spread, and far above the one at the data.
        let (_, sd_far) = gp.predict(&[1.0]);
        assert!(sd_far > 0.25 * gp.y_std, "sd {sd_far} vs data std {}", gp.y_std);
        assert!(
            sd_far > 10.0 * sd_at_data,
            "sd {sd_far} vs {sd_at_data} at the data"
        );
    }
}
