//! The full cover's ILP (design §7) by row generation: HiGHS solves the cover of a subset of
//! the rows — first those that bind the LP's optimum and those seen by the fewest poses — and
//! the rows its solution leaves uncovered join the subset, until a solution covers every row.
//!
//! Why: on the rabbit's WS-1000 covers (seeds 0–4: 7 000–9 300 rows after reduction × 1 000
//! poses, LP bounds 15.2–17.1, a 30 s stage limit) the ILP over every row proved one seed of
//! five, at 27.5 s, and stopped at its limit on the others (seed 3 at 21 poses where 19 is
//! optimal). About 110 rows carry the LP's nonzero duals, and their cover alone needs 17
//! poses where 18 is optimal (seed 0) and 18, the optimum (seed 2); fewer than 800 rows decide
//! the optimum, and HiGHS proves a bound over them far sooner. Row generation proved seeds
//! 1–4 in 8.5–17.7 s (19 poses for seed 3) and stopped seed 0 at its limit with 19 poses and
//! a proven bound of 18.
//!
//! Why it is exact: a cover of a subset of the rows is a relaxation, so its optimum bounds
//! the full cover's from below; a subset's optimal cover that covers every row is therefore
//! optimal. Each subset's ILP is asked only for covers of fewer poses than the best full
//! cover known ([`ilp::Solve::fewer_than`]: a cutoff, not a start solution) and stops at the
//! first cover meeting the lower bound already proven. When HiGHS proves no cover of a subset
//! is smaller than the best known full cover, that one is optimal. Each subset's cover becomes
//! a full cover by one pose swapped ([`repair::swap_to_cover`]: at the proven bound, that ends
//! the search a round early) or by greedy's poses for the rows it misses: the best of these
//! (or greedy's) is what a stage stopped by its time limit returns, with the highest lower
//! bound proven.

use crate::bitset::BitSet;

use super::greedy::greedy;
use super::ilp::{self, Search, Solve};
use super::repair;
use super::{covers, poses_at_least};

/// Rows seen by the fewest poses in the first subset (with the LP's binding rows): on the
/// rabbit's WS-1000 covers, these 300 alone were solved in 0.05 s and left 2 000–2 600 rows
/// uncovered; starting from 600 or adding 300 at a time ended with models of 1 000–1 800 rows
/// and longer proofs.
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
    /// Subsets whose cover HiGHS found (0: the cover is `known`, not improved or proven).
    pub solved_rounds: usize,
}

/// What is known before the rounds start.
pub struct Start<'a> {
    /// A cover of every row.
    pub known: Vec<usize>,
    /// A proven lower bound on the number of poses (e.g. the LP bound rounded up).
    pub at_least: usize,
    /// Rows to model from the start (e.g. those with a nonzero dual at the LP's optimum).
    pub binding: &'a [usize],
}

/// The fewest of `poses` poses that cover every row, from what `start` knows; `how` (an ILP
/// solve) sets the deadline every round shares.
pub fn full_cover(rows: &[BitSet], poses: usize, start: Start, how: Solve) -> RowGenerated {
    full_cover_in_rounds(rows, poses, start, how, FIRST_ROWS, ROWS_PER_ROUND)
}

