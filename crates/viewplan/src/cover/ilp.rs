//! The exact set cover as integer linear programs in HiGHS (the paper used CPLEX): the full
//! cover `min Σ x_j` s.t. `Σ_{j sees r} x_j ≥ 1` for every row `r`, and the partial cover
//! `min Σ x_j` s.t. `Σ_r w_r·y_r ≥ required`, `y_r ≤ Σ_{j sees r} x_j`, `0 ≤ y_r ≤ 1`, each
//! with its LP relaxation for the bound. `x_j ∈ {0, 1}` in the ILPs.

use std::time::{Duration, Instant};

use highs::{ColProblem, HighsModelStatus, Model, RowProblem, Sense, SolvedModel};

use super::requirement::Requirement;
use crate::bitset::BitSet;

/// How to solve: the ILP or its LP relaxation, and a time limit in seconds from when the
/// `Solve` is made. Building a model of 70 000 rows takes seconds, so HiGHS gets what is left
/// of the limit when it starts, not the whole limit again (the 20 000-pose rabbit's cover
/// overran its 150 s limit by 5.5 s).
///
/// No ILP is given a start solution. Given greedy's cover as a MIP start, HiGHS 1.16 returned
/// it unchanged and called it optimal when its presolve had dropped columns the start used
/// ("MIP start solution is feasible in the reduced space"): on 200 of the rabbit's rows, the
/// greedy start's 15 poses came back as the optimum, with an objective of 12 below the LP's
/// 12.125, where the same model without a start gave 13; on 24 of the 200 inspection-like
/// covers of the test `covers_of_caps_are_optimal_against_exhaustive_search` in `cover`,
/// greedy's cover, one or two poses above the optimum. What a start was for, pruning by a
/// cover already known, [`Solve::fewer_than`] gives safely: HiGHS's `objective_bound`, a
/// cutoff that prunes like an incumbent without being one. The caller keeps greedy's cover
/// where an ILP stopped by its time limit has a worse one.
#[derive(Clone, Copy)]
pub struct Solve {
    pub integer: bool,
    deadline: Instant,
    /// The time limit asked for, seconds.
    limit: f64,
    /// Only covers of fewer poses than this are sought (`None`: any).
    fewer_than: Option<usize>,
    /// No cover has fewer poses than this (proven by the caller): HiGHS stops at the first
    /// cover of this size.
    at_least: usize,
}

impl Solve {
    /// The LP relaxation, for the bound.
    pub fn lp(time_limit: f64) -> Self {
        Solve {
            integer: false,
            deadline: deadline_in(time_limit),
            limit: time_limit,
            fewer_than: None,
            at_least: 0,
        }
    }

    /// The ILP.
    pub fn ilp(time_limit: f64) -> Self {
        Solve {
            integer: true,
            ..Solve::lp(time_limit)
        }
    }

    /// The ILP for covers of fewer than `known` poses, given that none has fewer than
    /// `at_least` (a bound the caller has proven: HiGHS stops at the first cover that meets it
    /// and that cover counts as optimal). Same deadline as `self`.
    pub fn fewer_than(self, known: usize, at_least: usize) -> Self {
        Solve {
            integer: true,
            fewer_than: Some(known),
            at_least,
            ..self
        }
    }

    /// Seconds left before the deadline, less what HiGHS may run past its own limit (see
    /// [`overrun_allowance`]); at least 0.1, so HiGHS always returns what its start gives.
    fn seconds_left(&self) -> f64 {
        let left = self
            .deadline
            .saturating_duration_since(Instant::now())
            .as_secs_f64();
        (left - overrun_allowance(self.limit)).max(0.1)
    }
}

/// How long before a solve's deadline HiGHS is told to stop: it checks its limit between
/// steps of its search, and a step of a MIP over 30 000 rows can take seconds. On the rabbit
/// with 20 000 poses the ILP ran 0.5 to 2.3 s past its 90 s (the stage 0.5 to 2.3 s past
/// `--cover-time-limit 150`); told to stop 4 % of the limit early (at most 5 s), it ran 0.65 s
/// past that and the stage ended at 147.1 s. A step does not shrink with the limit: with
/// `--cover-time-limit 15` the same pool's ILP had 9 s and ran 0.4 to 1.9 s past what it was
/// told, so the allowance is at least a quarter of the limit, up to 2.5 s.
fn overrun_allowance(limit: f64) -> f64 {
    (0.04 * limit).max((0.25 * limit).min(2.5)).min(5.0)
}

