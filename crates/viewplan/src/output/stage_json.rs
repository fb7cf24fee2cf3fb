//! JSON of the first stages, as the `candidates` and `refine` commands write it: the mesh and
//! cell they ran on, every candidate with its verdict, the refined set.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::candidates::SurfaceSample;
use crate::cell::{Cell, Setup};
use crate::feasibility::Reason;
use crate::geometry::{pose_to_rows, rotation_rows, RowMajor4};
use crate::kinematics::ViewFit;
use crate::mesh::{Units, UpAxis};
use crate::pipeline::{CheckedCandidates, StageTimes};
use crate::refine::{Method, PoseOrigin, RefinedPose, Refinement};
use crate::surface::Surface;
use crate::visibility::Coverage;

/// JSON of the part: where it came from, how it was read, its faces. The one mesh summary of
/// every output (plan.json's `inputs.mesh`, the candidates, refinement and coverage files).
#[derive(Clone, Debug, Serialize)]
pub struct MeshSummary {
    pub path: String,
    pub units: Units,
    pub up: UpAxis,
    pub scale: f64,
    pub sha256: String,
    pub faces: usize,
    pub inspectable: usize,
    pub degenerate_dropped: usize,
}

impl MeshSummary {
    pub fn of(s: &Surface) -> Self {
        MeshSummary {
            path: s.source.path.clone(),
            units: s.source.units,
            up: s.source.up,
            scale: s.source.scale,
            sha256: s.source.sha256.clone(),
            faces: s.face_count(),
            inspectable: s.inspectable_count(),
            degenerate_dropped: s.degenerate_dropped,
        }
    }
}

/// JSON of a cell's identity.
#[derive(Serialize)]
pub struct CellSummary {
    pub name: String,
    pub source: String,
    pub setup: Setup,
    pub joints: Vec<String>,
    pub limits: Vec<[f64; 2]>,
}

impl CellSummary {
    pub fn of(cell: &Cell) -> Self {
        CellSummary {
            name: cell.name.clone(),
            source: cell.source.clone(),
            setup: cell.setup,
            joints: cell.chain.joint_names(),
            limits: cell.chain.limits(),
        }
    }
}

/// JSON of one candidate and its verdict.
#[derive(Serialize)]
pub struct CandidateOut {
    pub index: usize,
    pub sample: SurfaceSample,
    pub standoff: f64,
    /// The ideal viewpoint `H_O_Cj` (4×4 row-major, metres).
    pub ideal_camera_in_object: RowMajor4,
    /// The objectpoint `H_C_Oj` (eq. 4).
    pub object_in_camera: RowMajor4,
    pub feasible: bool,
    pub reason: Option<Reason>,
    pub collision: Option<(String, String)>,
    /// `q_j` by joint name.
    pub joints: BTreeMap<String, f64>,
    pub q: Vec<f64>,
    /// Achieved `H_O_C(q_j)`.
    pub camera_in_object: RowMajor4,
    pub object_in_world: RowMajor4,
    pub object_rotation_in_world: [[f64; 3]; 3],
    pub bounded_fit: ViewFit,
    pub unbounded_fit: ViewFit,
    /// Faces in column `j` (achieved for Φ, ideal `c(q_j)` for Υ).
    pub faces_visible: usize,
}

/// JSON of the candidates stage.
#[derive(Serialize)]
pub struct CandidatesReport {
    pub viewplan_version: &'static str,
    pub mesh: MeshSummary,
    pub cell: CellSummary,
    pub seed: u64,
    pub ipcs: usize,
    pub feasible: usize,
    pub unfeasible: usize,
    pub unfeasible_by_reason: BTreeMap<&'static str, usize>,
    /// Union coverage of `Φ` alone.
    pub coverage_feasible: Coverage,
    pub times: StageTimes,
    pub candidates: Vec<CandidateOut>,
}

