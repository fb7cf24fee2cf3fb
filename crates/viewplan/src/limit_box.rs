//! Boxes of per-variable bounds `[lo, hi]` — joint limits, optimiser domains — and the three
//! things every stage does with them: test membership, clamp (the orthogonal projection onto
//! the box, BC of design §6) and draw uniformly (WS of design §6, IK seeds, random probes).

use rand::Rng;

/// Per-variable bounds `[lo, hi]`.
pub type Bounds = [[f64; 2]];

/// `clamp(x, lo, hi)` per variable: the orthogonal projection onto the box.
pub fn clamp_into(bounds: &Bounds, x: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(bounds)
        .map(|(v, [lo, hi])| v.clamp(*lo, *hi))
        .collect()
}

/// [`clamp_into`] in place.
pub fn clamp_in_place(bounds: &Bounds, x: &mut [f64]) {
    for (v, [lo, hi]) in x.iter_mut().zip(bounds) {
        *v = v.clamp(*lo, *hi);
    }
}

/// True when every value lies inside its bounds, up to `tolerance`.
pub fn contains(bounds: &Bounds, x: &[f64], tolerance: f64) -> bool {
    x.iter()
        .zip(bounds)
        .all(|(v, [lo, hi])| *v >= lo - tolerance && *v <= hi + tolerance)
}

/// A point drawn uniformly in the box; a variable with `lo == hi` takes `lo` without drawing.
pub fn uniform_in(bounds: &Bounds, rng: &mut impl Rng) -> Vec<f64> {
    bounds
        .iter()
        .map(|[lo, hi]| if hi > lo { rng.random_range(*lo..*hi) } else { *lo })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn clamp_contains_and_uniform_draws() {
        let b = [[-1.0, 1.0], [0.0, 0.0], [2.0, 5.0]];
        assert_eq!(clamp_into(&b, &[-3.0, 0.4, 4.0]), vec![-1.0, 0.0, 4.0]);
        let mut x = [2.0, -1.0, 1.0];
        clamp_in_place(&b, &mut x);
        assert_eq!(x, [1.0, 0.0, 2.0]);
        assert!(contains(&b, &[1.0 + 1e-10, 0.0, 5.0], 1e-9));
        assert!(!contains(&b, &[1.0 + 1e-8, 0.0, 5.0], 1e-9));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200 {
            let q = uniform_in(&b, &mut rng);
            assert!(contains(&b, &q, 0.0), "{q:?}");
            assert_eq!(q[1], 0.0, "a zero-width bound is held");
        }
        // Spread over the whole box: the mean of many draws is near its centre.
        let mean: f64 = (0..4000).map(|_| uniform_in(&b, &mut rng)[2]).sum::<f64>() / 4000.0;
        assert!((mean - 3.5).abs() < 0.05, "{mean}");
    }
}
