//! The feasibility check (design §5): can the robot reach a candidate — inside its limits,
//! within 2° of the wanted viewing direction, seeing its sample point, free of collisions?
//!
//! The column of a feasible candidate is computed from the *achieved* pose `h(q_j)` with the
//! cell's occluders placed at `q_j` — never from the ideal candidate. The column of an
//! unfeasible candidate is `c(q_j)`: what the ideal, unreachable candidate would have seen
//! from the object alone (the reference that refinement tries to keep, eq. 10).

use rayon::prelude::*;
use serde::Serialize;

use super::reason::Reason;
use super::set::FeasibleSet;
use crate::bitset::BitSet;
use crate::candidates::Candidate;
use crate::cell::CellModel;
use crate::geometry::Pose;
use crate::kinematics::{fit_view, ik_seeds, ViewFit, ViewTarget};
use crate::visibility::{Visibility, VisibilityMatrix};

/// Tolerances and effort of the feasibility check.
#[derive(Clone, Copy, Debug)]
pub struct FeasibilityOptions {
    /// Largest accepted viewing-direction error, radians (design §5: 2°).
    pub max_direction_error: f64,
    /// Seeded random IK starts besides the box centre, corners and home.
    pub random_seeds: usize,
    pub seed: u64,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        FeasibilityOptions {
            max_direction_error: 2f64.to_radians(),
            random_seeds: 4,
            seed: 0,
        }
    }
}

/// The verdict on one candidate.
#[derive(Clone, Debug, Serialize)]
pub struct CandidateCheck {
    pub feasible: bool,
    pub reason: Option<Reason>,
    /// `q_j`: the bounded solution if feasible, the unbounded one otherwise (for BC).
    pub q: Vec<f64>,
    /// Best bounded fit.
    pub bounded: ViewFit,
    /// Best unbounded fit.
    pub unbounded: ViewFit,
    /// The colliding pair, for `collision`.
    pub collision: Option<(String, String)>,
    /// Achieved `H_O_C` at `q` (the ideal one is the candidate's own).
    #[serde(skip)]
    pub achieved: Pose,
}

/// The feasibility checker: a cell, the part's visibility, and tolerances.
pub struct FeasibilityChecker<'a> {
    pub cell: &'a CellModel,
    pub visibility: &'a Visibility,
    pub options: FeasibilityOptions,
}

