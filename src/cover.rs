//! Set cover (DESIGN.md §7): the fewest poses such that every inspectable face that some
//! pose sees is seen by a chosen pose — `min Σ x_j` s.t. `Σ_{j sees i} x_j ≥ 1`,
//! `x_j ∈ {0, 1}` — solved exactly as an integer linear program by HiGHS (the paper used
//! CPLEX), with the LP bound and the optimality gap reported, and greedy as warm start,
//! comparison and fallback.
//!
//! Before the solver sees it the model is reduced: faces with identical sets of seeing poses
//! become one row, and a row whose set contains another row's is dropped (covering the
//! smaller set covers it too). Faces no pose sees are listed, not silently dropped.

use std::collections::HashMap;
use std::time::Instant;

use serde::Serialize;

use crate::visibility::{BitColumn, VisibilityMatrix};

/// Options of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct CoverOptions {
    /// Wall-clock limit for the ILP, seconds.
    pub time_limit: f64,
    /// Solve the ILP (false: greedy only).
    pub exact: bool,
    /// `None`: cover every face some pose sees (DESIGN.md §7). `Some(t)`: the fewest poses
    /// that together see at least the share `t` of the inspectable faces (a partial cover;
    /// capped at what the poses can see at all).
    pub coverage_target: Option<f64>,
}

impl Default for CoverOptions {
    fn default() -> Self {
        CoverOptions {
            time_limit: 60.0,
            exact: true,
            coverage_target: None,
        }
    }
}

/// How the cover was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoverStatus {
    /// HiGHS proved optimality.
    Optimal,
    /// HiGHS stopped at the time limit with a solution (see the gap).
    TimeLimit,
    /// No ILP solution (time limit or solver failure): the greedy cover is used.
    GreedyFallback,
    /// Greedy only, as asked.
    Greedy,
    /// Nothing to cover.
    Empty,
}

/// A set cover and how good it is.
#[derive(Clone, Debug, Serialize)]
pub struct CoverSolution {
    /// The chosen poses, in increasing index order.
    pub chosen: Vec<usize>,
    pub status: CoverStatus,
    /// The LP relaxation's optimum: no cover is smaller.
    pub lp_bound: f64,
    /// HiGHS's final lower bound on the optimum (≥ the LP bound).
    pub dual_bound: f64,
    /// `(|chosen| − dual_bound) / |chosen|`; 0 when proven optimal.
    pub gap: f64,
    /// The greedy cover, for comparison.
    pub greedy: Vec<usize>,
    /// Inspectable faces no pose sees.
    pub uncoverable: Vec<usize>,
    /// Inspectable faces some pose sees (the rows before reduction).
    pub rows: usize,
    /// Rows after merging identical ones.
    pub unique_rows: usize,
    /// Rows after dropping dominated ones (what HiGHS solved).
    pub reduced_rows: usize,
    pub seconds: f64,
}

impl CoverSolution {
    /// No cover yet (status `Empty`), with the model's sizes.
    fn unsolved(uncoverable: Vec<usize>, rows: usize, unique_rows: usize, reduced_rows: usize) -> Self {
        CoverSolution {
            chosen: Vec::new(),
            status: CoverStatus::Empty,
            lp_bound: 0.0,
            dual_bound: 0.0,
            gap: 0.0,
            greedy: Vec::new(),
            uncoverable,
            rows,
            unique_rows,
            reduced_rows,
            seconds: 0.0,
        }
    }
}

/// Per face, the set of poses that see it (bits over poses).
fn rows_of(matrix: &VisibilityMatrix, faces: &[usize]) -> Vec<BitColumn> {
    let n = matrix.pose_count();
    let mut index = vec![usize::MAX; matrix.face_count()];
    for (r, &f) in faces.iter().enumerate() {
        index[f] = r;
    }
    let mut rows = vec![BitColumn::new(n); faces.len()];
    for j in 0..n {
        for f in matrix.column(j).ones() {
            if index[f] != usize::MAX {
                rows[index[f]].set(j);
            }
        }
    }
    rows
}

