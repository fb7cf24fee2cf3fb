//! plan.json (design §8; schema in docs/plan-schema.md): the inputs, the counts, coverage and
//! the set cover's quality, and per pose in visiting order the joint values, the object's and
//! the camera's poses, what it sees and adds, and the cell's occluders placed in the object
//! frame — enough to re-check the coverage from the file alone.

use std::collections::BTreeMap;

use serde::Serialize;

use super::stage_json::MeshSummary;
use crate::feasibility::Reason;
use crate::geometry::{pose_to_rows, quaternion_wxyz, RowMajor4};
use crate::motion::MoveKind;
use crate::pipeline::{Plan, StageTimes};
use crate::refine::PoseOrigin;
use crate::shape::PlacedShape;
use crate::visibility::{cad_face_coverage, Coverage};

/// The schema plan.json declares; readers of plan.json (e.g. `export`) accept only this one.
pub const PLAN_SCHEMA: &str = "viewplan-plan/2";

/// One move of the tour in plan.json.
#[derive(Serialize)]
pub struct PlanMove {
    /// `home` or the step (from 1) the move leaves.
    pub from: serde_json::Value,
    /// `home` or the step the move reaches.
    pub to: serde_json::Value,
    pub kind: MoveKind,
    /// Seconds, the robot at rest at each via-point.
    pub duration: f64,
    /// Configurations between the ends (empty for a straight move), chain order.
    pub via_points: Vec<Vec<f64>>,
    /// Seconds of each segment: one more than there are via-points.
    pub segment_durations: Vec<f64>,
    /// The bodies the straight move would hit, when it would.
    pub straight_collision: Option<(String, String)>,
}

/// One pose of the plan, in visiting order.
#[derive(Serialize)]
pub struct PlanPose {
    /// Visiting position, from 1.
    pub step: usize,
    /// Index in the refined set.
    pub pool_index: usize,
    pub origin: PoseOrigin,
    /// Joint values by name (metres, radians).
    pub joints: BTreeMap<String, f64>,
    pub q: Vec<f64>,
    /// `H_W_O` (4×4 row-major, metres).
    pub object_in_world: RowMajor4,
    pub object_quaternion_wxyz: [f64; 4],
    /// `H_O_C` (4×4 row-major, metres).
    pub camera_in_object: RowMajor4,
    pub camera_in_world: RowMajor4,
    /// Inspectable faces this pose sees.
    pub faces_covered: usize,
    /// Of those, the ones no earlier pose of the tour saw.
    pub faces_newly_covered: usize,
    /// Coverage after this pose (count, area).
    pub coverage_after: Coverage,
    /// The cell's occluders at this configuration, in the object frame.
    pub occluders: Vec<PlacedShape>,
    /// Seconds spent at the pose (settle plus exposure).
    pub dwell: f64,
}

/// `plan.json` (documented in docs/plan-schema.md).
#[derive(Serialize)]
pub struct PlanDocument {
    pub schema: &'static str,
    pub viewplan_version: &'static str,
    pub inputs: serde_json::Value,
    pub totals: serde_json::Value,
    pub poses: Vec<PlanPose>,
    /// home → step 1 → … → home.
    pub moves: Vec<PlanMove>,
    pub stage_seconds: StageTimes,
}

