//! Set cover (design §7): the fewest poses such that every inspectable face that some pose
//! sees is seen by a chosen pose — solved exactly as an integer linear program by HiGHS
//! ([`ilp`]), with the LP bound and the optimality gap reported, and [`mod@greedy`] as comparison
//! and fallback (not as a start: see [`ilp::Solve`]). Before the solver sees it the model is
//! reduced ([`reduce`]), and the full cover's ILP is solved by row generation
//! ([`row_generation`]). Faces no pose sees are listed, not silently dropped. A partial
//! cover — the fewest poses reaching a share of the inspectable faces — is the opt-in
//! alternative.

pub mod face_prices;
pub mod greedy;
pub mod ilp;
pub mod reduce;
pub mod repair;
pub mod requirement;
pub mod restricted_master;
pub mod row_generation;
pub mod sifting;
pub mod solution;

use std::time::Instant;

use crate::bitset::BitSet;
use crate::error::Error;
use crate::visibility::VisibilityMatrix;

pub use face_prices::{face_prices, FacePrices};
pub use greedy::{greedy, greedy_columns, greedy_partial, greedy_weighted};
pub use requirement::{area_of, Requirement};
pub use restricted_master::RestrictedMaster;
pub use sifting::{WorkingSet, SIFTING_POOL};
pub(crate) use solution::{gap, poses_at_least};
pub use solution::{CoverSolution, CoverStatus};

/// Options of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct CoverOptions {
    /// Wall-clock limit for the ILP, seconds.
    pub time_limit: f64,
    /// Solve the ILP (false: greedy only).
    pub exact: bool,
    /// `None`: cover every face some pose sees (design §7). `Some(t)`: the fewest poses
    /// that together see at least the share `t` of the inspectable faces, by count (capped
    /// at what the poses can see at all) and by area (the share `t` of the area the poses
    /// can see; see [`Requirement`]) — a partial cover.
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

impl CoverOptions {
    /// Checks the time limit (positive seconds) and the coverage target (in (0, 1]).
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.time_limit.is_finite() && self.time_limit > 0.0) {
            return Err(Error::invalid(
                "set-cover time limit",
                format!("must be a positive number of seconds, got {}", self.time_limit),
            ));
        }
        if let Some(t) = self.coverage_target {
            if !(t > 0.0 && t <= 1.0) {
                return Err(Error::invalid(
                    "coverage target",
                    format!("must lie in (0, 1], e.g. 0.995; got {t}"),
                ));
            }
        }
        Ok(())
    }
}

/// Per face, the set of poses that see it (bits over poses).
pub(crate) fn rows_of(matrix: &VisibilityMatrix, faces: &[usize]) -> Vec<BitSet> {
    let n = matrix.pose_count();
    let mut index = vec![usize::MAX; matrix.face_count()];
    for (r, &f) in faces.iter().enumerate() {
        index[f] = r;
    }
    let mut rows = vec![BitSet::new(n); faces.len()];
    for j in 0..n {
        for f in matrix.column(j).ones() {
            if index[f] != usize::MAX {
                rows[index[f]].set(j);
            }
        }
    }
    rows
}

/// Solves the set cover of the inspectable faces (`inspectable`) by the poses of `matrix`;
/// `areas` (per face of the mesh) weigh a partial cover's area requirement. Partial covers of
/// pools above [`SIFTING_POOL`] poses go through [`sifting`].
pub fn solve(
    matrix: &VisibilityMatrix,
    inspectable: &BitSet,
    areas: &[f64],
    opts: &CoverOptions,
) -> CoverSolution {
    match opts.coverage_target {
        Some(target) if opts.exact && matrix.pose_count() > SIFTING_POOL => {
            sifting::solve_sifted(matrix, inspectable, areas, target, opts)
        }
        _ => solve_directly(matrix, inspectable, areas, opts, true),
    }
}

