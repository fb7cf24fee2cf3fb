//! The pipeline, stage by stage (DESIGN.md §1): candidates → feasibility (→ refinement →
//! set cover → tour, in later stages). Each function takes the previous stage's result.

use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use crate::candidates::{generate, Candidate, CandidateOptions};
use crate::cell::{Cell, CellModel, Setup};
use crate::feasibility::{FeasibilityChecker, FeasibilityOptions, FeasibleSet, Reason};
use crate::geometry::{pose_to_rows, rotation_rows, RowMajor4};
use crate::sensor::Sensor;
use crate::surface::Surface;
use crate::visibility::{Coverage, InspectableSet, Visibility};

/// What the planner is asked to do.
pub struct PlanInputs {
    pub surface: Surface,
    pub sensor: Sensor,
    pub cell: Cell,
    /// `N`, the number of candidates (IPCs).
    pub ipcs: usize,
    pub seed: u64,
    /// Standoff in metres; `None` for the middle of the depth of field.
    pub standoff: Option<f64>,
}

/// Wall time of each stage, seconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct StageTimes {
    pub setup: f64,
    pub candidates: f64,
    pub feasibility: f64,
}

/// The part, the sensor and the cell, ready to be queried.
pub struct Workspace {
    pub surface: Surface,
    pub sensor: Sensor,
    pub model: CellModel,
    pub visibility: Visibility,
    pub inspectable: InspectableSet,
}

impl Workspace {
    pub fn checker(&self, seed: u64) -> FeasibilityChecker<'_> {
        FeasibilityChecker {
            cell: &self.model,
            visibility: &self.visibility,
            options: FeasibilityOptions {
                seed,
                ..FeasibilityOptions::default()
            },
        }
    }
}

/// Candidates and their feasibility.
pub struct CandidateStage {
    pub workspace: Workspace,
    pub candidates: Vec<Candidate>,
    pub set: FeasibleSet,
    pub seed: u64,
    pub times: StageTimes,
}

/// Builds the workspace, generates the candidates and splits them into `Φ` and `Υ`.
pub fn candidates_and_feasibility(inputs: PlanInputs) -> Result<CandidateStage> {
    let t0 = Instant::now();
    if inputs.ipcs == 0 {
        anyhow::bail!("--ipcs must be at least 1");
    }
    let standoff = inputs.standoff.unwrap_or_else(|| inputs.sensor.standoff());
    if !(standoff.is_finite() && standoff > 0.0) {
        anyhow::bail!("--standoff must be a positive number of metres, got {standoff}");
    }
    let model = CellModel::new(inputs.cell, &inputs.surface)?;
    let visibility = Visibility::new(&inputs.surface, &inputs.sensor);
    let inspectable = InspectableSet::of(&inputs.surface);
    if inspectable.count == 0 {
        anyhow::bail!(
            "{}: no face is inspectable (all lie on the fixture)",
            inputs.surface.source.path
        );
    }
    let workspace = Workspace {
        surface: inputs.surface,
        sensor: inputs.sensor,
        model,
        visibility,
        inspectable,
    };
    let mut times = StageTimes {
        setup: t0.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let t1 = Instant::now();
    let candidates = generate(
        &workspace.surface,
        &CandidateOptions {
            count: inputs.ipcs,
            standoff,
            seed: inputs.seed,
            oversampling: 20,
        },
    );
    times.candidates = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let set = workspace.checker(inputs.seed).check_all(&candidates);
    times.feasibility = t2.elapsed().as_secs_f64();
    Ok(CandidateStage {
        workspace,
        candidates,
        set,
        seed: inputs.seed,
        times,
    })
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
    pub sample: crate::candidates::SurfaceSample,
    pub standoff: f64,
    /// The ideal viewpoint `H_O_Cj` (4×4 row-major, metres).
    pub ideal_camera_in_object: RowMajor4,
    /// The objectpoint `H_C_Oj` (eq. 4).
    pub object_in_camera: RowMajor4,
    pub feasible: bool,
    pub reason: Option<Reason>,
    pub collision: Option<(String, String)>,
    /// `q_j` by joint name.
    pub joints: std::collections::BTreeMap<String, f64>,
    pub q: Vec<f64>,
    /// Achieved `H_O_C(q_j)`.
    pub camera_in_object: RowMajor4,
    pub object_in_world: RowMajor4,
    pub object_rotation_in_world: [[f64; 3]; 3],
    pub bounded_fit: crate::kinematics::ViewFit,
    pub unbounded_fit: crate::kinematics::ViewFit,
    /// Faces in column `j` (achieved for Φ, ideal `c(q_j)` for Υ).
    pub faces_visible: usize,
}

/// JSON of the candidates stage.
#[derive(Serialize)]
pub struct CandidatesReport {
    pub viewplan_version: &'static str,
    pub mesh: crate::surface::MeshSource,
    pub faces: usize,
    pub inspectable: usize,
    pub cell: CellSummary,
    pub seed: u64,
    pub ipcs: usize,
    pub feasible: usize,
    pub unfeasible: usize,
    pub unfeasible_by_reason: std::collections::BTreeMap<&'static str, usize>,
    /// Union coverage of `Φ` alone.
    pub coverage_feasible: Coverage,
    pub times: StageTimes,
    pub candidates: Vec<CandidateOut>,
}

impl CandidateStage {
    pub fn feasible_coverage(&self) -> Coverage {
        self.workspace.inspectable.coverage(&self.set.feasible_union())
    }

    pub fn report(&self) -> CandidatesReport {
        let ws = &self.workspace;
        let names = ws.model.chain().joint_names();
        let candidates = self
            .candidates
            .iter()
            .zip(&self.set.checks)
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
                    faces_visible: self.set.visibility.column(j).count(),
                }
            })
            .collect();
        CandidatesReport {
            viewplan_version: env!("CARGO_PKG_VERSION"),
            mesh: ws.surface.source.clone(),
            faces: ws.surface.face_count(),
            inspectable: ws.inspectable.count,
            cell: CellSummary::of(&ws.model.cell),
            seed: self.seed,
            ipcs: self.candidates.len(),
            feasible: self.set.feasible.len(),
            unfeasible: self.set.unfeasible.len(),
            unfeasible_by_reason: Reason::ALL
                .iter()
                .map(|r| (r.name(), self.set.count(*r)))
                .collect(),
            coverage_feasible: self.feasible_coverage(),
            times: self.times.clone(),
            candidates,
        }
    }
}

