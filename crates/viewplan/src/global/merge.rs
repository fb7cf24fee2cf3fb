//! Large-neighbourhood steps on the chosen cover (design §6, global: "drop one or a few
//! poses, re-optimise nearby configurations to take over their faces"): for two chosen poses
//! `a`, `b`, search joint space from each for one configuration that sees what only they see
//! (`U_a ∪ U_b`); if it does — up to the cover's slack over its requirement — it replaces
//! both, and the plan has one pose fewer. Rounds repeat until no pair merges.
//!
//! Pairs are each pose with its nearest chosen poses in joint space (scaled by the joints'
//! ranges): two poses far apart rarely have a configuration between them that sees both.

use rayon::prelude::*;

use super::pricing::{search_nearby, SearchOptions};
use crate::bitset::BitSet;
use crate::cover::Requirement;
use crate::refine::{PoseOrigin, PosePool};
use crate::scene::Scene;

/// Each pose is tried with this many of its nearest chosen poses.
const NEIGHBOURS: usize = 3;
/// Merge rounds at most.
const ROUNDS: usize = 6;

/// Merges pairs of `chosen` (pool indices) while the cover keeps meeting `required` over the
/// inspectable faces (by count and by area); new configurations join `pool`. Returns the new
/// cover (sorted) and how many merges were made. Deterministic for `seed` at any thread count.
pub fn merge_pairs(
    scene: &Scene,
    pool: &mut PosePool,
    mut chosen: Vec<usize>,
    required: Requirement,
    search: &SearchOptions,
    seed: u64,
) -> (Vec<usize>, usize) {
    let s = &scene.inspectable.mask;
    let checker = scene.checker(seed);
    let limits = scene.model.chain().limits();
    let range: Vec<f64> = limits.iter().map(|[lo, hi]| (hi - lo).max(1e-9)).collect();
    let mut merges = 0;
    for round in 0..ROUNDS {
        let seen: Vec<BitSet> = chosen
            .iter()
            .map(|&k| {
                let mut c = pool.visibility.column(k).clone();
                c.intersect_with(s);
                c
            })
            .collect();
        let hits = pool.visibility.face_hits(&chosen);
        let covered = s.ones().filter(|&f| hits[f] > 0).count();
        let slack = covered.saturating_sub(required.faces);
        // Faces only pose i sees, and faces only i and j see.
        let unique = |i: usize, j: usize| -> Vec<u32> {
            seen[i]
                .ones()
                .filter(|&f| hits[f] == 1 || (hits[f] == 2 && seen[j].get(f)))
                .chain(seen[j].ones().filter(|&f| hits[f] == 1))
                .map(|f| f as u32)
                .collect()
        };
        let distance = |a: &[f64], b: &[f64]| -> f64 {
            a.iter()
                .zip(b)
                .zip(&range)
                .map(|((x, y), r)| ((x - y) / r).powi(2))
                .sum()
        };
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for i in 0..chosen.len() {
            let mut near: Vec<(f64, usize)> = (0..chosen.len())
                .filter(|&j| j != i)
                .map(|j| (distance(&pool.q[chosen[i]], &pool.q[chosen[j]]), j))
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, j) in near.iter().take(NEIGHBOURS) {
                let p = (i.min(j), i.max(j));
                if !pairs.contains(&p) {
                    pairs.push(p);
                }
            }
        }
        // For each pair, the best configuration found from either pose, and the faces of
        // `U_a ∪ U_b` it misses.
        let found: Vec<Option<(Vec<f64>, usize)>> = pairs
            .par_iter()
            .enumerate()
            .map(|(n, &(i, j))| {
                let wanted = unique(i, j);
                let worth = |q: &[f64]| -> Option<f64> {
                    if !checker.valid(q) {
                        return None;
                    }
                    let pose = scene.model.camera_in_object(q);
                    Some(
                        scene
                            .visibility
                            .visible_among(&wanted, &pose, &scene.model.occluders(q))
                            .len() as f64,
                    )
                };
                let s0 = seed ^ ((round as u64) << 24) ^ ((n as u64) << 2) ^ 0x4d52;
                let best = [chosen[i], chosen[j]]
                    .iter()
                    .enumerate()
                    .map(|(t, &k)| search_nearby(&pool.q[k], &limits, &worth, search, s0 ^ t as u64))
                    .max_by(|a, b| a.worth.total_cmp(&b.worth))?;
                let missed = wanted.len() - best.worth.max(0.0) as usize;
                (best.worth.is_finite() && missed <= slack).then_some((best.q, missed))
            })
            .collect();
        // Apply in pair order, each checked against the cover as it stands.
        let mut gone = vec![false; chosen.len()];
        let mut next: Vec<usize> = Vec::new();
        let mut made = 0;
        for ((i, j), f) in pairs.iter().zip(found) {
            let Some((q, _)) = f else { continue };
            if gone[*i] || gone[*j] {
                continue;
            }
            let column = checker.column_at(&q);
            let trial: Vec<usize> = chosen
                .iter()
                .enumerate()
                .filter(|(t, _)| !gone[*t] && *t != *i && *t != *j)
                .map(|(_, &k)| k)
                .chain(next.iter().copied())
                .collect();
            let mut u = pool.visibility.union(&trial);
            u.union_with(&column);
            u.intersect_with(s);
            if required.met_by(&u, &scene.inspectable.areas) {
                let pose = scene.model.camera_in_object(&q);
                pool.push(q, pose, PoseOrigin::Generated, column);
                next.push(pool.len() - 1);
                gone[*i] = true;
                gone[*j] = true;
                made += 1;
            }
        }
        if made == 0 {
            break;
        }
        merges += made;
        chosen = chosen
            .iter()
            .enumerate()
            .filter(|(t, _)| !gone[*t])
            .map(|(_, &k)| k)
            .chain(next)
            .collect();
        chosen.sort_unstable();
    }
    (chosen, merges)
}