/// [`solve`] with one model over every pose; `with_lp_bound` false skips the partial cover's
/// LP (when the caller has a better bound).
pub(crate) fn solve_directly(
    matrix: &VisibilityMatrix,
    inspectable: &BitSet,
    areas: &[f64],
    opts: &CoverOptions,
    with_lp_bound: bool,
) -> CoverSolution {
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
    let (unique, weights, merged_into) = reduce::merge_identical_indexed(rows_of(matrix, &faces));
    let model = Model {
        uncoverable,
        rows: faces.len(),
        poses: n,
        t0,
    };
    match opts.coverage_target {
        Some(target) => {
            let coverable = BitSet::from_indices(matrix.face_count(), faces.clone());
            let required = Requirement::of_target(target, inspectable.count(), &coverable, areas);
            let row_areas = reduce::merged_row_areas(&faces, &merged_into, areas, unique.len());
            let rows = PartialRows {
                rows: &unique,
                weights: &weights,
                areas: &row_areas,
            };
            solve_partial(rows, required, model, opts, with_lp_bound)
        }
        None => solve_full(unique, model, opts),
    }
}

/// The faces a partial cover must see to reach the share `target` of `inspectable` faces,
/// capped at the `coverable` ones some pose sees.
pub fn required_faces(target: f64, inspectable: usize, coverable: usize) -> usize {
    ((target.clamp(0.0, 1.0) * inspectable as f64 - 1e-9)
        .ceil()
        .max(0.0) as usize)
        .min(coverable)
}

/// What both covers start from: the faces no pose sees, the number of coverable faces (rows
/// before merging), the number of poses, and when solving started.
struct Model {
    uncoverable: Vec<usize>,
    rows: usize,
    poses: usize,
    t0: Instant,
}

/// Every coverable face covered, over the rows left after dropping dominated ones.
fn solve_full(unique: Vec<BitSet>, model: Model, opts: &CoverOptions) -> CoverSolution {
    let (n, t0) = (model.poses, model.t0);
    let unique_rows = unique.len();
    let reduced = reduce::drop_dominated(unique);
    let greedy_cover = greedy(&reduced, n);
    let mut sol = CoverSolution::unsolved(model.uncoverable, model.rows, unique_rows, reduced.len());
    if reduced.is_empty() {
        sol.seconds = t0.elapsed().as_secs_f64();
        return sol;
    }
    let lp = ilp::full_cover(&reduced, n, ilp::Solve::lp(seconds_left(opts.time_limit, t0)));
    sol.lp_bound = lp.as_ref().map_or(0.0, |o| o.dual_bound);
    // The rows whose constraints bind the LP's optimum (a nonzero dual).
    let binding: Vec<usize> = lp.map_or_else(Vec::new, |o| {
        (0..reduced.len())
            .filter(|&r| o.row_duals[r].abs() > 1e-9)
            .collect()
    });
    let exact = opts.exact.then(|| {
        // The LP's optimum rounded up bounds every cover from below.
        let at_least = poses_at_least(sol.lp_bound);
        let how = ilp::Solve::ilp(seconds_left(opts.time_limit, t0));
        let start = row_generation::Start {
            known: greedy_cover.clone(),
            at_least,
            binding: &binding,
        };
        let generated = row_generation::full_cover(&reduced, n, start, how);
        // No round solved and nothing proven: the greedy fallback.
        (generated.optimal || generated.solved_rounds > 0).then(|| ilp::IlpOutcome {
            optimal: generated.optimal,
            dual_bound: generated.lower_bound as f64,
            x: Vec::new(),
            row_duals: Vec::new(),
            chosen: generated.chosen,
        })
    });
    // Every round's cover is completed to a cover of every row; checked all the same.
    let exact = exact.flatten().filter(|o| covers(&reduced, &o.chosen));
    finish(sol, exact, greedy_cover, opts.exact, t0)
}

/// A partial cover's merged rows, with the faces each stands for and their area.
struct PartialRows<'a> {
    rows: &'a [BitSet],
    weights: &'a [usize],
    areas: &'a [f64],
}