impl CandidatesReport {
    pub fn new(checked: &CheckedCandidates) -> Self {
        let ws = &checked.scene;
        let names = ws.model.chain().joint_names();
        let candidates = checked
            .candidates
            .iter()
            .zip(&checked.set.checks)
            .enumerate()
            .map(|(j, (c, k))| {
                let h_w_o = ws.model.object_in_world(&k.q);
                CandidateOut {
                    index: j,
                    sample: c.sample,
                    standoff: c.standoff,
                    ideal_camera_in_object: pose_to_rows(&c.camera_in_object),
                    object_in_camera: pose_to_rows(&c.object_in_camera()),
                    feasible: k.feasible,
                    reason: k.reason,
                    collision: k.collision.clone(),
                    joints: names.iter().cloned().zip(k.q.iter().copied()).collect(),
                    q: k.q.clone(),
                    camera_in_object: pose_to_rows(&k.achieved),
                    object_in_world: pose_to_rows(&h_w_o),
                    object_rotation_in_world: rotation_rows(&h_w_o),
                    bounded_fit: k.bounded.clone(),
                    unbounded_fit: k.unbounded.clone(),
                    faces_visible: checked.set.visibility.column(j).count(),
                }
            })
            .collect();
        CandidatesReport {
            viewplan_version: env!("CARGO_PKG_VERSION"),
            mesh: MeshSummary::of(&ws.surface),
            cell: CellSummary::of(&ws.model.cell),
            seed: checked.seed,
            ipcs: checked.candidates.len(),
            feasible: checked.set.feasible.len(),
            unfeasible: checked.set.unfeasible.len(),
            unfeasible_by_reason: Reason::ALL
                .iter()
                .map(|r| (r.name(), checked.set.count(*r)))
                .collect(),
            coverage_feasible: checked.feasible_coverage(),
            times: checked.times.clone(),
            candidates,
        }
    }
}

/// JSON of one configuration of the refined set.
#[derive(Serialize)]
pub struct PoolPoseOut {
    pub index: usize,
    pub origin: PoseOrigin,
    pub joints: BTreeMap<String, f64>,
    pub q: Vec<f64>,
    pub camera_in_object: RowMajor4,
    pub object_in_world: RowMajor4,
    pub faces_visible: usize,
}

/// JSON of the refinement checked.
#[derive(Serialize)]
pub struct RefineReport {
    pub viewplan_version: &'static str,
    pub mesh: MeshSummary,
    pub cell: CellSummary,
    pub method: Method,
    pub seed: u64,
    pub ipcs: usize,
    pub feasible_before: usize,
    pub unfeasible_before: usize,
    pub poses_after: usize,
    pub dropped: usize,
    pub coverage_before: Coverage,
    pub coverage_after: Coverage,
    pub objective_evaluations: usize,
    pub seconds: f64,
    pub refined: Vec<RefinedPose>,
    pub poses: Vec<PoolPoseOut>,
}

impl RefineReport {
    pub fn new(checked: &CheckedCandidates, r: &Refinement) -> Self {
        let ws = &checked.scene;
        let names = ws.model.chain().joint_names();
        RefineReport {
            viewplan_version: env!("CARGO_PKG_VERSION"),
            mesh: MeshSummary::of(&ws.surface),
            cell: CellSummary::of(&ws.model.cell),
            method: r.method,
            seed: checked.seed,
            ipcs: checked.candidates.len(),
            feasible_before: checked.set.feasible.len(),
            unfeasible_before: checked.set.unfeasible.len(),
            poses_after: r.pool.len(),
            dropped: r.dropped,
            coverage_before: checked.feasible_coverage(),
            coverage_after: r.coverage(&ws.inspectable),
            objective_evaluations: r.objective_evaluations,
            seconds: r.seconds,
            refined: r.refined.clone(),
            poses: (0..r.pool.len())
                .map(|k| PoolPoseOut {
                    index: k,
                    origin: r.pool.origin[k],
                    joints: names.iter().cloned().zip(r.pool.q[k].iter().copied()).collect(),
                    q: r.pool.q[k].clone(),
                    camera_in_object: pose_to_rows(&r.pool.camera_in_object[k]),
                    object_in_world: pose_to_rows(&ws.model.object_in_world(&r.pool.q[k])),
                    faces_visible: r.pool.visibility.column(k).count(),
                })
                .collect(),
        }
    }
}
