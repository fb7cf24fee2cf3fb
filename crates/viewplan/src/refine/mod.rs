//! Refinement of the unfeasible candidates (design §6, eqs. 10–15b): one entry point, three
//! methods, each in its own file.
//!
//! - [`bc`], box constraints: `w = clamp(q_j, q_lo, q_hi)`, used as is; a clamped pose that
//!   collides is dropped (and counted).
//! - [`ws`], workspace sampling: ignore the candidates; `N` collision-free configurations
//!   drawn uniformly in the limit box (rejection sampling, seeded).
//! - [`bo`], Bayesian optimisation (the paper's method): for each `j ∈ Υ` in index order,
//!   `q_j* = argmax F(w)` over the limit box with the [`mod@objective`] of eq. 15b; after each
//!   solve column `j` becomes `c(q_j*)` and `j` joins `Φ`, so later poses aim at what is still
//!   missing. The optimiser is [`crate::optim`].
//!
//! Refiners take the scene, the feasible set and their options — never the pipeline.

pub mod bc;
pub mod bo;
pub mod objective;
pub mod pool;
pub mod ws;

use std::time::Instant;

use serde::Serialize;

use crate::bitset::BitSet;
use crate::error::Error;
use crate::feasibility::{FeasibleSet, Reason};
use crate::optim::BoOptions;
use crate::scene::Scene;
use crate::visibility::{Coverage, InspectableSet};

pub use objective::{objective, reference_faces, uncovered_faces, Objective, ObjectiveWeights, COLLIDING};
pub use pool::{PoseOrigin, PosePool, RefinedPose};

/// A refinement method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Box constraints: clamp to the limits.
    Bc,
    /// Workspace sampling: random collision-free configurations.
    Ws,
    /// Bayesian optimisation of eq. 15b.
    Bo,
    /// The pose set optimised as a whole (design §6, global; the `global` module). The
    /// refinement stage passes `Φ` on unrefined; the global stage builds the pool from it.
    Global,
}

impl Method {
    /// The paper's three methods (Table I).
    pub const PAPER: [Method; 3] = [Method::Bc, Method::Ws, Method::Bo];

    pub fn name(self) -> &'static str {
        match self {
            Method::Bc => "bc",
            Method::Ws => "ws",
            Method::Bo => "bo",
            Method::Global => "global",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of [`refine`].
#[derive(Clone, Copy, Debug)]
pub struct RefineOptions {
    pub method: Method,
    pub weights: ObjectiveWeights,
    /// BO's budget and domain reduction (its seed is derived per pose from `seed`).
    pub bo: BoOptions,
    /// WS: number of configurations (`None`: as many as candidates).
    pub ws_count: Option<usize>,
    pub seed: u64,
    /// BO: also probe the best bounded IK fit right after the BC point.
    pub probe_bounded_fit: bool,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            method: Method::Global,
            weights: ObjectiveWeights::default(),
            bo: BoOptions::default(),
            ws_count: None,
            seed: 0,
            probe_bounded_fit: true,
        }
    }
}

impl RefineOptions {
    /// Checks the weights of eq. 15b: finite and ≥ 0, with `ε > 0` so `1/(F1 + ε)` stays finite.
    pub fn validate(&self) -> Result<(), Error> {
        let w = &self.weights;
        for (name, v) in [
            ("objective weight a", w.a),
            ("objective weight b", w.b),
            ("objective epsilon", w.epsilon),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be a finite number ≥ 0, got {v}"),
                ));
            }
        }
        if w.epsilon <= 0.0 {
            return Err(Error::invalid(
                "objective epsilon",
                format!("must be positive (it keeps 1/(F1 + ε) finite), got {}", w.epsilon),
            ));
        }
        if self.bo.refit_every == 0 {
            return Err(Error::invalid(
                "GP refit interval",
                "must be at least 1 (1 refits the hyperparameters at every step), got 0",
            ));
        }
        if self.ws_count == Some(0) {
            return Err(Error::invalid("workspace samples", "must be at least 1, got 0"));
        }
        Ok(())
    }
}

