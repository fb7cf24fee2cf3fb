//! WS, workspace sampling (design §6): ignore the candidates and `Φ`; draw `N`
//! collision-free configurations uniformly in the limit box (rejection sampling, seeded; see
//! `Scene::collision_free_samples`).

use rand::SeedableRng;
use rayon::prelude::*;

use super::{Method, PoseOrigin, PosePool, RefineOptions, Refinement};
use crate::bitset::BitSet;
use crate::scene::Scene;

/// `opts.ws_count` random collision-free configurations (default `candidates`, the number of
/// IPCs). Needs no candidates, so it also measures what a cell can see at all (the coverage
/// ceiling of the benchmarks).
pub fn refine(scene: &Scene, candidates: usize, opts: &RefineOptions) -> Refinement {
    let checker = scene.checker(opts.seed);
    let n = opts.ws_count.unwrap_or(candidates);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5753_5753);
    let (accepted, draws) = scene.collision_free_samples(n, &mut rng);
    let columns: Vec<BitSet> = accepted.par_iter().map(|q| checker.column_at(q)).collect();
    let mut pool = PosePool::new(scene.surface.face_count());
    for (q, c) in accepted.into_iter().zip(columns) {
        let pose = scene.model.camera_in_object(&q);
        pool.push(q, pose, PoseOrigin::Sampled, c);
    }
    Refinement {
        method: Method::Ws,
        pool,
        refined: Vec::new(),
        dropped: 0,
        ws_draws: draws,
        objective_evaluations: 0,
        objective_seconds: 0.0,
        seconds: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::gear_candidates;

    #[test]
    fn ws_draws_collision_free_configurations() {
        let (scene, set) = gear_candidates(0, 16);
        let opts = RefineOptions {
            method: Method::Ws,
            seed: 3,
            ..Default::default()
        };
        let ws = refine(&scene, set.checks.len(), &opts);
        assert_eq!(ws.pool.len(), 16);
        let checker = scene.checker(0);
        for q in &ws.pool.q {
            assert!(checker.valid(q));
        }
        assert!(ws.ws_draws >= 16);
        let again = refine(&scene, set.checks.len(), &opts);
        assert_eq!(ws.pool.q, again.pool.q);
        let other = refine(&scene, 16, &RefineOptions { seed: 4, ..opts });
        assert_ne!(ws.pool.q, other.pool.q, "the seed chooses the draws");
    }
}
