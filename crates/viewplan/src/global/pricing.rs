//! The pricing step of column generation (design §6, global): from a configuration of the
//! pool, search joint space nearby for one whose seen faces are worth more — the faces'
//! worth being their LP dual prices ([`fn@crate::cover::face_prices`]).
//!
//! The worth of a configuration is a sum over the faces it sees: piecewise constant in `q`,
//! with no gradient and plateaus wherever no face enters or leaves the view. A GP surrogate
//! (the BO of the paper) models such steps badly and costs far more per step than an
//! evaluation here; a (1+1) evolution strategy with the one-fifth success rule (Rechenberg)
//! needs nothing but comparisons, walks across plateaus (equal worth is accepted) and shrinks
//! its step where improvements get rare.

use rand::{Rng, SeedableRng};

use crate::limit_box;

/// Effort of one search.
#[derive(Clone, Copy, Debug)]
pub struct SearchOptions {
    /// Evaluations per search, the start included.
    pub evaluations: usize,
    /// The first step's standard deviation, as a share of each joint's range.
    pub initial_step: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            evaluations: 40,
            initial_step: 0.05,
        }
    }
}

/// The best configuration a search found.
#[derive(Clone, Debug)]
pub struct Found {
    pub q: Vec<f64>,
    pub worth: f64,
    pub evaluations: usize,
}

/// Searches near `start` inside `limits` for the configuration of highest `worth` (`None`
/// for a configuration that cannot be used: colliding or outside the limits). Deterministic
/// for `seed`. The start itself must be usable; if it is not, it is returned with worth
/// `-∞`.
pub fn search_nearby(
    start: &[f64],
    limits: &[[f64; 2]],
    worth: &(dyn Fn(&[f64]) -> Option<f64> + Sync),
    opts: &SearchOptions,
    seed: u64,
) -> Found {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let range: Vec<f64> = limits.iter().map(|[lo, hi]| hi - lo).collect();
    let mut best = Found {
        q: start.to_vec(),
        worth: worth(start).unwrap_or(f64::NEG_INFINITY),
        evaluations: 1,
    };
    if best.worth == f64::NEG_INFINITY {
        return best;
    }
    let mut step = opts.initial_step;
    // One-fifth rule: grow the step on success, shrink it on failure, so that about one
    // try in five succeeds (factors 1.5 and 1.5^(−1/4)).
    let (grow, shrink) = (1.5, 1.5f64.powf(-0.25));
    while best.evaluations < opts.evaluations && step > 1e-4 {
        let mut q: Vec<f64> = best
            .q
            .iter()
            .zip(&range)
            .map(|(x, r)| x + step * r * standard_normal(&mut rng))
            .collect();
        limit_box::clamp_in_place(limits, &mut q);
        best.evaluations += 1;
        match worth(&q) {
            Some(w) if w > best.worth => {
                best.q = q;
                best.worth = w;
                step *= grow;
            }
            Some(w) if w == best.worth => best.q = q,
            _ => step *= shrink,
        }
    }
    best
}

/// A standard normal draw (Box–Muller; one draw of the pair is enough here).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn climbs_a_staircase_across_plateaus_and_avoids_forbidden_points() {
        // Worth: how many of 20 thresholds x + y passes (a staircase with flat treads), and
        // the half-plane x > 0.8 is forbidden (like a collision).
        let worth = |q: &[f64]| -> Option<f64> {
            (q[0] <= 0.8).then(|| (0..20).filter(|&k| q[0] + q[1] > k as f64 * 0.09).count() as f64)
        };
        let limits = [[-1.0, 1.0], [-1.0, 1.0]];
        let opts = SearchOptions {
            evaluations: 300,
            initial_step: 0.05,
        };
        let f = search_nearby(&[-0.5, -0.5], &limits, &worth, &opts, 7);
        assert!(f.worth >= 19.0, "{f:?}");
        assert!(f.q[0] <= 0.8 && limit_box::contains(&limits, &f.q, 0.0));
        assert_eq!(worth(&f.q), Some(f.worth), "the worth reported is the point's");
        assert!(f.evaluations <= 300);
        let again = search_nearby(&[-0.5, -0.5], &limits, &worth, &opts, 7);
        assert_eq!(again.q, f.q, "deterministic for a seed");
        // An unusable start is returned as is.
        let bad = search_nearby(&[0.9, 0.0], &limits, &worth, &opts, 7);
        assert_eq!(bad.worth, f64::NEG_INFINITY);
        assert_eq!(bad.evaluations, 1);
    }
}