/// The fewest poses whose merged rows (weighted by the faces they stand for and by their
/// area) meet `required`. Dominated rows cannot be dropped here: every face counts towards
/// the target.
fn solve_partial(
    m: PartialRows,
    required: Requirement,
    model: Model,
    opts: &CoverOptions,
    with_lp_bound: bool,
) -> CoverSolution {
    let (n, t0) = (model.poses, model.t0);
    let greedy_cover = greedy_partial(&[], m.rows, m.weights, m.areas, required, n);
    let mut sol = CoverSolution::unsolved(model.uncoverable, model.rows, m.rows.len(), m.rows.len());
    if required.faces == 0 {
        sol.seconds = t0.elapsed().as_secs_f64();
        return sol;
    }
    let remaining = || seconds_left(opts.time_limit, t0);
    let partial = |required, how| ilp::partial_cover(m.rows, m.weights, m.areas, required, n, how);
    let by_count = Requirement::faces_only(required.faces);
    // The LP of the count alone: a relaxation, so still a bound.
    if with_lp_bound {
        sol.lp_bound = partial(by_count, ilp::Solve::lp(remaining()))
            .map(|o| o.dual_bound)
            .unwrap_or(0.0);
    }
    let meets = |chosen: &[usize]| -> bool {
        let seen = |r: &usize| chosen.iter().any(|&p| m.rows[*r].get(p));
        let rows: Vec<usize> = (0..m.rows.len()).filter(seen).collect();
        required.met(
            rows.iter().map(|&r| m.weights[r]).sum(),
            rows.iter().map(|&r| m.areas[r]).sum(),
        )
    };
    // The ILP of the count first, the area row only where its cover misses the area: most
    // covers of the count have the area anyway, and with the row from the start HiGHS took
    // longer (`bench table1 --runs 5`, per global run: the bracket's cover 15.1 → 22.9 s, the
    // hirth's 7.1 → 9.8 s, the rabbit's sampled ILP found no cover in its time in some runs).
    let exact = opts.exact.then(|| {
        let first = partial(by_count, ilp::Solve::ilp(remaining()))?;
        if meets(&first.chosen) || required.area <= 0.0 {
            return Some(first);
        }
        // The count's cover completed by area: a cover of the requirement, and the fallback
        // where the ILP with the area row finds nothing better in the time left. The count's
        // dual bound still bounds it.
        let completed = greedy_partial(&first.chosen, m.rows, m.weights, m.areas, required, n);
        let second = partial(required, ilp::Solve::ilp(remaining()))
            .filter(|o| meets(&o.chosen) && o.chosen.len() <= completed.len());
        Some(second.unwrap_or(ilp::IlpOutcome {
            optimal: false,
            dual_bound: first.dual_bound,
            x: Vec::new(),
            row_duals: Vec::new(),
            chosen: completed,
        }))
    });
    let exact = exact.flatten().filter(|o| meets(&o.chosen));
    finish(sol, exact, greedy_cover, opts.exact, t0)
}

/// Seconds left of a cover's time `limit` that started at `t0`, 0 once it has passed. Each
/// solve gets only this, so `--cover-time-limit` bounds the whole stage: a floor of one second
/// here let a cover whose LP had spent its limit give the ILP a second more (the global
/// method's sampled covers on the Table I rabbit started ILPs 2.4 s into their 3 s limit with
/// a second to run).
pub(super) fn seconds_left(limit: f64, t0: Instant) -> f64 {
    (limit - t0.elapsed().as_secs_f64()).max(0.0)
}

/// Takes the ILP's cover where there is one (else greedy's, and greedy's too where an ILP
/// stopped by its time limit has found a larger one), sorts the covers, computes the gap
/// against the (integer-rounded) lower bound, stamps the time.
fn finish(
    mut sol: CoverSolution,
    exact: Option<ilp::IlpOutcome>,
    mut greedy_cover: Vec<usize>,
    asked_exact: bool,
    t0: Instant,
) -> CoverSolution {
    sol.dual_bound = sol.lp_bound;
    match exact {
        Some(o) => {
            sol.status = if o.optimal {
                CoverStatus::Optimal
            } else {
                CoverStatus::TimeLimit
            };
            sol.dual_bound = if o.optimal {
                o.dual_bound
            } else {
                o.dual_bound.max(sol.lp_bound)
            };
            sol.chosen = if !o.optimal && greedy_cover.len() < o.chosen.len() {
                greedy_cover.clone()
            } else {
                o.chosen
            };
        }
        None => {
            sol.chosen = greedy_cover.clone();
            sol.status = if asked_exact {
                CoverStatus::GreedyFallback
            } else {
                CoverStatus::Greedy
            };
        }
    }
    sol.chosen.sort_unstable();
    sol.gap = gap(sol.chosen.len(), sol.dual_bound);
    greedy_cover.sort_unstable();
    sol.greedy = greedy_cover;
    sol.seconds = t0.elapsed().as_secs_f64();
    sol
}