/// Merges identical rows and drops rows that contain another row (deterministic order:
/// by size, then by first face).
pub fn reduce_rows(rows: &[BitColumn]) -> (usize, Vec<BitColumn>) {
    let mut seen: HashMap<&BitColumn, ()> = HashMap::new();
    let mut unique: Vec<&BitColumn> = Vec::new();
    for r in rows {
        if seen.insert(r, ()).is_none() {
            unique.push(r);
        }
    }
    let n_unique = unique.len();
    unique.sort_by_key(|r| r.count());
    // Kept rows bucketed by their lowest pose: a kept row A ⊆ B must have its lowest pose in B.
    let n = rows.first().map_or(0, |r| r.len());
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut kept: Vec<BitColumn> = Vec::new();
    for b in unique {
        let dominated = b.ones().any(|p| {
            buckets[p]
                .iter()
                .any(|&k| kept[k].count_and(b) == kept[k].count())
        });
        if !dominated {
            if let Some(first) = b.ones().next() {
                buckets[first].push(kept.len());
            }
            kept.push(b.clone());
        }
    }
    (n_unique, kept)
}

/// Greedy set cover: repeatedly take the pose that covers the most uncovered rows (ties:
/// the lowest index). Returns the poses in the order taken.
pub fn greedy(rows: &[BitColumn], poses: usize) -> Vec<usize> {
    greedy_weighted(rows, &vec![1; rows.len()], poses, rows.len())
}

/// Greedy partial cover: repeatedly take the pose adding the most uncovered row weight (ties:
/// the lowest index) until the covered weight reaches `required` or no pose adds any.
fn greedy_weighted(rows: &[BitColumn], weights: &[usize], poses: usize, required: usize) -> Vec<usize> {
    let mut covered = vec![false; rows.len()];
    let mut have = 0;
    // Rows of each pose.
    let mut by_pose: Vec<Vec<usize>> = vec![Vec::new(); poses];
    for (r, row) in rows.iter().enumerate() {
        for p in row.ones() {
            by_pose[p].push(r);
        }
    }
    let mut chosen = Vec::new();
    while have < required {
        let (best, gain) = (0..poses)
            .map(|p| {
                (
                    p,
                    by_pose[p]
                        .iter()
                        .filter(|&&r| !covered[r])
                        .map(|&r| weights[r])
                        .sum::<usize>(),
                )
            })
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
            .expect("at least one pose");
        if gain == 0 {
            break;
        }
        for &r in &by_pose[best] {
            if !covered[r] {
                covered[r] = true;
                have += weights[r];
            }
        }
        chosen.push(best);
    }
    chosen
}

/// The options every HiGHS solve here uses: quiet, one thread and a fixed seed (the same
/// cover every run), proven optimality, and the given time limit.
fn configure(model: &mut highs::Model, time_limit: f64) {
    model.make_quiet();
    model.set_option("time_limit", time_limit);
    model.set_option("threads", 1);
    model.set_option("random_seed", 0);
    model.set_option("mip_rel_gap", 0.0);
}

/// Solves the set cover of the inspectable faces (`inspectable`) by the poses of `matrix`.
pub fn solve(matrix: &VisibilityMatrix, inspectable: &BitColumn, opts: &CoverOptions) -> CoverSolution {
    let t0 = Instant::now();
    let n = matrix.pose_count();
    let seen = matrix.union_all();
    let mut uncoverable = Vec::new();
    let mut faces = Vec::new();
    for f in inspectable.ones() {
        if seen.get(f) {
            faces.push(f);
        } else {
            uncoverable.push(f);
        }
    }
    let rows = rows_of(matrix, &faces);
    if let Some(target) = opts.coverage_target {
        return solve_partial(rows, uncoverable, inspectable.count(), target, n, opts, t0);
    }
    let (unique_rows, reduced) = reduce_rows(&rows);
    let greedy_cover = greedy(&reduced, n);
    let mut sol = CoverSolution::unsolved(uncoverable, faces.len(), unique_rows, reduced.len());
    if reduced.is_empty() {
        sol.seconds = t0.elapsed().as_secs_f64();
        return sol;
    }
    sol.lp_bound = solve_highs(&reduced, n, false, None, opts.time_limit)
        .map(|r| r.1)
        .unwrap_or(0.0);
    sol.dual_bound = sol.lp_bound;
    if opts.exact {
        let remaining = (opts.time_limit - t0.elapsed().as_secs_f64()).max(1.0);
        match solve_highs(&reduced, n, true, Some(&greedy_cover), remaining) {
            Some((chosen, value, dual, optimal)) if !chosen.is_empty() && covers(&reduced, &chosen) => {
                sol.chosen = chosen;
                sol.status = if optimal {
                    CoverStatus::Optimal
                } else {
                    CoverStatus::TimeLimit
                };
                sol.dual_bound = if optimal { value } else { dual.max(sol.lp_bound) };
            }
            _ => {
                sol.chosen = greedy_cover.clone();
                sol.status = CoverStatus::GreedyFallback;
            }
        }
    } else {
        sol.chosen = greedy_cover.clone();
        sol.status = CoverStatus::Greedy;
    }
    finish(sol, greedy_cover, t0)
}

