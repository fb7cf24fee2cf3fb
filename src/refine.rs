//! Refinement of the unfeasible candidates (DESIGN.md §6, eqs. 8–15): one interface, three
//! methods.
//!
//! - **BC**, box constraints: `w = clamp(q_j, q_lo, q_hi)`, used as is; a clamped pose that
//!   collides is dropped (and counted).
//! - **WS**, workspace sampling: ignore the candidates; `N` collision-free configurations
//!   drawn uniformly in the limit box (rejection sampling, seeded).
//! - **BO**, Bayesian optimisation (the paper's method): for each `j ∈ Υ` in index order,
//!   `q_j* = argmax F(w)` over the limit box with `F = a·F3 + b·F2 + 1/(F1 + ε)` (eq. 15b):
//!   `F1` the share of the faces the ideal candidate saw that `w` loses (eq. 10's squared norm
//!   over their number), `F2 = COV(w)` (eq. 11), `F3` the share of the still-uncovered
//!   inspectable faces that `w` covers (eqs. 12–14). A colliding `w` scores 0. After each
//!   solve column `j` becomes `c(q_j*)` and `j` joins `Φ`, so later poses aim at what is still
//!   missing. The optimiser is [`crate::bayesopt`]: the BC point first, 5 seeded random
//!   points, 60 EI iterations with domain reduction.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::bayesopt::{maximize, BoOptions};
use crate::feasibility::Reason;
use crate::geometry::Pose;
use crate::plan::CandidateStage;
use crate::visibility::{BitColumn, Coverage, InspectableSet, VisibilityMatrix};

/// A refinement method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Box constraints: clamp to the limits.
    Bc,
    /// Workspace sampling: random collision-free configurations.
    Ws,
    /// Bayesian optimisation of eq. 15b.
    Bo,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Bc => "bc",
            Method::Ws => "ws",
            Method::Bo => "bo",
        })
    }
}

/// Weights of eq. 15b.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ObjectiveWeights {
    /// Weight of `F3` (new coverage).
    pub a: f64,
    /// Weight of `F2` (own coverage).
    pub b: f64,
    /// `ε` in `1/(F1 + ε)`.
    pub epsilon: f64,
}

impl Default for ObjectiveWeights {
    fn default() -> Self {
        ObjectiveWeights {
            a: 1.0,
            b: 1.0,
            epsilon: 1.0,
        }
    }
}

/// The terms of eq. 15b at one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Objective {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f: f64,
    pub collides: bool,
}

/// Eq. 15b's terms for the faces `seen` from `w`, against the ideal candidate's inspectable
/// faces `reference` and the still-uncovered inspectable faces `uncovered`.
pub fn objective(
    seen: &BitColumn,
    reference: &BitColumn,
    uncovered: &BitColumn,
    set: &InspectableSet,
    w: &ObjectiveWeights,
) -> Objective {
    let nref = reference.count();
    // eq. 10: ‖c(q_j) − c(w)‖² over the faces c(q_j) sees = the share of them w loses.
    let f1 = if nref == 0 {
        0.0
    } else {
        (nref - seen.count_and(reference)) as f64 / nref as f64
    };
    let f2 = set.coverage(seen).count;
    let nu = uncovered.count();
    let f3 = if nu == 0 {
        0.0
    } else {
        seen.count_and(uncovered) as f64 / nu as f64
    };
    Objective {
        f1,
        f2,
        f3,
        f: w.a * f3 + w.b * f2 + 1.0 / (f1 + w.epsilon),
        collides: false,
    }
}

/// The value of a colliding configuration: below any feasible one.
pub const COLLIDING: Objective = Objective {
    f1: 1.0,
    f2: 0.0,
    f3: 0.0,
    f: 0.0,
    collides: true,
};

/// Where a pose of the refined set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "candidate")]
pub enum PoseOrigin {
    /// A feasible candidate, as checked.
    Feasible(usize),
    /// An unfeasible candidate clamped to the limits (BC).
    Clamped(usize),
    /// An unfeasible candidate refined by BO.
    Refined(usize),
    /// A random configuration (WS).
    Sampled,
}

/// The configurations that go on to set cover, with their achieved visibility.
#[derive(Clone, Debug)]
pub struct PosePool {
    pub q: Vec<Vec<f64>>,
    pub camera_in_object: Vec<Pose>,
    pub origin: Vec<PoseOrigin>,
    pub visibility: VisibilityMatrix,
}

impl PosePool {
    pub fn len(&self) -> usize {
        self.q.len()
    }
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }
}

