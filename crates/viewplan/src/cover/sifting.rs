//! The partial cover of a large pool (design §7) by sifting: the LP is solved over a working
//! set of poses — the greedy cover and the poses that see most — and every other pose is
//! priced with the faces' dual prices ([`fn@super::face_prices`]); poses of negative reduced cost
//! join the working set and the LP is solved again, until none is left. The last LP is then
//! the LP optimum of the whole pool (its duals are feasible for every pose). Before that,
//! each round still gives a bound (`repaired_bound`): any face prices `p ≥ 0` under which
//! no pose of the pool costs more than 1 bound every cover of the pool by the sum of the
//! `required` cheapest faces' prices, and the working set's prices are made so by dividing
//! each face's by the highest price of any pose that sees it. The ILP is solved over the
//! final working set, where merged rows (faces the working set's poses see alike) keep it
//! small.
//!
//! Without this, the 69 000-face rabbit with 20 000 poses took 327 s against a 150 s limit in
//! greedy's per-pose row lists (GBs of indices) and an ILP HiGHS could not set up, and gave no
//! bound. Every step here counts against `--cover-time-limit`.

use std::time::Instant;

use rayon::prelude::*;

use super::face_prices::face_prices_in_pool;
use super::{
    gap, greedy_columns, poses_at_least, seconds_left, solve_directly, CoverOptions, CoverSolution,
    CoverStatus, Requirement,
};
use crate::bitset::BitSet;
use crate::visibility::VisibilityMatrix;

/// Pools with more poses than this are covered by sifting (below it the whole LP is quick).
pub const SIFTING_POOL: usize = 2000;
/// Besides the greedy cover, the working set starts with this many of the poses that see the
/// most wanted faces.
const START_POSES: usize = 200;
/// Poses added per round, at most (the most negative reduced costs first).
const ADD_PER_ROUND: usize = 100;
/// Share of the time limit the LP rounds may take; the ILP gets the rest.
const SIFTING_SHARE: f64 = 0.4;

/// The partial cover of `inspectable` reaching `target` (by count and by the face areas
/// `areas`) by the poses of a large `matrix`. The LP rounds price the face count only: their
/// bound is that of a relaxation, hence still a bound.
pub(super) fn solve_sifted(
    matrix: &VisibilityMatrix,
    inspectable: &BitSet,
    areas: &[f64],
    target: f64,
    opts: &CoverOptions,
) -> CoverSolution {
    sift(matrix, inspectable, areas, target, opts, START_POSES)
}

