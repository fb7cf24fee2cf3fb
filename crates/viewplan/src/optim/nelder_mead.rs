//! Bounded Nelder–Mead minimisation: the GP's hyperparameter fit and the polish of the
//! acquisition's maximum.

use crate::limit_box;

/// Bounded Nelder–Mead minimisation (points clamped into `bounds`), at most `max_evals`
/// evaluations. Deterministic.
pub fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    start: &[f64],
    bounds: &[[f64; 2]],
    max_evals: usize,
) -> (Vec<f64>, f64) {
    let n = start.len();
    let clamp = |x: &mut Vec<f64>| limit_box::clamp_in_place(bounds, x);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_bounded_minimum() {
        // Rosenbrock's valley: minimum 0 at (1, 1).
        let f = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let (x, v) = nelder_mead(&f, &[-1.2, 1.0], &[[-2.0, 2.0], [-2.0, 2.0]], 2000);
        assert!(
            v < 1e-6 && (x[0] - 1.0).abs() < 1e-2 && (x[1] - 1.0).abs() < 2e-2,
            "{x:?} {v}"
        );
        // With the minimum outside the box, it ends on the box's edge.
        let g = |x: &[f64]| (x[0] - 3.0).powi(2);
        let (x, _) = nelder_mead(&g, &[0.0], &[[-1.0, 1.0]], 200);
        assert!((x[0] - 1.0).abs() < 1e-6, "{x:?}");
    }
}