impl PlanDocument {
    /// plan.json of `plan`; `report_seconds` is the time the meshes and the report took.
    pub fn new(plan: &Plan, report_seconds: f64) -> Self {
        let ws = plan.scene();
        let model = &ws.model;
        let cell = &model.cell;
        let names = cell.chain.joint_names();
        let pool = &plan.refinement.pool;
        let poses: Vec<PlanPose> = plan
            .steps()
            .iter()
            .enumerate()
            .map(|(step, s)| {
                let k = s.pool_index;
                let q = &pool.q[k];
                let h_w_o = model.object_in_world(q);
                PlanPose {
                    step: step + 1,
                    pool_index: k,
                    origin: pool.origin[k],
                    joints: names.iter().cloned().zip(q.iter().copied()).collect(),
                    q: q.clone(),
                    object_in_world: pose_to_rows(&h_w_o),
                    object_quaternion_wxyz: quaternion_wxyz(&h_w_o),
                    camera_in_object: pose_to_rows(&pool.camera_in_object[k]),
                    camera_in_world: pose_to_rows(&model.camera_in_world(q)),
                    faces_covered: s.seen.count(),
                    faces_newly_covered: s.newly_seen,
                    coverage_after: s.coverage_after,
                    occluders: model.placed_occluder_shapes(q),
                    dwell: plan.moves.dwell,
                }
            })
            .collect();
        let covered = plan.covered();
        let uncovered: Vec<usize> = ws.inspectable.mask.ones().filter(|&f| !covered.get(f)).collect();
        let cov = ws.inspectable.coverage(&covered);
        let r = &plan.refinement;
        let set = &plan.candidates.set;
        let o = &plan.options.refine;
        let inputs = serde_json::json!({
            "mesh": MeshSummary::of(&ws.surface),
            "sensor": ws.sensor,
            "cell": {
                "name": cell.name, "source": cell.source, "setup": cell.setup, "joints": names,
                "limits": cell.chain.limits(), "velocities": cell.chain.velocities(), "home": cell.home,
                "accelerations": cell.chain.accelerations(), "settle_time": cell.settle_time,
                "exposure_time": cell.exposure_time, "clearance": cell.clearance,
                "tip_link": cell.chain.robot.links[cell.chain.tip].name,
            },
            "method": o.method,
            "seed": plan.candidates.seed,
            "ipcs": plan.candidates.candidates.len(),
            "objective_weights": o.weights,
            "bo_iterations": o.bo.iterations,
            "bo_initial_random": o.bo.initial_random,
            "bo_refit_every": o.bo.refit_every,
            "bo_probe_bounded_fit": o.probe_bounded_fit,
            "cover_time_limit": plan.options.cover.time_limit,
            "coverage_target": plan.options.cover.coverage_target,
        });
        let c = &plan.cover;
        let totals = serde_json::json!({
            "ipcs": plan.candidates.candidates.len(),
            "feasible": set.feasible.len(),
            "unfeasible": set.unfeasible.len(),
            "unfeasible_by_reason": Reason::ALL.iter().map(|x| (x.name(), set.count(*x))).collect::<BTreeMap<_, _>>(),
            "refined_set": pool.len(),
            "refinement_dropped": r.dropped,
            "ofips": plan.visiting_order.len(),
            "coverage": cov,
            "coverage_of_refined_set": r.coverage(&ws.inspectable),
            "coverage_of_reachable": plan.coverage_of_reachable(),
            "reachable_surface": plan.reachable,
            "coverage_of_feasible_candidates": plan.candidates.feasible_coverage(),
            "faces_uncovered": uncovered,
            "cad_faces": cad_face_coverage(&ws.surface, &covered),
            "faces_no_pose_sees": c.uncoverable,
            "tour_time": plan.tour.time,
            "unordered_time": plan.tour.unordered_time,
            "tour_exact": plan.tour.exact,
            "motion": motion_totals(plan),
            "ilp": {
                "status": c.status, "lp_bound": c.lp_bound, "dual_bound": c.dual_bound, "gap": c.gap,
                "greedy_size": c.greedy.len(), "rows": c.rows, "unique_rows": c.unique_rows,
                "reduced_rows": c.reduced_rows, "sampled_faces": c.sampled_faces,
                "seconds": c.seconds,
            },
            "objective_evaluations": r.objective_evaluations,
            "global": plan.global,
        });
        let k = plan.visiting_order.len();
        let stop = |i: usize| -> serde_json::Value {
            if i == 0 || i == k + 1 {
                "home".into()
            } else {
                i.into()
            }
        };
        let moves = plan
            .moves
            .moves
            .iter()
            .enumerate()
            .map(|(i, m)| PlanMove {
                from: stop(i),
                to: stop(i + 1),
                kind: m.kind,
                duration: m.duration(),
                via_points: m.via_points().to_vec(),
                segment_durations: m.segments.iter().map(|s| s.duration).collect(),
                straight_collision: m.straight_collision.clone(),
            })
            .collect();
        PlanDocument {
            schema: PLAN_SCHEMA,
            viewplan_version: env!("CARGO_PKG_VERSION"),
            inputs,
            totals,
            poses,
            moves,
            stage_seconds: StageTimes {
                report: report_seconds,
                ..plan.times.clone()
            },
        }
    }
}

/// `totals.motion`: how the tour's moves were checked and what they need.
fn motion_totals(plan: &Plan) -> serde_json::Value {
    let m = &plan.moves;
    let (straight, planned, blocked) = m.counts();
    serde_json::json!({
        "moves": m.moves.len(), "straight": straight, "planned": planned, "blocked": blocked,
        "unreachable_steps": plan.unreachable_steps(),
        "dwell": m.dwell, "resolution": m.resolution, "rounds": m.rounds,
        "pairs_checked": m.pairs_checked, "configurations_checked": m.configurations_checked,
    })
}