/// [`solve_sifted`] with `start_poses` of the most-seeing poses in the first working set.
fn sift(
    matrix: &VisibilityMatrix,
    inspectable: &BitSet,
    areas: &[f64],
    target: f64,
    opts: &CoverOptions,
    start_poses: usize,
) -> CoverSolution {
    let t0 = Instant::now();
    let left = || seconds_left(opts.time_limit, t0).max(0.1);
    let n = matrix.pose_count();
    let seen = matrix.union_all();
    let mut wanted = inspectable.clone();
    wanted.intersect_with(&seen);
    let uncoverable: Vec<usize> = inspectable.ones().filter(|&f| !seen.get(f)).collect();
    let requirement = Requirement::of_target(target, inspectable.count(), &wanted, areas);
    let required = requirement.faces;
    let all_poses: Vec<usize> = (0..n).collect();
    let mut greedy = greedy_columns(matrix, &all_poses, &[], &wanted, areas, requirement);

    // The working set: greedy's poses, then the poses that see most.
    let mut in_set = vec![false; n];
    let mut working: Vec<usize> = greedy.clone();
    for &j in &greedy {
        in_set[j] = true;
    }
    let mut by_count: Vec<(usize, usize)> = (0..n)
        .into_par_iter()
        .map(|j| (matrix.column(j).count_and(&wanted), j))
        .collect();
    by_count.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    for &(_, j) in by_count.iter().take(start_poses) {
        if !in_set[j] {
            in_set[j] = true;
            working.push(j);
        }
    }

    // Sifting rounds: the LP over the working set, then every other pose priced.
    let sifting_budget = SIFTING_SHARE * opts.time_limit;
    let sifting_left = || (sifting_budget - t0.elapsed().as_secs_f64()).max(0.1);
    let mut lp_bound: Option<f64> = None;
    let mut converged = false;
    let mut rounds = 0;
    while required > 0 && t0.elapsed().as_secs_f64() < sifting_budget {
        rounds += 1;
        working.sort_unstable();
        let sub = matrix.restricted_to(&working);
        let Some(prices) = face_prices_in_pool(&sub, &wanted, required, sifting_left()) else {
            break;
        };
        let pose_price: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|j| prices.of_column(matrix.column(j)))
            .collect();
        let bound = repaired_bound(matrix, &wanted, required, &prices.price, &pose_price);
        lp_bound = Some(lp_bound.map_or(bound, |b: f64| b.max(bound)));
        let mut negative: Vec<(f64, usize)> = (0..n)
            .filter(|&j| !in_set[j])
            .map(|j| (1.0 - pose_price[j], j))
            .filter(|&(d, _)| d < -1e-9)
            .collect();
        if negative.is_empty() {
            converged = true;
            break;
        }
        negative.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, j) in negative.iter().take(ADD_PER_ROUND) {
            in_set[j] = true;
            working.push(j);
        }
    }
    working.sort_unstable();

    // The ILP over the working set, in the time left.
    let sub = matrix.restricted_to(&working);
    let sub_opts = CoverOptions {
        time_limit: left(),
        coverage_target: Some(target),
        ..*opts
    };
    // Its own LP bound would only bound covers by the working set: skipped.
    let inner = solve_directly(&sub, inspectable, areas, &sub_opts, false);
    let mut chosen: Vec<usize> = inner.chosen.iter().map(|&k| working[k]).collect();
    // The working set's ILP asks for the target of what the working set sees; the pool's
    // requirement may be more.
    let mut seen = matrix.union(&chosen);
    seen.intersect_with(&wanted);
    let ilp_used = !chosen.is_empty() && chosen.len() <= greedy.len() && requirement.met_by(&seen, areas);
    if !ilp_used {
        chosen = greedy.clone();
    }
    chosen.sort_unstable();
    greedy.sort_unstable();
    let bound = lp_bound.unwrap_or(0.0);
    let proven = lp_bound.is_some_and(|b| chosen.len() <= poses_at_least(b));
    let status = if required == 0 {
        CoverStatus::Empty
    } else if proven {
        CoverStatus::Optimal
    } else if ilp_used {
        CoverStatus::WorkingSet
    } else {
        CoverStatus::GreedyFallback
    };
    CoverSolution {
        gap: gap(chosen.len(), bound),
        chosen,
        status,
        lp_bound: bound,
        dual_bound: bound,
        greedy,
        uncoverable,
        rows: wanted.count(),
        unique_rows: inner.unique_rows,
        reduced_rows: inner.reduced_rows,
        working_set: Some(WorkingSet {
            poses: working.len(),
            rounds,
            lp_converged: converged,
        }),
        sampled_faces: None,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// A lower bound on every partial cover by the poses of `matrix` that sees `required` of the
/// `wanted` faces, from face prices `price` (≥ 0) of which each pose's sum is `pose_price`.
///
/// The LP's dual, with `p_f` on each face's row `Σ_{j sees f} x_j ≥ y_f`, `π` on the target
/// `Σ y_f ≥ required` and `s_f` on `y_f ≤ 1`, reads: maximise `required·π − Σ s_f` with
/// `Σ_{f seen by j} p_f ≤ 1` for every pose and `s_f ≥ π − p_f`. For fixed `p` the best `π`
/// is the `required`-th smallest price, and the objective is then the sum of the `required`
/// smallest prices. Prices become feasible by dividing each face's by the highest pose price
/// above 1 among the poses that see it: every pose's sum then drops to at most 1. Only the
/// faces of over-priced poses are scaled, so this is never below dividing all prices by the
/// highest pose price (Farley's bound). The bounds `x_j ≤ 1` give a second dual: the prices
/// as they are, less `P_j − 1` for each pose priced at `P_j > 1`; it is the LP optimum when
/// the only such poses are the working set's at `x_j = 1` (sifting has converged). The
/// larger of the two is returned.
fn repaired_bound(
    matrix: &VisibilityMatrix,
    wanted: &BitSet,
    required: usize,
    price: &[f64],
    pose_price: &[f64],
) -> f64 {
    let over: Vec<usize> = (0..matrix.pose_count())
        .filter(|&j| pose_price[j] > 1.0)
        .collect();
    // Per face, the highest price above 1 of a pose that sees it (max is exact in any order,
    // so the split over threads changes nothing).
    let worst = over
        .par_chunks(over.len().div_ceil(8).max(1))
        .map(|chunk| {
            let mut worst = vec![1.0f64; matrix.face_count()];
            for &j in chunk {
                for f in matrix.column(j).ones() {
                    worst[f] = worst[f].max(pose_price[j]);
                }
            }
            worst
        })
        .reduce(
            || vec![1.0f64; matrix.face_count()],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x = x.max(y);
                }
                a
            },
        );
    let scaled = cheapest_sum(
        wanted.ones().map(|f| price[f].max(0.0) / worst[f]).collect(),
        required,
    );
    let excess: f64 = over.iter().map(|&j| pose_price[j] - 1.0).sum();
    let penalised = cheapest_sum(wanted.ones().map(|f| price[f].max(0.0)).collect(), required) - excess;
    scaled.max(penalised)
}