impl FeasibilityChecker<'_> {
    /// Is `q` a usable configuration: inside the limits and collision-free?
    pub fn valid(&self, q: &[f64]) -> bool {
        self.cell.chain().within_limits(q) && self.cell.collision(q).is_none()
    }

    /// The faces seen from configuration `q`, with the cell's occluders placed at `q`.
    pub fn column_at(&self, q: &[f64]) -> BitSet {
        self.visibility
            .column(&self.cell.camera_in_object(q), &self.cell.occluders(q))
    }

    /// Checks one candidate (deterministic: seeds depend only on the options and `index`).
    pub fn check(&self, index: usize, c: &Candidate) -> CandidateCheck {
        let target = ViewTarget {
            point: c.sample.point(),
            heading: nalgebra::Unit::new_normalize(-c.sample.normal()),
            standoff: c.standoff,
        };
        self.check_view(index, &target, &c.sample.normal())
    }

    /// Checks a view of `target.point`, a point of a face with normal `face_normal`, along
    /// `target.heading` (for a candidate of design §4 the heading is the reversed normal; an
    /// aimed view may look at the face obliquely). Deterministic like [`Self::check`].
    pub fn check_view(
        &self,
        index: usize,
        target: &ViewTarget,
        face_normal: &nalgebra::Vector3<f64>,
    ) -> CandidateCheck {
        let chain = self.cell.chain();
        let limits = chain.limits();
        let target = *target;
        let fk = |q: &[f64]| self.cell.camera_in_object(q);
        let seeds = ik_seeds(
            &limits,
            std::slice::from_ref(&self.cell.cell.home),
            self.options.random_seeds,
            self.options
                .seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(index as u64),
        );
        let bounded = fit_view(&fk, &target, &seeds, Some(&limits));
        let unbounded = fit_view(&fk, &target, &seeds, None);
        let tol = self.options.max_direction_error;
        let best_b = bounded[0].clone();
        let best_u = unbounded[0].clone();
        let unfeasible = |reason, collision| CandidateCheck {
            feasible: false,
            reason: Some(reason),
            q: best_u.q.clone(),
            achieved: fk(&best_u.q),
            bounded: best_b.clone(),
            unbounded: best_u.clone(),
            collision,
        };
        let within: Vec<&ViewFit> = bounded.iter().filter(|f| f.direction_error <= tol).collect();
        if within.is_empty() {
            let reason = if unbounded.iter().any(|f| f.direction_error <= tol) {
                Reason::JointLimit
            } else {
                Reason::IkResidual
            };
            return unfeasible(reason, None);
        }
        // Of the bounded fits within tolerance (best first), the first that is collision-free
        // and sees its sample point.
        let point = target.point;
        let normal = *face_normal;
        let mut first_collision = None;
        let mut any_free = false;
        for f in within {
            if let Some(pair) = self.cell.collision(&f.q) {
                first_collision.get_or_insert(pair);
                continue;
            }
            any_free = true;
            let pose = fk(&f.q);
            if self
                .visibility
                .point_visible(&point, &normal, &pose, &self.cell.occluders(&f.q))
            {
                return CandidateCheck {
                    feasible: true,
                    reason: None,
                    q: f.q.clone(),
                    achieved: pose,
                    bounded: f.clone(),
                    unbounded: best_u,
                    collision: None,
                };
            }
        }
        if any_free {
            unfeasible(Reason::TargetNotVisible, None)
        } else {
            unfeasible(Reason::Collision, first_collision)
        }
    }

    /// Checks every candidate (parallel, same result at any thread count) and builds the
    /// visibility columns.
    pub fn check_all(&self, candidates: &[Candidate]) -> FeasibleSet {
        let checks: Vec<CandidateCheck> = candidates
            .par_iter()
            .enumerate()
            .map(|(j, c)| self.check(j, c))
            .collect();
        let columns: Vec<BitSet> = checks
            .par_iter()
            .zip(candidates.par_iter())
            .map(|(k, c)| {
                if k.feasible {
                    self.column_at(&k.q)
                } else {
                    self.visibility.column(&c.camera_in_object, &[])
                }
            })
            .collect();
        let feasible = (0..checks.len()).filter(|&j| checks[j].feasible).collect();
        let unfeasible = (0..checks.len()).filter(|&j| !checks[j].feasible).collect();
        FeasibleSet {
            checks,
            feasible,
            unfeasible,
            visibility: VisibilityMatrix::from_columns(self.visibility.face_count(), columns),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::candidates::{generate, CandidateOptions};
    use crate::cell::Cell;
    use crate::sensor::Sensor;
    use crate::surface::Surface;
    use crate::test_support::{at_one_and_two_threads, example_surface};
    use rand::{Rng, SeedableRng};

    fn gear() -> Surface {
        example_surface("gear")
    }

    #[test]
    fn default_cell_ik_round_trip() {
        let s = gear();
        let model = CellModel::new(Cell::default_stage(), &s).unwrap();
        let limits = model.chain().limits();
        let fk = |q: &[f64]| model.camera_in_object(q);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for trial in 0..20 {
            let q: Vec<f64> = limits.iter().map(|[lo, hi]| rng.random_range(*lo..*hi)).collect();
            let pose = fk(&q);
            let target = ViewTarget::of_pose(&pose, 0.525);
            let seeds = ik_seeds(&limits, &[vec![0.0; 3]], 4, trial);
            let best = &fit_view(&fk, &target, &seeds, Some(&limits))[0];
            assert!(
                best.direction_error.to_degrees() < 0.01,
                "trial {trial}: {best:?}"
            );
            assert!(best.position_error < 1e-6, "trial {trial}: {best:?}");
        }
    }

    #[test]
    fn split_is_complete_and_columns_come_from_achieved_poses() {
        let s = gear();
        let sensor = Sensor::default();
        let vis = Visibility::new(&s, &sensor);
        let model = CellModel::new(Cell::default_stage(), &s).unwrap();
        let cands = generate(
            &s,
            &CandidateOptions {
                count: 30,
                standoff: sensor.standoff(),
                seed: 2,
                oversampling: 20,
            },
        );
        let checker = FeasibilityChecker {
            cell: &model,
            visibility: &vis,
            options: FeasibilityOptions::default(),
        };
        let set = checker.check_all(&cands);
        assert_eq!(set.feasible.len() + set.unfeasible.len(), 30);
        assert!(!set.feasible.is_empty(), "the stage reaches some gear candidates");
        assert!(
            !set.unfeasible.is_empty(),
            "the underside-facing candidates are out of reach"
        );
        for &j in &set.feasible {
            let k = &set.checks[j];
            assert!(model.chain().within_limits(&k.q));
            assert!(k.bounded.direction_error <= 2f64.to_radians());
            assert_eq!(model.collision(&k.q), None);
            // The stored column is the achieved pose's, with occluders — recomputed here.
            let col = vis.column(&model.camera_in_object(&k.q), &model.occluders(&k.q));
            assert_eq!(&col, set.visibility.column(j));
            assert!(
                col.get(cands[j].sample.face)
                    || vis.point_visible(
                        &cands[j].sample.point(),
                        &cands[j].sample.normal(),
                        &k.achieved,
                        &model.occluders(&k.q)
                    )
            );
        }
        let mut joint_limit = 0;
        for &j in &set.unfeasible {
            assert_eq!(
                set.visibility.column(j),
                &vis.column(&cands[j].camera_in_object, &[])
            );
            // The reason follows the design's rule: `joint_limit` when the unbounded fit meets
            // the 2° tolerance outside the limits but no bounded fit does, `ik_residual` when
            // not even the unbounded fit does. `q_j` is the unbounded solution either way.
            let k = &set.checks[j];
            let tol = 2f64.to_radians();
            assert_eq!(k.q, k.unbounded.q);
            match k.reason {
                Some(Reason::JointLimit) => {
                    joint_limit += 1;
                    assert!(k.unbounded.direction_error <= tol, "{j}: {:?}", k.unbounded);
                    assert!(!model.chain().within_limits(&k.q), "{j}: {:?}", k.q);
                    assert!(k.bounded.direction_error > tol, "{j}: {:?}", k.bounded);
                }
                Some(Reason::IkResidual) => assert!(k.unbounded.direction_error > tol),
                _ => {}
            }
        }
        assert!(joint_limit > 0, "the gear has candidates beyond the pitch limits");
        // The same split with one thread.
        let (one, _) = at_one_and_two_threads(|| checker.check_all(&cands));
        assert_eq!(one.feasible, set.feasible);
        assert_eq!(one.visibility, set.visibility);
    }
}