fn covers(rows: &[BitSet], chosen: &[usize]) -> bool {
    rows.iter().all(|r| chosen.iter().any(|&p| r.get(p)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn a_solve_gets_what_is_left_of_the_limit_and_nothing_after_it() {
        let ago = |s: f64| Instant::now().checked_sub(std::time::Duration::from_secs_f64(s));
        if let (Some(two), Some(seven)) = (ago(2.0), ago(7.0)) {
            let left = seconds_left(5.0, two);
            assert!(left <= 3.0 && left > 2.9, "{left}");
            assert_eq!(seconds_left(5.0, seven), 0.0);
        }
        assert!(seconds_left(5.0, Instant::now()) <= 5.0);
    }

    fn brute_force(rows: &[BitSet], n: usize) -> usize {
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
            let cols: Vec<BitSet> = (0..n)
                .map(|_| {
                    let mut c = BitSet::new(faces);
                    for f in 0..faces {
                        if rng.random_bool(density) {
                            c.set(f);
                        }
                    }
                    c
                })
                .collect();
            let m = VisibilityMatrix::from_columns(faces, cols);
            let all = BitSet::from_fn(faces, |_| true);
            let sol = solve(&m, &all, &vec![1.0; faces], &CoverOptions::default());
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

    /// The fewest poses covering every row (`rows[r]`: the mask of the poses that see row
    /// `r`) beyond the `chosen` ones (`count` of them), if fewer than `bound`; else `bound`.
    /// Exhaustive: branches on the poses of an uncovered row seen by the fewest, pruned by
    /// the rows no two of which share a pose (each needs a pose of its own).
    fn fewest_poses(rows: &[u64], chosen: u64, count: usize, bound: usize) -> usize {
        let open: Vec<u64> = rows.iter().copied().filter(|r| r & chosen == 0).collect();
        let Some(&rarest) = open.iter().min_by_key(|r| r.count_ones()) else {
            return count.min(bound);
        };
        let (mut apart, mut used) = (0, 0u64);
        for r in &open {
            if r & used == 0 {
                apart += 1;
                used |= r;
            }
        }
        if count + apart >= bound {
            return bound;
        }
        let mut best = bound;
        let mut poses = rarest;
        while poses != 0 {
            let p = poses & poses.wrapping_neg();
            poses &= poses - 1;
            best = fewest_poses(&open, chosen | p, count + 1, best);
        }
        best
    }

    /// `count` covers shaped like inspection's: 150 faces spread over a sphere, each of 30–40
    /// poses seeing a cap of them (of random size, a face in it missed now and then).
    pub(super) fn cap_covers(count: usize) -> Vec<VisibilityMatrix> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut unit = || loop {
            let v = nalgebra::Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.norm() > 0.1 && v.norm() < 1.0 {
                break v.normalize();
            }
        };
        let mut cases = Vec::new();
        for _ in 0..count {
            let faces: Vec<_> = (0..150).map(|_| unit()).collect();
            let axes: Vec<_> = (0..40).map(|_| unit()).collect();
            cases.push((faces, axes));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        cases
            .iter()
            .map(|(faces, axes)| {
                let n = axes.len() - rng.random_range(0..10);
                let cols: Vec<BitSet> = axes[..n]
                    .iter()
                    .map(|a| {
                        let cap = rng.random_range(0.3..0.8);
                        let mut c = BitSet::new(faces.len());
                        for (f, p) in faces.iter().enumerate() {
                            if p.dot(a) > cap && rng.random_bool(0.95) {
                                c.set(f);
                            }
                        }
                        c
                    })
                    .collect();
                VisibilityMatrix::from_columns(faces.len(), cols)
            })
            .collect()
    }

    /// The rows (faces some pose sees) of `m` and the fewest poses covering them, by
    /// exhaustive search.
    pub(super) fn rows_and_optimum(m: &VisibilityMatrix) -> (Vec<BitSet>, usize) {
        let rows = rows_of(m, &m.union_all().ones().collect::<Vec<_>>());
        let masks: Vec<u64> = rows.iter().map(|r| r.ones().map(|p| 1u64 << p).sum()).collect();
        let best = fewest_poses(&masks, 0, 0, m.pose_count() + 1);
        (rows, best)
    }

    /// 200 covers of [`cap_covers`], solved by `solve` and by exhaustive search. Given
    /// greedy's cover as its start, HiGHS returned that cover as optimal where it was not — on
    /// 24 of these 200 (`ilp::Solve`).
    #[test]
    fn covers_of_caps_are_optimal_against_exhaustive_search() {
        let mut greedy_off = 0;
        for (trial, m) in cap_covers(200).iter().enumerate() {
            let all = BitSet::from_fn(m.face_count(), |_| true);
            let sol = solve(m, &all, &vec![1.0; m.face_count()], &CoverOptions::default());
            let (rows, best) = rows_and_optimum(m);
            assert_eq!(sol.status, CoverStatus::Optimal, "trial {trial}");
            assert_eq!(sol.chosen.len(), best, "trial {trial}: ILP vs exhaustive search");
            assert!(covers(&rows, &sol.chosen), "trial {trial}");
            greedy_off += usize::from(sol.greedy.len() > best);
        }
        assert!(greedy_off > 10, "greedy misses the optimum often: {greedy_off}");
    }

    #[test]
    fn partial_cover_is_optimal_against_brute_force() {
        // By count and by area: faces of random sizes (a few large), so that the area
        // half of the requirement binds in some trials and the count half in others.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut area_bound = 0;
        for trial in 0..40 {
            let n = rng.random_range(3..=12);
            let faces = rng.random_range(10..50);
            // Large faces are seen by fewer poses (as on a part, where the large ones are
            // also the ones some poses see edge-on).
            let large: Vec<bool> = (0..faces).map(|_| rng.random_bool(0.15)).collect();
            let areas: Vec<f64> = large
                .iter()
                .map(|&l| {
                    if l {
                        rng.random_range(5.0..20.0)
                    } else {
                        rng.random_range(0.1..1.0)
                    }
                })
                .collect();
            let cols: Vec<BitSet> = (0..n)
                .map(|_| {
                    let mut c = BitSet::new(faces);
                    for (f, &l) in large.iter().enumerate() {
                        if rng.random_bool(if l { 0.1 } else { 0.25 }) {
                            c.set(f);
                        }
                    }
                    c
                })
                .collect();
            let m = VisibilityMatrix::from_columns(faces, cols.clone());
            let all = BitSet::from_fn(faces, |_| true);
            let target = rng.random_range(0.3..0.9);
            let opts = CoverOptions {
                coverage_target: Some(target),
                ..CoverOptions::default()
            };
            let sol = solve(&m, &all, &areas, &opts);
            let coverable = m.union_all();
            let required = ((target * faces as f64).ceil() as usize).min(coverable.count());
            let required_area: f64 = target * coverable.ones().map(|f| areas[f]).sum::<f64>();
            let seen = |mask: u32| {
                let mut u = BitSet::new(faces);
                for (p, c) in cols.iter().enumerate() {
                    if mask >> p & 1 == 1 {
                        u.union_with(c);
                    }
                }
                (u.count(), u.ones().map(|f| areas[f]).sum::<f64>())
            };
            let meets = |mask: u32| {
                let (k, a) = seen(mask);
                k >= required && a >= required_area * (1.0 - 1e-9)
            };
            let fewest = |ok: &dyn Fn(u32) -> bool| {
                (0u32..1 << n)
                    .filter(|&mk| ok(mk))
                    .map(|mk| mk.count_ones() as usize)
                    .min()
                    .unwrap()
            };
            let best = fewest(&meets);
            if best > fewest(&|mk| seen(mk).0 >= required) {
                area_bound += 1;
            }
            let mask: u32 = sol.chosen.iter().map(|&p| 1u32 << p).sum();
            assert!(meets(mask), "trial {trial}: target met by count and by area");
            let greedy_mask: u32 = sol.greedy.iter().map(|&p| 1u32 << p).sum();
            assert!(meets(greedy_mask), "trial {trial}: greedy meets it too");
            assert_eq!(sol.status, CoverStatus::Optimal);
            assert_eq!(
                sol.chosen.len(),
                best,
                "trial {trial}: partial ILP vs brute force"
            );
            assert!(sol.lp_bound <= best as f64 + 1e-9 && best <= sol.greedy.len());
        }
        assert!(
            area_bound > 3,
            "the area requirement costs a pose in {area_bound} trials"
        );
    }
}