/// The sum of the `k` smallest of `values`, added smallest first (so the same values in any
/// order give the same sum).
fn cheapest_sum(mut values: Vec<f64>, k: usize) -> f64 {
    let k = k.min(values.len());
    if k == 0 {
        return 0.0;
    }
    values.select_nth_unstable_by(k - 1, f64::total_cmp);
    let cheapest = &mut values[..k];
    cheapest.sort_unstable_by(f64::total_cmp);
    cheapest.iter().sum()
}

/// What sifting did: the working set's size, the LP rounds, and whether the last LP priced
/// every pose of the pool at no more than 1 (then the bound is the pool's LP optimum; else it
/// is the best round's `repaired_bound`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WorkingSet {
    pub poses: usize,
    pub rounds: usize,
    pub lp_converged: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::greedy::greedy_weighted;
    use crate::cover::{face_prices, reduce, rows_of};
    use crate::cover::{greedy_partial, required_faces};
    use rand::{Rng, SeedableRng};

    fn every_pose(m: &VisibilityMatrix) -> Vec<usize> {
        (0..m.pose_count()).collect()
    }

    fn random_pool(seed: u64, faces: usize, poses: usize) -> VisibilityMatrix {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        // Faces in clusters of 8 seen together (so rows merge), poses seeing a random run
        // of clusters.
        let cols = (0..poses)
            .map(|_| {
                let a = rng.random_range(0..faces / 8);
                let len = rng.random_range(1..faces / 16);
                BitSet::from_indices(faces, (a * 8..((a + len) * 8).min(faces)).collect::<Vec<_>>())
            })
            .collect();
        VisibilityMatrix::from_columns(faces, cols)
    }

    #[test]
    fn column_greedy_is_the_row_greedy() {
        for seed in 0..5 {
            let m = random_pool(seed, 400, 60);
            let all = BitSet::from_fn(400, |_| true);
            let faces: Vec<usize> = m.union_all().ones().collect();
            let (rows, weights, merged_into) = reduce::merge_identical_indexed(rows_of(&m, &faces));
            let required = faces.len() * 9 / 10;
            assert_eq!(
                greedy_columns(
                    &m,
                    &every_pose(&m),
                    &[],
                    &all,
                    &[],
                    Requirement::faces_only(required)
                ),
                greedy_weighted(&rows, &weights, m.pose_count(), required)
            );
            // By area too, once the count is met: faces of sizes 1 to 8, a high area share.
            // (Integral areas: both sum them exactly, whatever the order.)
            let areas: Vec<f64> = (0..400)
                .map(|f| (1 + (f * 7 + seed as usize) % 8) as f64)
                .collect();
            let row_areas = reduce::merged_row_areas(&faces, &merged_into, &areas, rows.len());
            let r = Requirement {
                faces: faces.len() / 2,
                area: 0.97 * faces.iter().map(|&f| areas[f]).sum::<f64>(),
            };
            let by_columns = greedy_columns(&m, &every_pose(&m), &[], &all, &areas, r);
            assert_eq!(
                by_columns,
                greedy_partial(&[], &rows, &weights, &row_areas, r, m.pose_count())
            );
            assert!(r.met_by(&m.union(&by_columns), &areas), "seed {seed}");
        }
    }

    #[test]
    fn repaired_bound_lies_between_farleys_and_the_whole_pools_lp() {
        // Any working set that reaches the target: its repaired prices bound the whole pool's
        // LP optimum from below, and never less than its LP value over the highest price of
        // any pose (Farley's bound); with the whole pool as working set it is that optimum.
        let mut over_priced = 0;
        for seed in 0..6 {
            let m = random_pool(seed + 20, 600, 300);
            let all = BitSet::from_fn(600, |_| true);
            let wanted = m.union_all();
            let required = required_faces(0.9, 600, wanted.count());
            let greedy = greedy_columns(
                &m,
                &every_pose(&m),
                &[],
                &all,
                &[],
                Requirement::faces_only(required),
            );
            let mut working: Vec<usize> = greedy.clone();
            working.extend((0..40).map(|k| (k * 7 + seed as usize) % 300));
            working.sort_unstable();
            working.dedup();
            let bound_of = |working: &[usize]| {
                let prices = face_prices_in_pool(&m.restricted_to(working), &wanted, required, 30.0).unwrap();
                let pose_price: Vec<f64> = (0..m.pose_count())
                    .map(|j| prices.of_column(m.column(j)))
                    .collect();
                let rho = pose_price.iter().copied().fold(1.0f64, f64::max);
                let repaired = repaired_bound(&m, &wanted, required, &prices.price, &pose_price);
                (prices.lp_value, rho, repaired)
            };
            let whole = face_prices(&m, &all, required, 30.0).unwrap();
            let (lp, rho, repaired) = bound_of(&working);
            over_priced += usize::from(rho > 1.0 + 1e-6);
            assert!(
                repaired <= whole.lp_value + 1e-7,
                "seed {seed}: {repaired} > the whole pool's {}",
                whole.lp_value
            );
            assert!(
                repaired >= lp / rho - 1e-9,
                "seed {seed}: {repaired} below Farley's {}",
                lp / rho
            );
            assert!(lp >= whole.lp_value - 1e-7, "a restriction costs no less");
            let everyone: Vec<usize> = (0..m.pose_count()).collect();
            let (_, _, at_whole) = bound_of(&everyone);
            assert!(
                (at_whole - whole.lp_value).abs() < 1e-6,
                "seed {seed}: {at_whole} vs {}",
                whole.lp_value
            );
        }
        assert!(
            over_priced >= 3,
            "working sets short of the LP optimum: {over_priced} of 6"
        );
    }

    #[test]
    fn sifting_reaches_the_whole_pool_lp_and_a_cover_meeting_it() {
        // Pools above the threshold: the sifted LP bound equals the LP of the whole pool, and
        // the cover is no larger than the direct solve's.
        for seed in 0..2 {
            let m = random_pool(seed + 10, 800, SIFTING_POOL + 300);
            let all = BitSet::from_fn(800, |_| true);
            let opts = CoverOptions {
                coverage_target: Some(0.95),
                time_limit: 60.0,
                ..CoverOptions::default()
            };
            // A small first working set, so that pricing has poses to add.
            let sifted = sift(&m, &all, &[1.0; 800], 0.95, &opts, 5);
            let ws = sifted.working_set.unwrap();
            assert!(ws.lp_converged, "seed {seed}: {ws:?}");
            assert!(ws.rounds > 1, "seed {seed}: pricing added poses: {ws:?}");
            assert!(ws.poses < m.pose_count());
            let coverable = m.union_all().count();
            let required = required_faces(0.95, 800, coverable);
            let whole = face_prices(&m, &all, required, 60.0).unwrap();
            assert!(
                (sifted.lp_bound - whole.lp_value).abs() < 1e-6,
                "seed {seed}: sifted {} whole {}",
                sifted.lp_bound,
                whole.lp_value
            );
            let seen = m.union(&sifted.chosen);
            assert!(seen.count() >= required);
            assert!(sifted.chosen.len() >= poses_at_least(sifted.lp_bound));
        }
    }
}
