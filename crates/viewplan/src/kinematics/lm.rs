//! Projected Levenberg–Marquardt least squares, the solver of the inspection IK.

use nalgebra::{DMatrix, DVector};

use crate::limit_box;

/// Options of the Levenberg–Marquardt fit.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Stop when the cost falls below this.
    pub cost_tolerance: f64,
    /// Stop when a step changes no variable by more than this.
    pub step_tolerance: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 200,
            cost_tolerance: 1e-20,
            step_tolerance: 1e-13,
        }
    }
}

/// Minimises `½‖r(q)‖²` by Levenberg–Marquardt from `start`, with a forward-difference
/// Jacobian; where `bounds` is given, each step is projected onto the box (projected LM), so
/// every iterate stays inside it. Deterministic. Returns `(q, cost)`.
///
/// Written here rather than taken from the `levenberg-marquardt` crate because the bounded
/// variant (projection after every step) is what the feasibility check needs, and the crate
/// has no bounds; the cost is a handful of residuals over ≤ 10 variables.
pub fn levenberg_marquardt(
    residuals: &dyn Fn(&[f64]) -> DVector<f64>,
    start: &[f64],
    bounds: Option<&[[f64; 2]]>,
    options: &LmOptions,
) -> (Vec<f64>, f64) {
    let n = start.len();
    let project = |q: &mut [f64]| {
        if let Some(b) = bounds {
            limit_box::clamp_in_place(b, q);
        }
    };
    let mut q = start.to_vec();
    project(&mut q);
    let mut r = residuals(&q);
    let mut cost = 0.5 * r.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..options.max_iterations {
        if cost < options.cost_tolerance {
            break;
        }
        // Forward-difference Jacobian; the step goes inward at an upper bound so the probe
        // stays inside the box.
        let mut jac = DMatrix::zeros(r.len(), n);
        for k in 0..n {
            let h = 1e-7 * (1.0 + q[k].abs());
            let mut qk = q.clone();
            let at_upper = bounds.is_some_and(|b| qk[k] + h > b[k][1]);
            let step = if at_upper { -h } else { h };
            qk[k] += step;
            let rk = residuals(&qk);
            jac.set_column(k, &((rk - &r) / step));
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[(k, k)] += lambda * (jtj[(k, k)] + 1e-12);
            }
            let Some(delta) = a.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let mut cand: Vec<f64> = q.iter().zip(delta.iter()).map(|(a, b)| a + b).collect();
            project(&mut cand);
            let rc = residuals(&cand);
            let cc = 0.5 * rc.norm_squared();
            if cc < cost {
                let moved = cand
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                q = cand;
                r = rc;
                cost = cc;
                lambda = (lambda * 0.3).max(1e-12);
                improved = moved > options.step_tolerance;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (q, cost)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lm_solves_a_bounded_quadratic() {
        // r(q) = q − (2, −3): unbounded optimum at (2, −3); in [0,1]² the projection (1, 0).
        let res = |q: &[f64]| DVector::from_vec(vec![q[0] - 2.0, q[1] + 3.0]);
        let (q, c) = levenberg_marquardt(&res, &[0.5, 0.5], None, &LmOptions::default());
        assert!((q[0] - 2.0).abs() < 1e-8 && (q[1] + 3.0).abs() < 1e-8 && c < 1e-15);
        let (q, _) = levenberg_marquardt(
            &res,
            &[0.5, 0.5],
            Some(&[[0.0, 1.0], [0.0, 1.0]]),
            &LmOptions::default(),
        );
        assert!((q[0] - 1.0).abs() < 1e-12 && q[1].abs() < 1e-12, "{q:?}");
    }
}
