//! Column generation for the partial cover (design §6, global). The restricted master problem
//! is the LP of the partial cover over an *active* subset of the pool; its duals price each
//! face ([`crate::cover::RestrictedMaster`], kept from round to round and re-solved from its
//! last basis). Each round
//!
//! 1. adds the pool's poses whose reduced cost `1 − Σ p_f` is negative (the best first), and
//! 2. when searching, runs [`super::pricing::search_nearby`] from the poses the LP uses most,
//!    maximising the summed price of the faces a configuration sees; a configuration worth
//!    more than 1 lowers the LP and joins the pool and the active set.
//!
//! It stops when a round adds nothing: the LP over the active set is then the LP over the
//! whole pool, and its optimum a lower bound on any cover the pool allows. Keeping the LP to
//! an active subset is what makes it scale: over all 5000 poses of a 69 000-face part the LP
//! alone ran past a minute, while the active set rarely exceeds a few hundred poses.

use std::collections::HashSet;

use rayon::prelude::*;
use serde::Serialize;

use super::pricing::{search_nearby, SearchOptions};
use crate::bitset::BitSet;
use crate::cover::{FacePrices, RestrictedMaster};
use crate::refine::{PoseOrigin, PosePool};
use crate::scene::Scene;

/// Effort of column generation.
#[derive(Clone, Copy, Debug)]
pub struct GenerationOptions {
    /// Rounds that search for new configurations.
    pub rounds: usize,
    /// Searches per round, from the poses with the largest LP values.
    pub starts: usize,
    pub search: SearchOptions,
    /// Pool poses of negative reduced cost added per round at most.
    pub pool_columns_per_round: usize,
}

impl Default for GenerationOptions {
    fn default() -> Self {
        GenerationOptions {
            rounds: 12,
            starts: 16,
            search: SearchOptions::default(),
            pool_columns_per_round: 48,
        }
    }
}

/// What one round did.
#[derive(Clone, Debug, Serialize)]
pub struct GenerationRound {
    /// The LP optimum over the active set at the round's start.
    pub lp_value: f64,
    /// Faces with a positive price.
    pub priced_faces: usize,
    /// Pool poses of negative reduced cost added.
    pub from_pool: usize,
    /// New configurations worth more than one pose, added.
    pub generated: usize,
    /// Evaluations the searches spent.
    pub evaluations: usize,
}

/// The active set and the history.
pub struct Generation {
    /// Pool indices the LP works over.
    pub active: Vec<usize>,
    pub rounds: Vec<GenerationRound>,
    /// The last LP solved; its optimum bounds the pool when `converged`.
    pub last: Option<FacePrices>,
    /// The last round found nothing to add.
    pub converged: bool,
}

/// What the LP covers: the faces it models, how many of them it must see, and its time limit.
#[derive(Clone, Debug)]
pub struct LpTarget {
    /// The inspectable faces, or on a part with very many of them a uniform sample (see
    /// `super::optimise`).
    pub faces: BitSet,
    pub required: usize,
    pub time_limit: f64,
}

