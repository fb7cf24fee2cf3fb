//! What a set cover returns (design §7): the chosen poses, how they were found, and what is
//! known of the optimum — the LP bound, the solver's dual bound and the gap to it.

use serde::Serialize;

use super::WorkingSet;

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
    /// A pool too large for one ILP (see `sifting`): the ILP's cover over the LP's working
    /// set, against the LP bound of the whole pool (see the gap).
    WorkingSet,
    /// A part too large for one ILP (the global method's sample of its faces): the ILP's
    /// cover of the sample fell short over all faces and was completed greedily.
    SampleCompleted,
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
    /// For a pool covered by sifting: its working set (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub working_set: Option<WorkingSet>,
    /// For a cover of a part whose faces the global method modelled by a seeded sample of
    /// this many (a large part; absent otherwise): its ILP ran over the sample. An LP or ILP
    /// bound over a sample bounds no cover of all faces, so none is given: `lp_bound` and
    /// `dual_bound` are 0, `gap` is against 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled_faces: Option<usize>,
    pub seconds: f64,
}

impl CoverSolution {
    /// What is known of the optimum, in words: the LP bound and the gap to it, or, for a cover
    /// over a sample of the faces, that no bound is known.
    pub fn bound_summary(&self) -> String {
        match (self.sampled_faces, self.working_set) {
            (Some(n), _) => format!("over a sample of {n} faces, no bound over all faces"),
            (None, Some(w)) if !w.lp_converged => format!(
                "LP bound {:.2} (from repaired duals, pricing unfinished), gap {:.2} %",
                self.lp_bound,
                100.0 * self.gap
            ),
            _ => format!("LP bound {:.2}, gap {:.2} %", self.lp_bound, 100.0 * self.gap),
        }
    }

    /// No cover yet (status `Empty`), with the model's sizes.
    pub(super) fn unsolved(
        uncoverable: Vec<usize>,
        rows: usize,
        unique_rows: usize,
        reduced_rows: usize,
    ) -> Self {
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
            working_set: None,
            sampled_faces: None,
            seconds: 0.0,
        }
    }
}

/// The fewest poses a cover can have given a lower `bound` on its size (an LP optimum or a
/// solver's dual bound): the size is a whole number, so the bound rounds up — after a
/// tolerance of 1e-6 for the solver's rounding, so that an LP optimum of 16.0000001 still
/// allows 16.
pub(crate) fn poses_at_least(bound: f64) -> usize {
    (bound - 1e-6).ceil().max(0.0) as usize
}

/// `(|chosen| − ⌈bound⌉) / |chosen|` (the bound rounded by [`poses_at_least`]); 0 for an
/// empty cover.
pub(crate) fn gap(chosen: usize, bound: f64) -> f64 {
    let k = chosen as f64;
    let bound = poses_at_least(bound) as f64;
    if k > 0.0 {
        ((k - bound) / k).max(0.0)
    } else {
        0.0
    }
}