/// `seconds` from now (a day at most: HiGHS's limits are finite and an `Instant` cannot
/// hold an infinite one).
fn deadline_in(seconds: f64) -> Instant {
    Instant::now() + Duration::from_secs_f64(seconds.clamp(0.0, 86_400.0))
}

/// What one HiGHS solve gave.
pub struct IlpOutcome {
    /// The poses with `x_j = 1`.
    pub chosen: Vec<usize>,
    /// Proven optimal (else stopped at the time limit with a solution).
    pub optimal: bool,
    /// HiGHS's lower bound on the optimum (the objective itself for an LP).
    pub dual_bound: f64,
    /// The `x_j`, fractional for an LP.
    pub x: Vec<f64>,
    /// The LP's row duals in HiGHS's sign convention (empty for an ILP).
    pub row_duals: Vec<f64>,
}

/// What a search for covers of fewer poses than a known one ([`Solve::fewer_than`]) ended with.
pub enum Search {
    /// A solution (a cover of fewer poses than the known one, or any for a search without
    /// a cutoff).
    Found(IlpOutcome),
    /// Proven: no cover has fewer poses than the known one.
    NoneFewer,
}

/// The options every HiGHS solve here uses: quiet, one thread and a fixed seed (the same
/// cover every run), proven optimality, the given time limit, and the cutoff and target of
/// [`Solve::fewer_than`]. Objectives are whole numbers of poses, so half a pose apart from the
/// cutoff and the target is far outside HiGHS's tolerances.
fn configure(model: &mut Model, time_limit: f64, how: &Solve) {
    model.make_quiet();
    model.set_option("time_limit", time_limit);
    model.set_option("threads", 1);
    model.set_option("random_seed", 0);
    model.set_option("mip_rel_gap", 0.0);
    if let Some(known) = how.fewer_than {
        model.set_option("objective_bound", known as f64 - 0.5);
        if how.at_least > 0 {
            model.set_option("objective_target", how.at_least as f64 + 0.5);
        }
    }
}

/// Solves `model` as `how` says; its first `poses` columns are the `x_j`. An LP counts only
/// when optimal; an ILP also when stopped at the time limit with a solution. An ILP HiGHS
/// calls optimal counts as optimal only when its objective is the number of poses it chose
/// (`Σ x_j`, the objective of both covers): the check that caught the start-solution fault
/// described at [`Solve`].
fn solve(model: Model, poses: usize, how: &Solve) -> Option<IlpOutcome> {
    match search(model, poses, how)? {
        Search::Found(outcome) => Some(outcome),
        Search::NoneFewer => None,
    }
}

/// [`solve`] with the cutoff of [`Solve::fewer_than`]: a solve HiGHS ends without a solution
/// under the cutoff (infeasible, stopped at the bound, or "optimal" at a solution it found
/// above the cutoff, which it keeps without searching near it) proves that there is none.
fn search(mut model: Model, poses: usize, how: &Solve) -> Option<Search> {
    let integer = how.integer;
    configure(&mut model, how.seconds_left(), how);
    let solved: SolvedModel = model.try_solve().ok()?;
    let status = solved.status();
    let cutoff = how.fewer_than;
    if cutoff.is_some()
        && matches!(
            status,
            HighsModelStatus::Infeasible | HighsModelStatus::ObjectiveBound
        )
    {
        return Some(Search::NoneFewer);
    }
    let reached_target = cutoff.is_some() && status == HighsModelStatus::ObjectiveTarget;
    let optimal = status == HighsModelStatus::Optimal;
    if !(optimal || reached_target || (integer && status == HighsModelStatus::ReachedTimeLimit)) {
        return None;
    }
    let solution = solved.get_solution();
    let cols = solution.columns().to_vec();
    let row_duals = if integer {
        Vec::new()
    } else {
        solution.dual_rows().to_vec()
    };
    let chosen: Vec<usize> = (0..poses).filter(|&p| cols[p] > 0.5).collect();
    let consistent = !integer || (solved.objective_value() - chosen.len() as f64).abs() < 0.5;
    if let Some(known) = cutoff {
        if consistent && chosen.len() >= known {
            if optimal {
                return Some(Search::NoneFewer);
            }
            // Stopped by the time limit with nothing under the cutoff.
            return None;
        }
    }
    // A cover meeting the caller's proven lower bound is optimal.
    let optimal = (optimal || (reached_target && chosen.len() <= how.at_least)) && consistent;
    let dual_bound = if !integer {
        solved.objective_value()
    } else if optimal {
        chosen.len() as f64
    } else if consistent {
        // Under a cutoff HiGHS bounds only the covers below it; the known cover bounds the rest.
        let dual = solved.double_info_value(c"mip_dual_bound").unwrap_or(0.0);
        cutoff.map_or(dual, |known| dual.min(known as f64))
    } else {
        // A solve whose objective is not its solution's: no bound of it is trusted.
        0.0
    };
    Some(Search::Found(IlpOutcome {
        chosen,
        optimal,
        dual_bound,
        x: cols[..poses].to_vec(),
        row_duals,
    }))
}