/// [`full_cover`] with the first subset's size and the rows added per round given (tests use
/// small ones to make many rounds).
pub(crate) fn full_cover_in_rounds(
    rows: &[BitSet],
    poses: usize,
    start: Start,
    how: Solve,
    first_rows: usize,
    rows_per_round: usize,
) -> RowGenerated {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by_key(|&r| rows[r].count());
    let mut modelled = vec![false; rows.len()];
    let mut subset: Vec<usize> = Vec::new();
    for &r in start.binding.iter().chain(&order[..first_rows.min(rows.len())]) {
        if !modelled[r] {
            modelled[r] = true;
            subset.push(r);
        }
    }
    let mut state = Rounds {
        best: start.known,
        lower: start.at_least.max(1),
        solved_rounds: 0,
    };
    loop {
        if state.best.len() <= state.lower {
            return state.end(true);
        }
        let sub: Vec<BitSet> = subset.iter().map(|&r| rows[r].clone()).collect();
        let how = how.fewer_than(state.best.len(), state.lower);
        let found = match ilp::full_cover_search(&sub, poses, how) {
            Some(Search::NoneFewer) => return state.end(true),
            Some(Search::Found(o)) if !o.chosen.is_empty() && covers(&sub, &o.chosen) => o,
            // The time limit, with no cover of the subset below the best known.
            _ => return state.end(false),
        };
        state.solved_rounds += 1;
        let chosen = BitSet::from_indices(poses, found.chosen.iter().copied());
        let uncovered: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&r| !modelled[r] && rows[r].count_and(&chosen) == 0)
            .collect();
        // A full cover from this round's: one pose swapped, or else greedy's poses for the
        // rows it misses, less any pose the result does not need.
        let completed = if uncovered.is_empty() {
            found.chosen.clone()
        } else if let Some(swapped) = repair::swap_to_cover(rows, &found.chosen, poses) {
            swapped
        } else {
            let missed: Vec<BitSet> = uncovered.iter().map(|&r| rows[r].clone()).collect();
            let mut completed = found.chosen.clone();
            completed.extend(greedy(&missed, poses));
            repair::without_redundant(rows, &completed, poses)
        };
        if completed.len() < state.best.len() {
            state.best = completed;
        }
        if !found.optimal {
            // Stopped by the time limit with a cover of the subset: the deadline has passed.
            state.lower = state.lower.max(poses_at_least(found.dual_bound));
            return state.end(false);
        }
        state.lower = state.lower.max(found.chosen.len());
        if uncovered.is_empty() {
            return state.end(true);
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
    fn end(self, optimal: bool) -> RowGenerated {
        let mut chosen = self.best;
        chosen.sort_unstable();
        RowGenerated {
            lower_bound: if optimal { chosen.len() } else { self.lower },
            chosen,
            optimal,
            solved_rounds: self.solved_rounds,
        }
    }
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
            // With and without rows modelled from the start (every seventh here).
            let some: Vec<usize> = (0..rows.len()).step_by(7).collect();
            for (first, per_round, binding) in [(3, 1, &[][..]), (10, 4, &[][..]), (2, 3, &some[..])] {
                // From greedy's cover, and from every pose: the optimum either way.
                for known in [greedy(&rows, n), (0..n).collect()] {
                    let start = Start {
                        known,
                        at_least: 1,
                        binding,
                    };
                    let out = full_cover_in_rounds(&rows, n, start, Solve::ilp(60.0), first, per_round);
                    assert!(out.optimal, "trial {trial}");
                    assert_eq!(out.chosen.len(), best, "trial {trial}: rows {first}+{per_round}");
                    assert_eq!(out.lower_bound, best);
                    assert!(covers(&rows, &out.chosen), "trial {trial}");
                    rounds += out.solved_rounds;
                }
            }
        }
        assert!(rounds > 60 * 6 * 3, "many rounds each: {rounds}");
    }

    /// A proven bound equal to the known cover's size needs no solve.
    #[test]
    fn a_known_cover_at_the_proven_bound_is_optimal_without_a_solve() {
        let m = &cap_covers(1)[0];
        let (rows, _) = rows_and_optimum(m);
        let n = m.pose_count();
        let known = greedy(&rows, n);
        let start = Start {
            known: known.clone(),
            at_least: known.len(),
            binding: &[],
        };
        let out = full_cover(&rows, n, start, Solve::ilp(60.0));
        assert!(out.optimal && out.solved_rounds == 0);
        let mut sorted = known;
        sorted.sort_unstable();
        assert_eq!(out.chosen, sorted);
        assert_eq!(out.lower_bound, sorted.len());
    }
}