/// Runs rounds from `active` (at most `max_rounds`; searching for new configurations when
/// `search`), growing `pool` and `active`. Deterministic for `seed` at any thread count.
pub fn generate(
    scene: &Scene,
    pool: &mut PosePool,
    lp: &LpTarget,
    mut active: Vec<usize>,
    opts: &GenerationOptions,
    (max_rounds, search): (usize, bool),
    seed: u64,
) -> Generation {
    let checker = scene.checker(seed);
    let limits = scene.model.chain().limits();
    let mut in_active = BitSet::new(pool.len());
    for &k in &active {
        in_active.set(k);
    }
    let mut known: HashSet<BitSet> = pool.visibility.columns().iter().cloned().collect();
    let mut rounds = Vec::new();
    let mut last = None;
    let mut converged = false;
    // The LP over the active set, grown with it and re-solved from its last basis.
    let mut master = RestrictedMaster::new(pool.visibility.face_count(), &lp.faces, lp.required);
    for &k in &active {
        master.add_pose(pool.visibility.column(k));
    }
    for round in 0..max_rounds {
        let Some(prices) = master.solve(lp.time_limit) else {
            break;
        };
        let priced = prices.priced_faces();
        let mut priced_mask = BitSet::new(pool.visibility.face_count());
        for &f in &priced {
            priced_mask.set(f as usize);
        }
        // 1. Pool poses of negative reduced cost.
        let mut negative: Vec<(f64, usize)> = (0..pool.len())
            .into_par_iter()
            .filter(|&k| k >= in_active.len() || !in_active.get(k))
            .filter_map(|k| {
                let mut c = pool.visibility.column(k).clone();
                c.intersect_with(&priced_mask);
                let d = prices.reduced_cost(&c);
                (d < -1e-6).then_some((d, k))
            })
            .collect();
        negative.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        negative.truncate(opts.pool_columns_per_round);
        let from_pool = negative.len();
        let mut added: Vec<usize> = negative.into_iter().map(|(_, k)| k).collect();
        // 2. New configurations near the poses the LP uses most.
        let (mut generated, mut evaluations) = (0, 0);
        if search && !priced.is_empty() {
            let mut starts: Vec<(usize, f64)> = active
                .iter()
                .enumerate()
                .filter(|(i, _)| prices.x[*i] > 1e-9)
                .map(|(i, &k)| (k, prices.x[i]))
                .collect();
            starts.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            starts.truncate(opts.starts);
            let worth = |q: &[f64]| -> Option<f64> {
                if !checker.valid(q) {
                    return None;
                }
                let pose = scene.model.camera_in_object(q);
                let seen = scene
                    .visibility
                    .visible_among(&priced, &pose, &scene.model.occluders(q));
                Some(seen.iter().map(|&f| prices.price[f]).sum())
            };
            let found: Vec<_> = starts
                .par_iter()
                .enumerate()
                .map(|(i, &(k, _))| {
                    let s = seed ^ ((round as u64) << 20) ^ ((i as u64) << 4) ^ 0x4347;
                    search_nearby(&pool.q[k], &limits, &worth, &opts.search, s)
                })
                .collect();
            let better: Vec<Vec<f64>> = found
                .into_iter()
                .inspect(|f| evaluations += f.evaluations)
                .filter(|f| f.worth > 1.0 + 1e-6)
                .map(|f| f.q)
                .collect();
            let columns: Vec<BitSet> = better.par_iter().map(|q| checker.column_at(q)).collect();
            for (q, column) in better.into_iter().zip(columns) {
                if known.insert(column.clone()) {
                    let pose = scene.model.camera_in_object(&q);
                    pool.push(q, pose, PoseOrigin::Generated, column);
                    added.push(pool.len() - 1);
                    generated += 1;
                }
            }
        }
        rounds.push(GenerationRound {
            lp_value: prices.lp_value,
            priced_faces: priced.len(),
            from_pool,
            generated,
            evaluations,
        });
        if added.is_empty() {
            last = Some(prices);
            converged = true;
            break;
        }
        for k in added {
            master.add_pose(pool.visibility.column(k));
            active.push(k);
        }
        last = Some(prices);
        in_active = BitSet::new(pool.len());
        for &k in &active {
            in_active.set(k);
        }
    }
    Generation {
        active,
        rounds,
        last,
        converged,
    }
}

/// A greedy partial cover of `required` inspectable faces by the poses of `pool`: the first
/// active set (the most new faces first, the lowest index on ties).
pub fn greedy_start(scene: &Scene, pool: &PosePool, required: usize) -> Vec<usize> {
    let s = &scene.inspectable.mask;
    let mut covered = BitSet::new(pool.visibility.face_count());
    let mut chosen = Vec::new();
    let mut have = 0;
    while have < required {
        let best = (0..pool.len())
            .into_par_iter()
            .map(|k| {
                let mut c = pool.visibility.column(k).clone();
                c.intersect_with(s);
                c.subtract(&covered);
                (c.count(), k)
            })
            .max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
        match best {
            Some((gain, k)) if gain > 0 => {
                covered.union_with(pool.visibility.column(k));
                covered.intersect_with(s);
                have = covered.count();
                chosen.push(k);
            }
            _ => break,
        }
    }
    chosen
}