/// The full cover of `rows` by `poses` poses: the ILP or its LP.
pub fn full_cover(rows: &[BitSet], poses: usize, how: Solve) -> Option<IlpOutcome> {
    solve(full_cover_model(rows, poses, &how), poses, &how)
}

/// The full cover's ILP with the cutoff of [`Solve::fewer_than`].
pub fn full_cover_search(rows: &[BitSet], poses: usize, how: Solve) -> Option<Search> {
    search(full_cover_model(rows, poses, &how), poses, &how)
}

fn full_cover_model(rows: &[BitSet], poses: usize, how: &Solve) -> Model {
    // Built column by column: pose j's column holds a 1 in each row it sees.
    let mut pb = ColProblem::new();
    let row_ids: Vec<_> = rows.iter().map(|_| pb.add_row(1.0..)).collect();
    let mut by_pose: Vec<Vec<(highs::Row, f64)>> = vec![Vec::new(); poses];
    for (r, row) in rows.iter().enumerate() {
        for p in row.ones() {
            by_pose[p].push((row_ids[r], 1.0));
        }
    }
    for factors in &by_pose {
        if how.integer {
            pb.add_integer_column(1.0, 0.0..=1.0, factors);
        } else {
            pb.add_column(1.0, 0.0..=1.0, factors);
        }
    }
    pb.optimise(Sense::Minimise)
}

/// A row seen by at least this many poses is left out of the partial cover's model until a
/// solution leaves it uncovered ([`partial_cover`]).
const OFTEN_SEEN: usize = 6;

/// Rows left out whose cover by a solution is below this are added with the uncovered ones.
const NEARLY_UNCOVERED: f64 = 1.5;

