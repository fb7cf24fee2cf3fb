//! The full cover's ILP (design §7) by row generation: HiGHS solves the cover of a subset of
//! the rows — first those seen by the fewest poses — and the rows its solution leaves
//! uncovered join the subset, until a solution covers every row.
//!
//! Why: on the rabbit's WS-1000 covers (about 7 000 rows after reduction × 1 000 poses, LP
//! bounds 14–16.4) the ILP over every row stopped at its 27.6 s limit on four seeds of five
//! without proving its cover (seed 3 at 21 poses where 19 is optimal), and proved the fifth at
//! 27.5 s. Fewer than 900 of those rows decide the optimum, and HiGHS proves a bound over them
//! far sooner: row generation proved the optimum of seeds 1–4 in 14–24 s (19 for seed 3).
//!
//! Why it is exact: a cover of a subset of the rows is a relaxation, so its optimum bounds
//! the full cover's from below; a subset's optimal cover that covers every row is therefore
//! optimal. Each subset's ILP is asked only for covers of fewer poses than the best full
//! cover known ([`ilp::Solve::fewer_than`]: a cutoff, not a start solution) and stops at the
//! first cover meeting the lower bound already proven. When HiGHS proves no cover of a subset
//! is smaller than the best known full cover, that one is optimal. Each subset's cover,
//! completed greedily over the rows it misses, is a full cover: the best of them (or
//! greedy's) is what a stage stopped by its time limit returns, with the highest lower bound
//! proven.

use crate::bitset::BitSet;

use super::greedy::greedy;
use super::ilp::{self, Search, Solve};

/// Rows in the first subset: on the rabbit's WS-1000 covers, 300 rows were solved in 0.05 s
/// and left 2 000–2 600 rows uncovered; starting from 600 or adding 300 at a time ended with
/// models of 1 000–1 800 rows and longer proofs.
pub const FIRST_ROWS: usize = 300;

/// Rows added per round at most, of those the round's cover leaves uncovered (the fewest
/// seeing poses first).
pub const ROWS_PER_ROUND: usize = 100;

/// The outcome of [`full_cover`].
pub struct RowGenerated {
    /// A cover of every row, in increasing pose order.
    pub chosen: Vec<usize>,
    /// Proven optimal.
    pub optimal: bool,
    /// The highest lower bound proven on the number of poses.
    pub lower_bound: usize,
    /// Rows in the last subset HiGHS solved.
    pub modelled_rows: usize,
    /// Subsets whose cover HiGHS found (0: the cover is `known`, not improved or proven).
    pub solved_rounds: usize,
}

/// The fewest of `poses` poses that cover every row, starting from `known`, a cover of every
/// row, and `at_least`, a proven lower bound (e.g. the LP bound rounded up); `how` (an ILP
/// solve) sets the deadline every round shares.
pub fn full_cover(
    rows: &[BitSet],
    poses: usize,
    known: Vec<usize>,
    at_least: usize,
    how: Solve,
) -> RowGenerated {
    full_cover_in_rounds(rows, poses, known, at_least, how, FIRST_ROWS, ROWS_PER_ROUND)
}

