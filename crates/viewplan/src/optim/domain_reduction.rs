//! Sequential domain reduction (Stander & Craig 2002), the search-box control of the BO of
//! design §6: the box moves to the best point and shrinks when the best point oscillates or
//! stays. Written to keep its invariants — the paper's library broke them: every bound stays
//! inside the original box, lower < upper in every dimension, no window narrower than a
//! minimum share of the original width, and every proposal is clamped into the current box.

use crate::limit_box;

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
        limit_box::clamp_into(&self.bounds, x)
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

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
}
