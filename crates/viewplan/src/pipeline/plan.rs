//! A finished plan (design §8): every stage's result, the poses in visiting order, and what
//! each pose adds — the one place the coverage after each pose is computed, for plan.json,
//! the report and the coverage mesh alike.

use super::{CheckedCandidates, PlanOptions, StageTimes};
use crate::bitset::BitSet;
use crate::cover::CoverSolution;
use crate::global::GlobalReport;
use crate::motion::TourMoves;
use crate::reachable::ReachableSurface;
use crate::refine::Refinement;
use crate::scene::Scene;
use crate::tour::Tour;
use crate::visibility::Coverage;

/// A finished plan: every stage's result.
pub struct Plan {
    pub candidates: CheckedCandidates,
    pub refinement: Refinement,
    pub cover: CoverSolution,
    /// Indices into the refined pool, in visiting order.
    pub visiting_order: Vec<usize>,
    pub tour: Tour,
    /// The tour's moves, checked, planned around obstacles and timed (design §8b).
    pub moves: TourMoves,
    /// The cell's reachable surface, when it was estimated.
    pub reachable: Option<ReachableSurface>,
    /// What the global method did, when it ran.
    pub global: Option<GlobalReport>,
    pub options: PlanOptions,
    pub times: StageTimes,
}

/// One pose of the plan in visiting order, with what it adds.
#[derive(Clone, Debug)]
pub struct PlanStep {
    /// Index in the refined pool.
    pub pool_index: usize,
    /// The inspectable faces this pose sees.
    pub seen: BitSet,
    /// How many of them no earlier pose of the tour saw.
    pub newly_seen: usize,
    /// Coverage of the poses up to and including this one.
    pub coverage_after: Coverage,
}

impl Plan {
    pub fn scene(&self) -> &Scene {
        &self.candidates.scene
    }

    /// The poses in visiting order with what each sees, adds and leaves covered.
    pub fn steps(&self) -> Vec<PlanStep> {
        let s = &self.scene().inspectable;
        let pool = &self.refinement.pool.visibility;
        let mut acc = BitSet::new(pool.face_count());
        self.visiting_order
            .iter()
            .map(|&k| {
                let mut seen = pool.column(k).clone();
                seen.intersect_with(&s.mask);
                let mut new = seen.clone();
                new.subtract(&acc);
                acc.union_with(&seen);
                PlanStep {
                    pool_index: k,
                    newly_seen: new.count(),
                    coverage_after: s.coverage(&acc),
                    seen,
                }
            })
            .collect()
    }

    /// Faces seen by the plan's poses.
    pub fn covered(&self) -> BitSet {
        self.refinement.pool.visibility.union(&self.visiting_order)
    }

    pub fn coverage(&self) -> Coverage {
        self.scene().inspectable.coverage(&self.covered())
    }

    /// Coverage of the cell's reachable surface (what any plan here can see at best), when
    /// it was estimated. Faces the plan sees outside the estimate count as reachable too.
    pub fn coverage_of_reachable(&self) -> Option<Coverage> {
        let r = self.reachable.as_ref()?;
        let covered = self.covered();
        let mut reach = r.faces.clone();
        reach.union_with(&covered);
        Some(self.scene().inspectable.restricted_to(&reach).coverage(&covered))
    }

    /// Steps (from 1, in visiting order) of the poses whose incoming move is blocked.
    pub fn unreachable_steps(&self) -> Vec<usize> {
        self.moves
            .unreachable
            .iter()
            .filter_map(|&c| self.tour.order.iter().position(|&o| o == c))
            .map(|p| p + 1)
            .collect()
    }

    /// Per face, how many chosen poses see it.
    pub fn face_hits(&self) -> Vec<u32> {
        self.refinement.pool.visibility.face_hits(&self.visiting_order)
    }
}