/// JSON of one configuration of the refined set.
#[derive(Serialize)]
pub struct PoolPoseOut {
    pub index: usize,
    pub origin: crate::refine::PoseOrigin,
    pub joints: std::collections::BTreeMap<String, f64>,
    pub q: Vec<f64>,
    pub camera_in_object: RowMajor4,
    pub object_in_world: RowMajor4,
    pub faces_visible: usize,
}

/// JSON of the refinement stage.
#[derive(Serialize)]
pub struct RefineReport {
    pub viewplan_version: &'static str,
    pub mesh: crate::surface::MeshSource,
    pub cell: CellSummary,
    pub method: crate::refine::Method,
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
    pub refined: Vec<crate::refine::RefinedPose>,
    pub poses: Vec<PoolPoseOut>,
}

impl RefineReport {
    pub fn new(stage: &CandidateStage, r: &crate::refine::Refinement) -> Self {
        let ws = &stage.workspace;
        let names = ws.model.chain().joint_names();
        RefineReport {
            viewplan_version: env!("CARGO_PKG_VERSION"),
            mesh: ws.surface.source.clone(),
            cell: CellSummary::of(&ws.model.cell),
            method: r.method,
            seed: stage.seed,
            ipcs: stage.candidates.len(),
            feasible_before: stage.set.feasible.len(),
            unfeasible_before: stage.set.unfeasible.len(),
            poses_after: r.pool.len(),
            dropped: r.dropped,
            coverage_before: stage.feasible_coverage(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{MeshInput, MeshOptions};

    #[test]
    fn moving_sensor_on_a_ur5() {
        let Some(cell_path) = crate::bench::shared_path("robots/ur5/ur5.urdf")
            .map(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cells/ur5_moving_sensor.toml"))
        else {
            eprintln!("skipped: ../shared/robots/ur5 is absent");
            return;
        };
        let cell = Cell::from_toml_file(&cell_path).unwrap();
        assert_eq!(cell.setup, Setup::MovingSensor);
        assert_eq!(cell.chain.dof(), 6);
        let surface = Surface::load(
            &MeshInput::Example("parallelepiped".into()),
            &MeshOptions::default(),
        )
        .unwrap();
        let stage = candidates_and_feasibility(PlanInputs {
            surface,
            sensor: Sensor::default(),
            cell,
            ipcs: 12,
            seed: 0,
            standoff: None,
        })
        .unwrap();
        let set = &stage.set;
        assert_eq!(set.feasible.len() + set.unfeasible.len(), 12);
        assert!(!set.feasible.is_empty(), "the UR5 reaches some views of the box");
        let model = &stage.workspace.model;
        for &j in &set.feasible {
            let k = &set.checks[j];
            // Moving sensor: the object stays put and the camera moves with q.
            assert!(
                (model.object_in_world(&k.q).to_homogeneous()
                    - model.object_in_world(&model.cell.home).to_homogeneous())
                .abs()
                .max()
                    < 1e-15
            );
            assert!(k.bounded.direction_error <= 2f64.to_radians());
            assert_eq!(model.collision(&k.q), None);
        }
        // At home the arm is clear of the part and the table.
        assert_eq!(model.collision(&model.cell.home), None);
    }
}