/// [`full_cover`] with the first subset's size and the rows added per round given (tests use
/// small ones to make many rounds).
pub(crate) fn full_cover_in_rounds(
    rows: &[BitSet],
    poses: usize,
    known: Vec<usize>,
    at_least: usize,
    how: Solve,
    first_rows: usize,
    rows_per_round: usize,
) -> RowGenerated {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by_key(|&r| rows[r].count());
    let mut modelled = vec![false; rows.len()];
    let mut subset: Vec<usize> = order[..first_rows.min(rows.len())].to_vec();
    for &r in &subset {
        modelled[r] = true;
    }
    let mut state = Rounds {
        best: known,
        lower: at_least.max(1),
        solved_rounds: 0,
    };
    loop {
        if state.best.len() <= state.lower {
            return state.end(true, subset.len());
        }
        let sub: Vec<BitSet> = subset.iter().map(|&r| rows[r].clone()).collect();
        let how = how.fewer_than(state.best.len(), state.lower);
        let found = match ilp::full_cover_search(&sub, poses, how) {
            Some(Search::NoneFewer) => return state.end(true, subset.len()),
            Some(Search::Found(o)) if covers(&sub, &o.chosen) => o,
            // The time limit, with no cover of the subset below the best known.
            _ => return state.end(false, subset.len()),
        };
        state.solved_rounds += 1;
        let chosen = BitSet::from_indices(poses, found.chosen.iter().copied());
        let uncovered: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&r| !modelled[r] && rows[r].count_and(&chosen) == 0)
            .collect();
        let mut completed = found.chosen.clone();
        if !uncovered.is_empty() {
            let missed: Vec<BitSet> = uncovered.iter().map(|&r| rows[r].clone()).collect();
            completed.extend(greedy(&missed, poses));
        }
        if completed.len() < state.best.len() {
            state.best = completed;
        }
        if !found.optimal {
            // Stopped by the time limit with a cover of the subset: the deadline has passed.
            let bound = (found.dual_bound - 1e-6).ceil().max(0.0) as usize;
            state.lower = state.lower.max(bound);
            return state.end(false, subset.len());
        }
        state.lower = state.lower.max(found.chosen.len());
        if uncovered.is_empty() {
            return state.end(true, subset.len());
        }
        for &r in uncovered.iter().take(rows_per_round) {
            modelled[r] = true;
            subset.push(r);
        }
    }
}

/// What the rounds have so far: the best full cover, the highest proven lower bound, and
/// how many subsets were solved.
struct Rounds {
    best: Vec<usize>,
    lower: usize,
    solved_rounds: usize,
}

impl Rounds {
    fn end(self, optimal: bool, modelled_rows: usize) -> RowGenerated {
        let mut chosen = self.best;
        chosen.sort_unstable();
        RowGenerated {
            lower_bound: if optimal { chosen.len() } else { self.lower },
            chosen,
            optimal,
            modelled_rows,
            solved_rounds: self.solved_rounds,
        }
    }
}

fn covers(rows: &[BitSet], chosen: &[usize]) -> bool {
    !chosen.is_empty() && rows.iter().all(|r| chosen.iter().any(|&p| r.get(p)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::tests::{cap_covers, rows_and_optimum};

    /// Small subsets and rounds, so that each cover takes many rounds: every cover is optimal
    /// against exhaustive search, whatever the cover it starts from, and covers every row.
    #[test]
    fn covers_built_in_many_rounds_are_optimal_against_exhaustive_search() {
        let mut rounds = 0;
        for (trial, m) in cap_covers(60).iter().enumerate() {
            let (rows, best) = rows_and_optimum(m);
            let n = m.pose_count();
            for (first, per_round) in [(3, 1), (10, 4)] {
                // From greedy's cover, and from every pose: the optimum either way.
                for known in [greedy(&rows, n), (0..n).collect()] {
                    let out = full_cover_in_rounds(&rows, n, known, 1, Solve::ilp(60.0), first, per_round);
                    assert!(out.optimal, "trial {trial}");
                    assert_eq!(out.chosen.len(), best, "trial {trial}: rows {first}+{per_round}");
                    assert_eq!(out.lower_bound, best);
                    assert!(covers(&rows, &out.chosen), "trial {trial}");
                    rounds += out.solved_rounds;
                }
            }
        }
        assert!(rounds > 60 * 4 * 3, "many rounds each: {rounds}");
    }

    /// A proven bound equal to the known cover's size needs no solve.
    #[test]
    fn a_known_cover_at_the_proven_bound_is_optimal_without_a_solve() {
        let m = &cap_covers(1)[0];
        let (rows, _) = rows_and_optimum(m);
        let n = m.pose_count();
        let known = greedy(&rows, n);
        let out = full_cover(&rows, n, known.clone(), known.len(), Solve::ilp(60.0));
        assert!(out.optimal && out.solved_rounds == 0);
        let mut sorted = known;
        sorted.sort_unstable();
        assert_eq!(out.chosen, sorted);
        assert_eq!(out.lower_bound, sorted.len());
    }
}