/// The report on one refined (BO) or clamped (BC) candidate.
#[derive(Clone, Debug, Serialize)]
pub struct RefinedPose {
    pub candidate: usize,
    pub reason: Reason,
    /// `q_j`, the unbounded IK solution.
    pub start_q: Vec<f64>,
    /// The BC point `clamp(q_j)`.
    pub clamped_q: Vec<f64>,
    /// `q_j*` (the clamped point for BC).
    pub q: Vec<f64>,
    /// The objective at the BC point.
    pub before: Objective,
    /// The objective at `q_j*`.
    pub after: Objective,
    pub evaluations: usize,
    pub colliding_evaluations: usize,
    /// Dropped: it collides (BC) or no collision-free point was found (BO).
    pub dropped: bool,
    pub seconds: f64,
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
            method: Method::Bo,
            weights: ObjectiveWeights::default(),
            bo: BoOptions::default(),
            ws_count: None,
            seed: 0,
            probe_bounded_fit: true,
        }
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

/// Refines the unfeasible candidates of `stage` with `opts.method`.
pub fn refine(stage: &CandidateStage, opts: &RefineOptions) -> Refinement {
    refine_with_progress(stage, opts, &|| {})
}

/// [`refine`], calling `step` after each BO pose.
pub fn refine_with_progress(
    stage: &CandidateStage,
    opts: &RefineOptions,
    step: &(dyn Fn() + Sync),
) -> Refinement {
    let t0 = Instant::now();
    let ws = &stage.workspace;
    let checker = ws.checker(stage.seed);
    let chain = ws.model.chain();
    let limits = chain.limits();
    let faces = ws.surface.face_count();
    let mut pool = PosePool {
        q: Vec::new(),
        camera_in_object: Vec::new(),
        origin: Vec::new(),
        visibility: VisibilityMatrix::new(faces),
    };
    let push = |pool: &mut PosePool, q: Vec<f64>, origin, column: BitColumn| {
        pool.camera_in_object.push(ws.model.camera_in_object(&q));
        pool.q.push(q);
        pool.origin.push(origin);
        pool.visibility.push(column);
    };
    let mut refined = Vec::new();
    let mut dropped = 0;
    let mut evaluations = 0;
    let mut ws_draws = 0;
    let mut objective_seconds = 0.0;
    if opts.method != Method::Ws {
        for &j in &stage.set.feasible {
            push(
                &mut pool,
                stage.set.checks[j].q.clone(),
                PoseOrigin::Feasible(j),
                stage.set.visibility.column(j).clone(),
            );
        }
    }
    match opts.method {
        Method::Bc => {
            // Each clamped pose is independent: in parallel, then in index order.
            let results: Vec<(usize, Vec<f64>, Option<BitColumn>, f64)> = stage
                .set
                .unfeasible
                .par_iter()
                .map(|&j| {
                    let t = Instant::now();
                    let w = chain.clamp(&stage.set.checks[j].q);
                    let col = checker.valid(&w).then(|| checker.column_at(&w));
                    (j, w, col, t.elapsed().as_secs_f64())
                })
                .collect();
            let mut covered = pool.visibility.union_all();
            for (j, w, col, secs) in results {
                let k = &stage.set.checks[j];
                let reference = reference_faces(stage, j);
                let mut uncovered = ws.inspectable.mask.clone();
                uncovered.subtract(&covered);
                let obj = match &col {
                    Some(c) => objective(c, &reference, &uncovered, &ws.inspectable, &opts.weights),
                    None => COLLIDING,
                };
                evaluations += 1;
                refined.push(RefinedPose {
                    candidate: j,
                    reason: k.reason.unwrap_or(Reason::IkResidual),
                    start_q: k.q.clone(),
                    clamped_q: w.clone(),
                    q: w.clone(),
                    before: obj,
                    after: obj,
                    evaluations: 1,
                    colliding_evaluations: usize::from(col.is_none()),
                    dropped: col.is_none(),
                    seconds: secs,
                });
                match col {
                    Some(c) => {
                        covered.union_with(&c);
                        push(&mut pool, w, PoseOrigin::Clamped(j), c);
                    }
                    None => dropped += 1,
                }
            }
        }
        Method::Ws => {
            use rand::{Rng, SeedableRng};
            let n = opts.ws_count.unwrap_or(stage.candidates.len());
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5753_5753);
            let max_draws = 1000 * n.max(1);
            let mut accepted: Vec<Vec<f64>> = Vec::new();
            while accepted.len() < n && ws_draws < max_draws {
                // Draw in batches, check in parallel, accept in draw order (deterministic).
                let batch: Vec<Vec<f64>> = (0..(2 * (n - accepted.len())).max(8))
                    .map(|_| {
                        limits
                            .iter()
                            .map(|[lo, hi]| if hi > lo { rng.random_range(*lo..*hi) } else { *lo })
                            .collect()
                    })
                    .collect();
                ws_draws += batch.len();
                let ok: Vec<bool> = batch.par_iter().map(|q| checker.valid(q)).collect();
                for (q, ok) in batch.into_iter().zip(ok) {
                    if ok && accepted.len() < n {
                        accepted.push(q);
                    }
                }
            }
            let cols: Vec<BitColumn> = accepted.par_iter().map(|q| checker.column_at(q)).collect();
            for (q, c) in accepted.into_iter().zip(cols) {
                push(&mut pool, q, PoseOrigin::Sampled, c);
            }
        }
        Method::Bo => {
            let mut covered = pool.visibility.union_all();
            for &j in &stage.set.unfeasible {
                let t = Instant::now();
                let k = &stage.set.checks[j];
                let reference = reference_faces(stage, j);
                let mut uncovered = ws.inspectable.mask.clone();
                uncovered.subtract(&covered);
                let w0 = chain.clamp(&k.q);
                let mut colliding = 0;
                // The objective of the first evaluation (the BC point, probed first) and the
                // objective and column of the best collision-free one: the optimiser's own
                // evaluations, not recomputed afterwards.
                let mut first_objective: Option<Objective> = None;
                let mut best: Option<(Objective, BitColumn)> = None;
                let objective_time = std::cell::Cell::new(0.0);
                let eval = |w: &[f64]| -> (Objective, Option<BitColumn>) {
                    let t = Instant::now();
                    let out = if !checker.valid(w) {
                        (COLLIDING, None)
                    } else {
                        let col = ws
                            .visibility
                            .column_parallel(&ws.model.camera_in_object(w), &ws.model.occluders(w));
                        (
                            objective(&col, &reference, &uncovered, &ws.inspectable, &opts.weights),
                            Some(col),
                        )
                    };
                    objective_time.set(objective_time.get() + t.elapsed().as_secs_f64());
                    out
                };
                let bo = BoOptions {
                    seed: opts.seed.wrapping_mul(1_000_003).wrapping_add(j as u64),
                    ..opts.bo
                };
                let mut f = |w: &[f64]| {
                    let (o, col) = eval(w);
                    first_objective.get_or_insert(o);
                    if o.collides {
                        colliding += 1;
                    }
                    // Strictly greater, as the optimiser's own best: the same evaluation.
                    if let Some(c) = col {
                        if best.as_ref().is_none_or(|(b, _)| o.f > b.f) {
                            best = Some((o, c));
                        }
                    }
                    o.f
                };
                // First probes: the BC point (the paper's start), then the best bounded IK fit
                // — the closest view the limits allow, which the clamp of the unbounded
                // solution can miss by far on a many-joint arm.
                let mut first = vec![w0.clone()];
                if opts.probe_bounded_fit && k.bounded.q != w0 {
                    first.push(k.bounded.q.clone());
                }
                let r = maximize(&mut f, &limits, &first, &bo);
                evaluations += r.history.len();
                objective_seconds += objective_time.get();
                let before = first_objective.unwrap_or(COLLIDING);
                // A colliding best means no evaluation was collision-free.
                let (after, col) = match best {
                    Some((o, c)) => (o, Some(c)),
                    None => (COLLIDING, None),
                };
                let is_dropped = after.collides;
                refined.push(RefinedPose {
                    candidate: j,
                    reason: k.reason.unwrap_or(Reason::IkResidual),
                    start_q: k.q.clone(),
                    clamped_q: w0,
                    q: r.best_x.clone(),
                    before,
                    after,
                    evaluations: r.history.len(),
                    colliding_evaluations: colliding,
                    dropped: is_dropped,
                    seconds: t.elapsed().as_secs_f64(),
                });
                match col {
                    Some(c) => {
                        covered.union_with(&c);
                        push(&mut pool, r.best_x, PoseOrigin::Refined(j), c);
                    }
                    None => dropped += 1,
                }
                step();
            }
        }
    }
    Refinement {
        method: opts.method,
        pool,
        refined,
        dropped,
        ws_draws,
        objective_evaluations: evaluations,
        objective_seconds,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// The inspectable faces the ideal candidate `j` would have seen: `c(q_j) ∩ S`.
fn reference_faces(stage: &CandidateStage, j: usize) -> BitColumn {
    let mut r = stage.set.visibility.column(j).clone();
    r.intersect_with(&stage.workspace.inspectable.mask);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::plan::{candidates_and_feasibility, PlanInputs};
    use crate::sensor::Sensor;
    use crate::surface::{MeshInput, MeshOptions, Surface};

    #[test]
    fn objective_terms_on_a_hand_made_matrix() {
        // 10 faces; face 9 is on the fixture (not inspectable): |S| = 9, unit areas.
        let surface_like = InspectableSet {
            mask: BitColumn::from_fn(10, |i| i < 9),
            areas: vec![1.0; 10],
            total_area: 9.0,
            count: 9,
        };
        let bits = |v: &[usize]| BitColumn::from_fn(10, |i| v.contains(&i));
        // The ideal candidate saw faces {0,1,2,3}; faces {0..4} are already covered.
        let reference = bits(&[0, 1, 2, 3]);
        let covered = bits(&[0, 1, 2, 3, 4]);
        let mut uncovered = surface_like.mask.clone();
        uncovered.subtract(&covered); // {5, 6, 7, 8}
                                      // w sees {1, 2, 5, 9}: loses 0 and 3 of the reference → F1 = 2/4; covers 3 of the 9
                                      // inspectable faces → F2 = 3/9; covers 1 of the 4 uncovered → F3 = 1/4.
        let seen = bits(&[1, 2, 5, 9]);
        let o = objective(
            &seen,
            &reference,
            &uncovered,
            &surface_like,
            &ObjectiveWeights::default(),
        );
        assert!((o.f1 - 0.5).abs() < 1e-15);
        assert!((o.f2 - 1.0 / 3.0).abs() < 1e-15);
        assert!((o.f3 - 0.25).abs() < 1e-15);
        assert!((o.f - (0.25 + 1.0 / 3.0 + 1.0 / 1.5)).abs() < 1e-15);
        // Weights: a = 2, b = 0, ε = 0.5.
        let o = objective(
            &seen,
            &reference,
            &uncovered,
            &surface_like,
            &ObjectiveWeights {
                a: 2.0,
                b: 0.0,
                epsilon: 0.5,
            },
        );
        assert!((o.f - (0.5 + 1.0)).abs() < 1e-15);
        // Reduced coverage: the union of the covered set and w.
        let mut u = covered.clone();
        u.union_with(&seen);
        let c = surface_like.coverage(&u);
        assert_eq!(c.faces, 6);
        assert!((c.count - 6.0 / 9.0).abs() < 1e-15);
        assert!(COLLIDING.f < o.f);
    }

    fn gear_stage(seed: u64, ipcs: usize) -> crate::plan::CandidateStage {
        let surface = Surface::load(&MeshInput::Example("gear".into()), &MeshOptions::default()).unwrap();
        candidates_and_feasibility(PlanInputs {
            surface,
            sensor: Sensor::default(),
            cell: Cell::default_stage(),
            ipcs,
            seed,
            standoff: None,
        })
        .unwrap()
    }

    #[test]
    fn bo_covers_more_than_bc_on_the_gear() {
        for seed in [0, 1, 2] {
            let stage = gear_stage(seed, 24);
            let set = &stage.workspace.inspectable;
            let bc = refine(
                &stage,
                &RefineOptions {
                    method: Method::Bc,
                    seed,
                    ..Default::default()
                },
            );
            let bo = refine(
                &stage,
                &RefineOptions {
                    method: Method::Bo,
                    seed,
                    ..Default::default()
                },
            );
            let (cbc, cbo) = (bc.coverage(set).count, bo.coverage(set).count);
            assert!(cbo > cbc, "seed {seed}: BO {cbo} should beat BC {cbc}");
            // Every refined configuration is inside the limits and collision-free.
            let checker = stage.workspace.checker(seed);
            for q in &bo.pool.q {
                assert!(checker.valid(q));
            }
            assert_eq!(bo.refined.len(), stage.set.unfeasible.len());
            for r in &bo.refined {
                assert!(
                    r.after.f >= r.before.f,
                    "BO never ends below its first probe (the BC point)"
                );
            }
        }
    }

    #[test]
    fn ws_draws_collision_free_configurations() {
        let stage = gear_stage(0, 16);
        let ws = refine(
            &stage,
            &RefineOptions {
                method: Method::Ws,
                seed: 3,
                ..Default::default()
            },
        );
        assert_eq!(ws.pool.len(), 16);
        let checker = stage.workspace.checker(0);
        for q in &ws.pool.q {
            assert!(checker.valid(q));
        }
        let again = refine(
            &stage,
            &RefineOptions {
                method: Method::Ws,
                seed: 3,
                ..Default::default()
            },
        );
        assert_eq!(ws.pool.q, again.pool.q);
    }

    #[test]
    fn bo_is_deterministic_across_thread_counts() {
        let stage = gear_stage(4, 12);
        let opts = RefineOptions {
            method: Method::Bo,
            seed: 4,
            bo: BoOptions {
                iterations: 15,
                ..BoOptions::default()
            },
            ..Default::default()
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| refine(&stage, &opts));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| refine(&stage, &opts));
        assert_eq!(one.pool.q, two.pool.q);
        assert_eq!(one.pool.visibility, two.pool.visibility);
    }
}