/// Sorts the covers, computes the gap against the (integer-rounded) lower bound, stamps the
/// time.
fn finish(mut sol: CoverSolution, mut greedy_cover: Vec<usize>, t0: Instant) -> CoverSolution {
    sol.chosen.sort_unstable();
    let k = sol.chosen.len() as f64;
    // The cover size is an integer: any lower bound rounds up.
    let bound = (sol.dual_bound - 1e-6).ceil().max(0.0);
    sol.gap = if k > 0.0 { ((k - bound) / k).max(0.0) } else { 0.0 };
    greedy_cover.sort_unstable();
    sol.greedy = greedy_cover;
    sol.seconds = t0.elapsed().as_secs_f64();
    sol
}

/// The partial cover: `min Σ x_j` s.t. `Σ_r w_r·y_r ≥ required`, `y_r ≤ Σ_{j sees r} x_j`,
/// `0 ≤ y_r ≤ 1`, `x_j ∈ {0, 1}`, over the merged rows `r` (weight `w_r` = faces merged).
/// Dominated rows cannot be dropped here: every face counts towards the target.
fn solve_partial(
    rows: Vec<BitColumn>,
    uncoverable: Vec<usize>,
    inspectable: usize,
    target: f64,
    n: usize,
    opts: &CoverOptions,
    t0: Instant,
) -> CoverSolution {
    use highs::{HighsModelStatus, RowProblem, Sense};
    let coverable = rows.len();
    // Merge identical rows; each merged row weighs the number of faces it stands for.
    let mut index: HashMap<BitColumn, usize> = HashMap::new();
    let mut order: Vec<BitColumn> = Vec::new();
    let mut weights: Vec<usize> = Vec::new();
    for r in rows {
        match index.get(&r) {
            Some(&k) => weights[k] += 1,
            None => {
                index.insert(r.clone(), order.len());
                order.push(r);
                weights.push(1);
            }
        }
    }
    let required = ((target.clamp(0.0, 1.0) * inspectable as f64).ceil() as usize).min(coverable);
    let greedy_cover = greedy_weighted(&order, &weights, n, required);
    let mut sol = CoverSolution::unsolved(uncoverable, coverable, order.len(), order.len());
    if required == 0 {
        sol.seconds = t0.elapsed().as_secs_f64();
        return sol;
    }
    let build = |integer: bool| {
        let mut pb = RowProblem::default();
        let x: Vec<_> = (0..n)
            .map(|_| {
                if integer {
                    pb.add_integer_column(1.0, 0.0..=1.0)
                } else {
                    pb.add_column(1.0, 0.0..=1.0)
                }
            })
            .collect();
        let y: Vec<_> = order.iter().map(|_| pb.add_column(0.0, 0.0..=1.0)).collect();
        for (r, row) in order.iter().enumerate() {
            let mut f: Vec<(highs::Col, f64)> = vec![(y[r], 1.0)];
            f.extend(row.ones().map(|p| (x[p], -1.0)));
            pb.add_row(..=0.0, f);
        }
        pb.add_row(
            required as f64..,
            y.iter().zip(&weights).map(|(c, w)| (*c, *w as f64)),
        );
        let mut model = pb.optimise(Sense::Minimise);
        configure(
            &mut model,
            (opts.time_limit - t0.elapsed().as_secs_f64()).max(1.0),
        );
        model
    };
    if let Ok(lp) = build(false).try_solve() {
        if lp.status() == HighsModelStatus::Optimal {
            sol.lp_bound = lp.objective_value();
        }
    }
    sol.dual_bound = sol.lp_bound;
    let mut ilp_done = false;
    if opts.exact {
        let mut model = build(true);
        let mut warm = vec![0.0; n + order.len()];
        for &p in &greedy_cover {
            warm[p] = 1.0;
        }
        for (r, row) in order.iter().enumerate() {
            if greedy_cover.iter().any(|&p| row.get(p)) {
                warm[n + r] = 1.0;
            }
        }
        let _ = model.try_set_solution(Some(&warm), None, None, None);
        if let Ok(solved) = model.try_solve() {
            let status = solved.status();
            if status == HighsModelStatus::Optimal || status == HighsModelStatus::ReachedTimeLimit {
                let cols = solved.get_solution().columns().to_vec();
                let chosen: Vec<usize> = (0..n).filter(|&p| cols[p] > 0.5).collect();
                let got: usize = order
                    .iter()
                    .zip(&weights)
                    .filter(|(row, _)| chosen.iter().any(|&p| row.get(p)))
                    .map(|(_, w)| w)
                    .sum();
                if got >= required {
                    ilp_done = true;
                    sol.chosen = chosen;
                    sol.status = if status == HighsModelStatus::Optimal {
                        CoverStatus::Optimal
                    } else {
                        CoverStatus::TimeLimit
                    };
                    sol.dual_bound = if status == HighsModelStatus::Optimal {
                        sol.chosen.len() as f64
                    } else {
                        solved
                            .double_info_value(c"mip_dual_bound")
                            .unwrap_or(0.0)
                            .max(sol.lp_bound)
                    };
                }
            }
        }
    }
    if !ilp_done {
        sol.chosen = greedy_cover.clone();
        sol.status = if opts.exact {
            CoverStatus::GreedyFallback
        } else {
            CoverStatus::Greedy
        };
    }
    finish(sol, greedy_cover, t0)
}

