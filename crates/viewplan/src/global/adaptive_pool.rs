//! The adaptive pool (design §6, global): while inspectable faces are missed by every pose of
//! the pool, aim views at them ([`super::aimed_views`]), solve and check each like a candidate
//! (design §5: IK from several seeds, limits, collisions, the face seen), and add the feasible
//! ones with their achieved columns. A round aims at faces spread over what is missed; rounds
//! repeat until nothing is missed, a round finds no new face, or the rounds run out.
//!
//! This is what finds faces uniform samples rarely see: a pocket reached from a few
//! directions only, or — on a 6-DOF arm — anything, since a uniform joint sample of an arm
//! rarely looks at the part at all.

use std::collections::BTreeMap;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use super::aimed_views::aimed_views;
use crate::bitset::BitSet;
use crate::feasibility::Reason;
use crate::refine::{PoseOrigin, PosePool};
use crate::scene::Scene;

/// How hard to aim.
#[derive(Clone, Copy, Debug)]
pub struct AimOptions {
    /// Rounds at most (0: no adaptive candidates).
    pub rounds: usize,
    /// Missed faces aimed at per round.
    pub faces_per_round: usize,
    /// Views per aimed face (see [`aimed_views`]).
    pub views_per_face: usize,
    /// The views' cone around the normal, as a share of the sensor's incidence limit (kept
    /// below 1 so the 2° the IK may miss by leaves the face within the limit).
    pub cone_share: f64,
}

impl Default for AimOptions {
    fn default() -> Self {
        AimOptions {
            rounds: 4,
            faces_per_round: 48,
            views_per_face: 5,
            cone_share: 0.8,
        }
    }
}

/// What one round did.
#[derive(Clone, Debug, Serialize)]
pub struct AimRound {
    /// Inspectable faces the pool missed before the round.
    pub missed: usize,
    /// Faces aimed at, views checked, views feasible (added to the pool).
    pub aimed: usize,
    pub views: usize,
    pub feasible: usize,
    /// The unfeasible views by reason.
    pub unfeasible_by_reason: BTreeMap<Reason, usize>,
    /// Faces the new poses see that the pool missed.
    pub found: usize,
}

/// Runs the rounds on `pool` (deterministic for `seed` at any thread count).
pub fn aim_at_missed(scene: &Scene, pool: &mut PosePool, opts: &AimOptions, seed: u64) -> Vec<AimRound> {
    let s = &scene.inspectable;
    let checker = scene.checker(seed);
    let cone = opts.cone_share * scene.sensor.max_incidence;
    let mut seen = pool.visibility.union_all();
    seen.intersect_with(&s.mask);
    let mut rounds = Vec::new();
    for round in 0..opts.rounds {
        let mut missed = s.mask.clone();
        missed.subtract(&seen);
        if missed.count() == 0 {
            break;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x4149_4D00 ^ round as u64);
        let targets = spread_faces(scene, &missed, opts.faces_per_round, &mut rng);
        let views: Vec<(usize, crate::kinematics::ViewTarget)> = targets
            .iter()
            .flat_map(|&f| {
                aimed_views(
                    &scene.surface,
                    &scene.sensor,
                    f,
                    opts.views_per_face,
                    cone,
                    &mut rng,
                )
                .into_iter()
                .map(move |v| (f, v))
            })
            .collect();
        let base = (round as u64 + 1) << 32;
        let found: Vec<Result<(Vec<f64>, BitSet), Reason>> = views
            .par_iter()
            .enumerate()
            .map(|(k, (f, target))| {
                let check =
                    checker.check_view((base + k as u64) as usize, target, &scene.surface.normals[*f]);
                match check.reason {
                    None => {
                        let column = checker.column_at(&check.q);
                        Ok((check.q, column))
                    }
                    Some(r) => Err(r),
                }
            })
            .collect();
        let before = seen.count();
        let mut feasible = 0;
        let mut unfeasible_by_reason = BTreeMap::new();
        for r in found.iter().filter_map(|f| f.as_ref().err()) {
            *unfeasible_by_reason.entry(*r).or_default() += 1;
        }
        for (q, column) in found.into_iter().flatten() {
            feasible += 1;
            seen.union_with(&column);
            let pose = scene.model.camera_in_object(&q);
            pool.push(q, pose, PoseOrigin::Aimed, column);
        }
        seen.intersect_with(&s.mask);
        let gained = seen.count() - before;
        rounds.push(AimRound {
            missed: missed.count(),
            aimed: targets.len(),
            views: views.len(),
            feasible,
            unfeasible_by_reason,
            found: gained,
        });
        if gained == 0 {
            break;
        }
    }
    rounds
}

/// Up to `k` faces of `faces` spread over the part: farthest-point sampling on the centroids
/// from a random first face, so one round aims at every missed region, not only the largest.
fn spread_faces(scene: &Scene, faces: &BitSet, k: usize, rng: &mut impl rand::Rng) -> Vec<usize> {
    let mut pool: Vec<usize> = faces.ones().collect();
    if pool.len() <= k {
        return pool;
    }
    pool.shuffle(rng);
    let c = &scene.surface.centroids;
    let mut chosen = vec![pool[0]];
    let mut dist: Vec<f64> = pool.iter().map(|&f| (c[f] - c[pool[0]]).norm_squared()).collect();
    while chosen.len() < k {
        let (i, _) = dist
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .unwrap();
        let f = pool[i];
        chosen.push(f);
        for (d, &g) in dist.iter_mut().zip(&pool) {
            *d = d.min((c[g] - c[f]).norm_squared());
        }
    }
    chosen
}
