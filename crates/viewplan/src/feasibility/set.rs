//! The split of the candidates into the feasible set `Φ` and the unfeasible set `Υ`, with each
//! candidate's verdict and the visibility columns the later stages start from.

use super::checker::CandidateCheck;
use super::reason::Reason;
use crate::bitset::BitSet;
use crate::visibility::VisibilityMatrix;

/// `Φ`, `Υ` and the visibility matrix of the candidates.
#[derive(Clone, Debug)]
pub struct FeasibleSet {
    pub checks: Vec<CandidateCheck>,
    /// `Φ`: indices of the feasible candidates.
    pub feasible: Vec<usize>,
    /// `Υ`: indices of the unfeasible ones.
    pub unfeasible: Vec<usize>,
    /// Column `j`: achieved visibility for `j ∈ Φ`, `c(q_j)` of the ideal candidate for `j ∈ Υ`.
    pub visibility: VisibilityMatrix,
}

impl FeasibleSet {
    /// How many unfeasible candidates there are for each reason.
    pub fn count(&self, reason: Reason) -> usize {
        self.unfeasible
            .iter()
            .filter(|&&j| self.checks[j].reason == Some(reason))
            .count()
    }

    /// Faces seen by the feasible candidates together.
    pub fn feasible_union(&self) -> BitSet {
        self.visibility.union(&self.feasible)
    }
}