/// The partial cover: the fewest poses whose rows weigh at least `required.faces` together
/// and, where `required.area` is positive, have at least that area (`row_areas`, per row;
/// may be empty when the area is not asked for). Its LP relaxation is solved with rows added
/// on demand. Most faces of a large part are seen by many poses, and a cover sees them
/// anyway; the model first counts every row seen by at least `OFTEN_SEEN` poses as covered,
/// and adds those a solution leaves uncovered before solving again. Counting rows as covered
/// for free relaxes the problem, so each model's LP optimum is a lower bound on the full one;
/// a solution that does cover every row left out is feasible for the full problem, hence
/// optimal for it. (On the 69 000-face rabbit the full LP over 300 poses did not finish in
/// 30 s.) The duals of rows left out are 0; the face rows' duals come first, then the count
/// row's (and the area row's, when there is one).
pub fn partial_cover(
    rows: &[BitSet],
    weights: &[usize],
    row_areas: &[f64],
    required: Requirement,
    poses: usize,
    how: Solve,
) -> Option<IlpOutcome> {
    let by_area = required.area > 0.0;
    // The ILP gets every row at once: each round of rows would restart its search and share
    // out its time limit (on the Table I hirth that cost a pose in one run of five).
    if how.integer {
        return partial_cover_of_rows(rows, weights, row_areas, required, poses, how);
    }
    let often = OFTEN_SEEN.max(poses / 8);
    let mut modelled: Vec<bool> = rows.iter().map(|r| r.count() < often).collect();
    loop {
        let ids: Vec<usize> = (0..rows.len()).filter(|&r| modelled[r]).collect();
        let free = |r: &usize| !modelled[*r];
        let free_faces: usize = (0..rows.len()).filter(free).map(|r| weights[r]).sum();
        let free_area: f64 = if by_area {
            (0..rows.len()).filter(free).map(|r| row_areas[r]).sum()
        } else {
            0.0
        };
        let sub_rows: Vec<BitSet> = ids.iter().map(|&r| rows[r].clone()).collect();
        let sub_weights: Vec<usize> = ids.iter().map(|&r| weights[r]).collect();
        let sub_areas: Vec<f64> = if by_area {
            ids.iter().map(|&r| row_areas[r]).collect()
        } else {
            Vec::new()
        };
        let left = Requirement {
            faces: required.faces.saturating_sub(free_faces),
            area: (required.area - free_area).max(0.0),
        };
        // Every round's solve runs to the one deadline of `how`.
        let mut out = partial_cover_of_rows(&sub_rows, &sub_weights, &sub_areas, left, poses, how)?;
        // How much the solution covers each row left out (`None` for modelled rows).
        let cover: Vec<Option<f64>> = (0..rows.len())
            .map(|r| (!modelled[r]).then(|| rows[r].ones().map(|p| out.x[p]).sum::<f64>()))
            .collect();
        if !cover.iter().flatten().any(|&c| c < 1.0 - 1e-9) {
            if !out.row_duals.is_empty() {
                let targets = out.row_duals.len() - ids.len();
                let mut duals = vec![0.0; rows.len() + targets];
                for (k, &r) in ids.iter().enumerate() {
                    duals[r] = out.row_duals[k];
                }
                duals[rows.len()..].copy_from_slice(&out.row_duals[ids.len()..]);
                out.row_duals = duals;
            }
            return Some(out);
        }
        // Rows barely covered go in too: the next solution moves, and each solve of a large
        // model costs seconds while the extra rows cost little (on the rabbit's 5 000-pose
        // pool this halves the solves per LP).
        for (m, c) in modelled.iter_mut().zip(&cover) {
            if c.is_some_and(|c| c < NEARLY_UNCOVERED) {
                *m = true;
            }
        }
    }
}

/// The partial cover with every row in the model.
fn partial_cover_of_rows(
    rows: &[BitSet],
    weights: &[usize],
    row_areas: &[f64],
    required: Requirement,
    poses: usize,
    how: Solve,
) -> Option<IlpOutcome> {
    let mut pb = RowProblem::default();
    let x: Vec<_> = (0..poses)
        .map(|_| {
            if how.integer {
                pb.add_integer_column(1.0, 0.0..=1.0)
            } else {
                pb.add_column(1.0, 0.0..=1.0)
            }
        })
        .collect();
    let y: Vec<_> = rows.iter().map(|_| pb.add_column(0.0, 0.0..=1.0)).collect();
    for (r, row) in rows.iter().enumerate() {
        let mut f: Vec<(highs::Col, f64)> = vec![(y[r], 1.0)];
        f.extend(row.ones().map(|p| (x[p], -1.0)));
        pb.add_row(..=0.0, f);
    }
    pb.add_row(
        required.faces as f64..,
        y.iter().zip(weights).map(|(c, w)| (*c, *w as f64)),
    );
    if required.area > 0.0 {
        // In units of the mean row area, so that its coefficients are near 1 as the count
        // row's are (HiGHS scales rows, but mm² against m² is a factor of 10⁶ either way).
        let unit = row_areas.iter().sum::<f64>() / rows.len().max(1) as f64;
        let unit = if unit > 0.0 { unit } else { 1.0 };
        pb.add_row(
            required.area / unit..,
            y.iter().zip(row_areas).map(|(c, a)| (*c, a / unit)),
        );
    }
    solve(pb.optimise(Sense::Minimise), poses, &how)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn highs_is_told_to_stop_before_the_deadline() {
        // 4 % early for a 100 s limit, 5 s at most for long ones, never below 0.1 s.
        let left = Solve::lp(100.0).seconds_left();
        assert!(left <= 96.0 && left > 95.9, "{left}");
        let left = Solve::ilp(1000.0).seconds_left();
        assert!(left <= 995.0 && left > 994.9, "{left}");
        // Short limits: a quarter early, 2.5 s at most.
        let left = Solve::ilp(8.0).seconds_left();
        assert!(left <= 6.0 && left > 5.9, "{left}");
        let left = Solve::ilp(20.0).seconds_left();
        assert!(left <= 17.5 && left > 17.4, "{left}");
        assert_eq!(Solve::lp(0.05).seconds_left(), 0.1);
    }
}