/// The refined set and how it was obtained.
#[derive(Clone, Debug)]
pub struct Refinement {
    pub method: Method,
    pub pool: PosePool,
    pub refined: Vec<RefinedPose>,
    /// BC: clamped poses that collide. BO: poses with no collision-free evaluation.
    pub dropped: usize,
    /// WS: configurations drawn, including rejected ones.
    pub ws_draws: usize,
    pub objective_evaluations: usize,
    /// BO: time spent evaluating the objective (the rest is the optimiser's own overhead).
    pub objective_seconds: f64,
    pub seconds: f64,
}

impl Refinement {
    /// Union coverage of the refined set.
    pub fn coverage(&self, set: &InspectableSet) -> Coverage {
        set.coverage(&self.pool.visibility.union_all())
    }
}

/// Refines the unfeasible candidates of `set` with `opts.method`; `on_pose` is called after
/// each refined BO pose (for progress).
pub fn refine(
    scene: &Scene,
    set: &FeasibleSet,
    opts: &RefineOptions,
    on_pose: &(dyn Fn() + Sync),
) -> Refinement {
    let t0 = Instant::now();
    let mut r = match opts.method {
        Method::Bc => bc::refine(scene, set, opts),
        Method::Ws => ws::refine(scene, set.checks.len(), opts),
        Method::Bo => bo::refine(scene, set, opts, on_pose),
        Method::Global => GrowingPool::new(scene, set).finish(Method::Global, 0.0),
    };
    r.seconds = t0.elapsed().as_secs_f64();
    r
}

/// What BC and BO build up candidate by candidate, in index order: the pool (`Φ` first), the
/// reports, and the faces covered so far (F3 of eq. 15b aims at what is still missing).
pub(crate) struct GrowingPool<'a> {
    scene: &'a Scene,
    set: &'a FeasibleSet,
    pub(crate) pool: PosePool,
    pub(crate) refined: Vec<RefinedPose>,
    pub(crate) dropped: usize,
    pub(crate) evaluations: usize,
    covered: BitSet,
}

impl<'a> GrowingPool<'a> {
    /// Starts from the feasible candidates `Φ` as checked.
    pub(crate) fn new(scene: &'a Scene, set: &'a FeasibleSet) -> Self {
        let mut pool = PosePool::new(scene.surface.face_count());
        for &j in &set.feasible {
            let q = set.checks[j].q.clone();
            pool.push(
                q.clone(),
                scene.model.camera_in_object(&q),
                PoseOrigin::Feasible(j),
                set.visibility.column(j).clone(),
            );
        }
        let covered = pool.visibility.union_all();
        GrowingPool {
            scene,
            set,
            pool,
            refined: Vec::new(),
            dropped: 0,
            evaluations: 0,
            covered,
        }
    }

    /// For unfeasible candidate `j`: the reference faces of `F1` and the uncovered faces of
    /// `F3`, as they stand now.
    pub(crate) fn targets(&self, j: usize) -> (BitSet, BitSet) {
        let s = &self.scene.inspectable;
        (
            reference_faces(self.set.visibility.column(j), s),
            uncovered_faces(&self.covered, s),
        )
    }

    /// Records the report on a candidate and, when it yields a collision-free pose, adds
    /// that pose (with `origin`) and its column; otherwise counts it as dropped.
    pub(crate) fn record(&mut self, report: RefinedPose, origin: PoseOrigin, column: Option<BitSet>) {
        self.evaluations += report.evaluations;
        let q = report.q.clone();
        self.refined.push(report);
        match column {
            Some(c) => {
                self.covered.union_with(&c);
                let pose = self.scene.model.camera_in_object(&q);
                self.pool.push(q, pose, origin, c);
            }
            None => self.dropped += 1,
        }
    }

    /// The reason recorded for an unfeasible candidate.
    pub(crate) fn reason(&self, j: usize) -> Reason {
        self.set.checks[j].reason.unwrap_or(Reason::IkResidual)
    }

    pub(crate) fn finish(self, method: Method, objective_seconds: f64) -> Refinement {
        Refinement {
            method,
            pool: self.pool,
            refined: self.refined,
            dropped: self.dropped,
            ws_draws: 0,
            objective_evaluations: self.evaluations,
            objective_seconds,
            seconds: 0.0,
        }
    }
}
