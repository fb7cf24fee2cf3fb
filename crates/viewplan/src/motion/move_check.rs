//! Collision checks of moves (design §8b): a straight joint-space segment is checked at
//! samples so close that no point of any moving body travels more than the resolution
//! between two of them (the [`TravelBound`]), with the same bodies, allowed pairs and
//! clearance as the poses. The resolution is the cell's clearance: two bodies the check
//! keeps at least a clearance apart at every sample can then never touch in between.
//!
//! Conservative advancement, not parry3d's time-of-impact queries: those handle one pair of
//! rigid shapes under a linear or screw motion, while a joint-space move turns every link
//! along its own curve. The travel bound turns the distances at one configuration into a
//! proof that the next stretch of the move is free, so far-apart bodies cost a few checks
//! and close ones are sampled at the resolution.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::travel_bound::TravelBound;
use crate::cell::CellModel;

/// Used as the resolution when a cell's clearance is zero (touching allowed): metres.
pub const MIN_RESOLUTION: f64 = 0.5e-3;

/// The first collision found on a segment.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentCollision {
    /// The colliding configuration.
    pub q: Vec<f64>,
    /// The two bodies, by name.
    pub pair: (String, String),
}

/// Checks configurations and straight segments of a cell with a part placed in it.
pub struct MoveChecker<'a> {
    pub model: &'a CellModel,
    pub bound: TravelBound,
    /// Largest body-point travel between two checked samples, metres.
    pub resolution: f64,
    checks: AtomicUsize,
}

impl<'a> MoveChecker<'a> {
    pub fn new(model: &'a CellModel) -> MoveChecker<'a> {
        MoveChecker {
            bound: TravelBound::new(model),
            resolution: model.cell.clearance.max(MIN_RESOLUTION),
            model,
            checks: AtomicUsize::new(0),
        }
    }

    /// The same checks at `factor` times the resolution: for a planner's exploration, whose
    /// result is then checked at the real resolution.
    pub fn coarser(&self, factor: f64) -> MoveChecker<'a> {
        MoveChecker {
            bound: self.bound.clone(),
            resolution: self.resolution * factor,
            model: self.model,
            checks: AtomicUsize::new(0),
        }
    }

    /// Adds configurations another checker checked on this one's behalf.
    pub fn count(&self, checks: usize) {
        self.checks.fetch_add(checks, Ordering::Relaxed);
    }

    /// Configurations checked so far.
    pub fn checks(&self) -> usize {
        self.checks.load(Ordering::Relaxed)
    }

    /// The colliding pair at `q`, if any.
    pub fn collision(&self, q: &[f64]) -> Option<(String, String)> {
        self.checks.fetch_add(1, Ordering::Relaxed);
        self.model.collision(q)
    }

    /// Intervals the segment `a → b` is cut into: at least one.
    pub fn intervals(&self, a: &[f64], b: &[f64]) -> usize {
        ((self.bound.along(a, b) / self.resolution).ceil() as usize).max(1)
    }

    /// The samples of `a → b` at the resolution, both ends included.
    pub fn samples(&self, a: &[f64], b: &[f64]) -> Vec<Vec<f64>> {
        let n = self.intervals(a, b);
        (0..=n).map(|k| lerp(a, b, k as f64 / n as f64)).collect()
    }

    /// The first collision on `a → b` (both ends included), or `None` when the segment is
    /// free at every sample of [`samples`](Self::samples). Conservative advancement: from a
    /// checked sample the check jumps to the first sample beyond what the bodies' distances
    /// prove free ([`CellModel::safe_advance`], with a 10 % margin for parry's single
    /// precision) — so where bodies are close every sample is checked, and where they are
    /// far apart a few checks prove the whole segment.
    pub fn segment_collision(&self, a: &[f64], b: &[f64]) -> Option<SegmentCollision> {
        self.segment_collision_counted(a, b, &mut 0)
    }

    /// [`segment_collision`](Self::segment_collision), adding the configurations it checks to
    /// `used` (planners keep their own budget this way, whatever runs beside them).
    pub fn segment_collision_counted(
        &self,
        a: &[f64],
        b: &[f64],
        used: &mut usize,
    ) -> Option<SegmentCollision> {
        let travel = self.bound.body_travel(a, b);
        let n = self.intervals(a, b);
        let min_step = 1.0 / n as f64;
        let pairs = self.model.pairs_within_reach(a, &travel);
        // Only grid samples k/n are checked, so every sample of `samples` is either checked
        // or inside a stretch the distances proved free.
        let mut k = 0;
        loop {
            self.checks.fetch_add(1, Ordering::Relaxed);
            *used += 1;
            let s = k as f64 / n as f64;
            let q = lerp(a, b, s);
            match self.model.safe_advance(&q, &pairs, &travel, min_step, 1.0 - s) {
                Err(pair) => return Some(SegmentCollision { q, pair }),
                Ok(_) if k == n => return None,
                Ok(step) => {
                    let proven = ((s + 0.9 * step) * n as f64).floor();
                    let next = if proven.is_finite() {
                        proven as usize + 1
                    } else {
                        n
                    };
                    k = next.max(k + 1).min(n);
                }
            }
        }
    }

    /// Is every sample of `a → b` free?
    pub fn segment_free(&self, a: &[f64], b: &[f64]) -> bool {
        self.segment_collision(a, b).is_none()
    }

    /// The first collision on a path of straight segments.
    pub fn path_collision(&self, path: &[Vec<f64>]) -> Option<SegmentCollision> {
        path.windows(2).find_map(|w| self.segment_collision(&w[0], &w[1]))
    }
}

/// `a + t·(b − a)`.
pub fn lerp(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::test_support::example_surface;

    #[test]
    fn samples_are_dense_enough_and_advancement_skips_free_stretches() {
        let model = CellModel::new(Cell::default_stage(), &example_surface("gear")).unwrap();
        let c = MoveChecker::new(&model);
        let (a, b) = ([0.0, -1.0, 0.2], [0.05, 2.0, -0.3]);
        let s = c.samples(&a, &b);
        for w in s.windows(2) {
            assert!(c.bound.along(&w[0], &w[1]) <= c.resolution * (1.0 + 1e-12));
        }
        // A free segment far from every body: advancement proves it with far fewer checks
        // than there are samples, and each sample is free by the plain check.
        let (a, b) = ([0.0, -1.0, 0.0], [0.0, 1.0, 0.0]);
        let before = c.checks();
        assert!(c.segment_free(&a, &b));
        let used = c.checks() - before;
        let samples = c.samples(&a, &b);
        assert!(
            used < samples.len() / 4,
            "{used} checks for {} samples",
            samples.len()
        );
        assert!(samples.iter().all(|q| model.collision(q).is_none()));
    }
}