fn covers(rows: &[BitColumn], chosen: &[usize]) -> bool {
    rows.iter().all(|r| chosen.iter().any(|&p| r.get(p)))
}

/// One HiGHS solve: the ILP (or its LP relaxation). Returns the chosen poses, the
/// objective, the dual bound and whether optimality was proven.
fn solve_highs(
    rows: &[BitColumn],
    poses: usize,
    integer: bool,
    warm: Option<&[usize]>,
    time_limit: f64,
) -> Option<(Vec<usize>, f64, f64, bool)> {
    use highs::{ColProblem, HighsModelStatus, Sense};
    let mut pb = ColProblem::new();
    let row_ids: Vec<_> = rows.iter().map(|_| pb.add_row(1.0..)).collect();
    let mut by_pose: Vec<Vec<(highs::Row, f64)>> = vec![Vec::new(); poses];
    for (r, row) in rows.iter().enumerate() {
        for p in row.ones() {
            by_pose[p].push((row_ids[r], 1.0));
        }
    }
    for factors in &by_pose {
        if integer {
            pb.add_integer_column(1.0, 0.0..=1.0, factors);
        } else {
            pb.add_column(1.0, 0.0..=1.0, factors);
        }
    }
    let mut model = pb.optimise(Sense::Minimise);
    configure(&mut model, time_limit.max(0.1));
    if let Some(w) = warm {
        let mut cols = vec![0.0; poses];
        for &p in w {
            cols[p] = 1.0;
        }
        let _ = model.try_set_solution(Some(&cols), None, None, None);
    }
    let solved = model.try_solve().ok()?;
    let status = solved.status();
    let optimal = status == HighsModelStatus::Optimal;
    if !(optimal || status == HighsModelStatus::ReachedTimeLimit) {
        return None;
    }
    let sol = solved.get_solution();
    let cols = sol.columns();
    let chosen: Vec<usize> = (0..poses).filter(|&p| cols[p] > 0.5).collect();
    let dual = if integer {
        solved.double_info_value(c"mip_dual_bound").unwrap_or(0.0)
    } else {
        solved.objective_value()
    };
    Some((chosen, solved.objective_value(), dual, optimal))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute_force(rows: &[BitColumn], n: usize) -> usize {
        (0u32..1 << n)
            .filter(|mask| rows.iter().all(|r| r.ones().any(|p| mask >> p & 1 == 1)))
            .map(|m| m.count_ones() as usize)
            .min()
            .unwrap()
    }

    #[test]
    fn ilp_is_optimal_against_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for trial in 0..30 {
            let n = rng.random_range(3..=16);
            let faces = rng.random_range(5..60);
            let density = rng.random_range(0.08..0.4);
            let cols: Vec<BitColumn> = (0..n)
                .map(|_| {
                    let mut c = BitColumn::new(faces);
                    for f in 0..faces {
                        if rng.random_bool(density) {
                            c.set(f);
                        }
                    }
                    c
                })
                .collect();
            let m = VisibilityMatrix::from_columns(faces, cols);
            let all = BitColumn::from_fn(faces, |_| true);
            let sol = solve(&m, &all, &CoverOptions::default());
            let seen = m.union_all();
            assert_eq!(
                sol.uncoverable.len(),
                faces - seen.count(),
                "unseen faces are listed"
            );
            let face_ids: Vec<usize> = seen.ones().collect();
            let rows = rows_of(&m, &face_ids);
            if rows.is_empty() {
                continue;
            }
            let best = brute_force(&rows, n);
            assert_eq!(sol.status, CoverStatus::Optimal, "trial {trial}");
            assert_eq!(sol.chosen.len(), best, "trial {trial}: ILP vs brute force");
            assert!(
                covers(&rows, &sol.chosen),
                "trial {trial}: the cover covers every coverable face"
            );
            assert!(sol.lp_bound <= best as f64 + 1e-9, "LP bound ≤ optimum");
            assert!(best <= sol.greedy.len(), "optimum ≤ greedy");
            assert!(covers(&rows, &sol.greedy));
            assert_eq!(sol.gap, 0.0);
        }
    }

    #[test]
    fn partial_cover_is_optimal_against_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for trial in 0..20 {
            let n = rng.random_range(3..=12);
            let faces = rng.random_range(10..50);
            let cols: Vec<BitColumn> = (0..n)
                .map(|_| {
                    let mut c = BitColumn::new(faces);
                    for f in 0..faces {
                        if rng.random_bool(0.2) {
                            c.set(f);
                        }
                    }
                    c
                })
                .collect();
            let m = VisibilityMatrix::from_columns(faces, cols.clone());
            let all = BitColumn::from_fn(faces, |_| true);
            let target = rng.random_range(0.3..0.9);
            let opts = CoverOptions {
                coverage_target: Some(target),
                ..CoverOptions::default()
            };
            let sol = solve(&m, &all, &opts);
            let coverable = m.union_all().count();
            let required = ((target * faces as f64).ceil() as usize).min(coverable);
            let seen = |mask: u32| {
                let mut u = BitColumn::new(faces);
                for (p, c) in cols.iter().enumerate() {
                    if mask >> p & 1 == 1 {
                        u.union_with(c);
                    }
                }
                u.count()
            };
            let best = (0u32..1 << n)
                .filter(|&mk| seen(mk) >= required)
                .map(|mk| mk.count_ones() as usize)
                .min()
                .unwrap();
            let mask: u32 = sol.chosen.iter().map(|&p| 1u32 << p).sum();
            assert!(seen(mask) >= required, "trial {trial}: target met");
            assert_eq!(sol.status, CoverStatus::Optimal);
            assert_eq!(
                sol.chosen.len(),
                best,
                "trial {trial}: partial ILP vs brute force"
            );
            assert!(sol.lp_bound <= best as f64 + 1e-9 && best <= sol.greedy.len());
        }
    }

    #[test]
    fn reduction_merges_and_drops_dominated_rows() {
        let b = |v: &[usize]| BitColumn::from_fn(5, |i| v.contains(&i));
        let rows = vec![
            b(&[0, 1]),
            b(&[0, 1]),
            b(&[0, 1, 2]),
            b(&[3]),
            b(&[3, 4]),
            b(&[2, 4]),
        ];
        let (unique, kept) = reduce_rows(&rows);
        assert_eq!(unique, 5);
        // {0,1,2} ⊇ {0,1} and {3,4} ⊇ {3} are dropped.
        let mut kept: Vec<Vec<usize>> = kept.iter().map(|r| r.ones().collect()).collect();
        kept.sort();
        assert_eq!(kept, vec![vec![0, 1], vec![2, 4], vec![3]]);
    }

    #[test]
    fn greedy_breaks_ties_by_index() {
        let b = |v: &[usize]| BitColumn::from_fn(3, |i| v.contains(&i));
        // Rows: {0,1}, {0,1}, {2}: poses 0 and 1 tie on the first step.
        let rows = vec![b(&[0, 1]), b(&[1, 0]), b(&[2])];
        assert_eq!(greedy(&rows, 3), vec![0, 2]);
    }
}
