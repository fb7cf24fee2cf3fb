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

/// Receives progress of the long stages (the CLI draws bars; the library stays quiet).
pub trait Progress: Sync {
    /// A stage starts with `total` steps.
    fn start(&self, _stage: &str, _total: u64) {}
    /// One step of the current stage is done.
    fn step(&self) {}
    /// The current stage is done.
    fn finish(&self) {}
}

/// No progress output.
pub struct Quiet;
impl Progress for Quiet {}

/// Options of the whole pipeline.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlanOptions {
    pub refine: crate::refine::RefineOptions,
    pub cover: crate::cover::CoverOptions,
}

/// Wall time of every stage, seconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PlanTimes {
    pub setup: f64,
    pub candidates: f64,
    pub feasibility: f64,
    pub refine: f64,
    pub cover: f64,
    pub tour: f64,
    pub report: f64,
    pub total: f64,
}

/// A finished plan: every stage's result.
pub struct Plan {
    pub stage: CandidateStage,
    pub refinement: crate::refine::Refinement,
    pub cover: crate::cover::CoverSolution,
    /// Indices into the refined pool, in visiting order.
    pub visiting_order: Vec<usize>,
    pub tour: crate::tour::Tour,
    pub options: PlanOptions,
    pub times: PlanTimes,
}

/// Runs the pipeline: candidates → feasibility → refinement → set cover → tour.
pub fn run(inputs: PlanInputs, options: &PlanOptions, progress: &dyn Progress) -> Result<Plan> {
    let t0 = Instant::now();
    progress.start("candidates and feasibility", 1);
    let stage = candidates_and_feasibility(inputs)?;
    progress.finish();
    let mut times = PlanTimes {
        setup: stage.times.setup,
        candidates: stage.times.candidates,
        feasibility: stage.times.feasibility,
        ..Default::default()
    };
    let steps = match options.refine.method {
        crate::refine::Method::Bo => stage.set.unfeasible.len() as u64,
        _ => 1,
    };
    progress.start(&format!("refinement ({})", options.refine.method), steps);
    let t = Instant::now();
    let refinement = crate::refine::refine_with_progress(&stage, &options.refine, &|| progress.step());
    times.refine = t.elapsed().as_secs_f64();
    progress.finish();
    progress.start("set cover", 1);
    let t = Instant::now();
    let cover = crate::cover::solve(
        &refinement.pool.visibility,
        &stage.workspace.inspectable.mask,
        &options.cover,
    );
    times.cover = t.elapsed().as_secs_f64();
    progress.finish();
    progress.start("tour", 1);
    let t = Instant::now();
    let configs: Vec<Vec<f64>> = cover
        .chosen
        .iter()
        .map(|&k| refinement.pool.q[k].clone())
        .collect();
    let cell = &stage.workspace.model.cell;
    let tour = crate::tour::plan_tour(
        &cell.home,
        &configs,
        &cell.chain.velocities(),
        &crate::tour::TourOptions {
            settle_time: cell.settle_time,
            seed: stage.seed,
            ..Default::default()
        },
    );
    let visiting_order = tour.order.iter().map(|&i| cover.chosen[i]).collect();
    times.tour = t.elapsed().as_secs_f64();
    progress.finish();
    times.total = t0.elapsed().as_secs_f64();
    Ok(Plan {
        stage,
        refinement,
        cover,
        visiting_order,
        tour,
        options: *options,
        times,
    })
}

/// An occluder of the cell placed in the object frame at a pose's configuration.
#[derive(Serialize, serde::Deserialize, Clone, Debug)]
pub struct OccluderOut {
    /// `box`, `cylinder` (about its z axis), `sphere` or `mesh`.
    pub shape: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<[f64; 3]>,
    /// The shape's frame in the object frame (4×4 row-major, metres).
    pub shape_in_object: RowMajor4,
}

impl OccluderOut {
    fn of(g: &crate::kinematics::Geometry, pose: &crate::geometry::Pose) -> Self {
        use crate::kinematics::Geometry as G;
        let mut o = OccluderOut {
            shape: String::new(),
            size: None,
            radius: None,
            length: None,
            mesh: None,
            scale: None,
            shape_in_object: pose_to_rows(pose),
        };
        match g {
            G::Box { size } => {
                o.shape = "box".into();
                o.size = Some([size.x, size.y, size.z]);
            }
            G::Cylinder { radius, length } => {
                o.shape = "cylinder".into();
                o.radius = Some(*radius);
                o.length = Some(*length);
            }
            G::Sphere { radius } => {
                o.shape = "sphere".into();
                o.radius = Some(*radius);
            }
            G::Mesh { path, scale } => {
                o.shape = "mesh".into();
                o.mesh = Some(path.display().to_string());
                o.scale = Some([scale.x, scale.y, scale.z]);
            }
        }
        o
    }

    /// Back to a geometry and its pose.
    pub fn geometry(&self) -> Result<(crate::kinematics::Geometry, crate::geometry::Pose)> {
        use crate::kinematics::Geometry as G;
        let need = |v: Option<f64>, what: &str| {
            v.ok_or_else(|| anyhow::anyhow!("occluder `{}` lacks `{what}`", self.shape))
        };
        let g = match self.shape.as_str() {
            "box" => G::Box {
                size: self
                    .size
                    .ok_or_else(|| anyhow::anyhow!("box occluder lacks `size`"))?
                    .into(),
            },
            "cylinder" => G::Cylinder {
                radius: need(self.radius, "radius")?,
                length: need(self.length, "length")?,
            },
            "sphere" => G::Sphere {
                radius: need(self.radius, "radius")?,
            },
            "mesh" => G::Mesh {
                path: self
                    .mesh
                    .clone()
                    .ok_or_else(|| anyhow::anyhow!("mesh occluder lacks `mesh`"))?
                    .into(),
                scale: self.scale.unwrap_or([1.0; 3]).into(),
            },
            other => anyhow::bail!("unknown occluder shape `{other}`"),
        };
        let pose = crate::geometry::pose_from_rows(&self.shape_in_object)
            .map_err(|e| anyhow::anyhow!("occluder pose: {e}"))?;
        Ok((g, pose))
    }
}

/// One pose of the plan, in visiting order.
#[derive(Serialize)]
pub struct PlanPose {
    /// Visiting position, from 1.
    pub step: usize,
    /// Index in the refined set.
    pub pool_index: usize,
    pub origin: crate::refine::PoseOrigin,
    /// Joint values by name (metres, radians).
    pub joints: std::collections::BTreeMap<String, f64>,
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
    pub occluders: Vec<OccluderOut>,
}

/// `plan.json` (documented in docs/plan-schema.md).
#[derive(Serialize)]
pub struct PlanDocument {
    pub schema: &'static str,
    pub viewplan_version: &'static str,
    pub inputs: serde_json::Value,
    pub totals: serde_json::Value,
    pub poses: Vec<PlanPose>,
    pub stage_seconds: PlanTimes,
}

impl Plan {
    pub fn workspace(&self) -> &Workspace {
        &self.stage.workspace
    }

    /// Faces seen by the plan's poses.
    pub fn covered(&self) -> crate::visibility::BitColumn {
        self.refinement.pool.visibility.union(&self.visiting_order)
    }

    pub fn coverage(&self) -> Coverage {
        self.workspace().inspectable.coverage(&self.covered())
    }

    /// Per face, how many chosen poses see it.
    pub fn face_hits(&self) -> Vec<u32> {
        let mut hits = vec![0u32; self.workspace().surface.face_count()];
        for &k in &self.visiting_order {
            for f in self.refinement.pool.visibility.column(k).ones() {
                hits[f] += 1;
            }
        }
        hits
    }

    /// Coverage after each pose in visiting order.
    pub fn cumulative_coverage(&self) -> Vec<Coverage> {
        let ws = self.workspace();
        let mut acc = crate::visibility::BitColumn::new(ws.surface.face_count());
        self.visiting_order
            .iter()
            .map(|&k| {
                acc.union_with(self.refinement.pool.visibility.column(k));
                ws.inspectable.coverage(&acc)
            })
            .collect()
    }

    pub fn document(&self) -> PlanDocument {
        let ws = self.workspace();
        let model = &ws.model;
        let cell = &model.cell;
        let names = cell.chain.joint_names();
        let pool = &self.refinement.pool;
        let mut acc = crate::visibility::BitColumn::new(ws.surface.face_count());
        let poses: Vec<PlanPose> = self
            .visiting_order
            .iter()
            .enumerate()
            .map(|(step, &k)| {
                let col = pool.visibility.column(k);
                let mut seen = col.clone();
                seen.intersect_with(&ws.inspectable.mask);
                let mut new = seen.clone();
                new.subtract(&acc);
                acc.union_with(col);
                let q = &pool.q[k];
                let h_w_o = model.object_in_world(q);
                PlanPose {
                    step: step + 1,
                    pool_index: k,
                    origin: pool.origin[k],
                    joints: names.iter().cloned().zip(q.iter().copied()).collect(),
                    q: q.clone(),
                    object_in_world: pose_to_rows(&h_w_o),
                    object_quaternion_wxyz: crate::geometry::quaternion_wxyz(&h_w_o),
                    camera_in_object: pose_to_rows(&pool.camera_in_object[k]),
                    camera_in_world: pose_to_rows(&model.camera_in_world(q)),
                    faces_covered: seen.count(),
                    faces_newly_covered: new.count(),
                    coverage_after: ws.inspectable.coverage(&acc),
                    occluders: model
                        .placed_occluder_geometry(q)
                        .iter()
                        .map(|(g, p)| OccluderOut::of(g, p))
                        .collect(),
                }
            })
            .collect();
        let covered = self.covered();
        let uncovered: Vec<usize> = ws.inspectable.mask.ones().filter(|&f| !covered.get(f)).collect();
        let cov = ws.inspectable.coverage(&covered);
        let r = &self.refinement;
        let set = &self.stage.set;
        let o = &self.options.refine;
        let inputs = serde_json::json!({
            "mesh": {
                "path": ws.surface.source.path, "units": ws.surface.source.units, "up": ws.surface.source.up,
                "scale": ws.surface.source.scale, "sha256": ws.surface.source.sha256,
                "faces": ws.surface.face_count(), "inspectable": ws.inspectable.count,
                "degenerate_dropped": ws.surface.degenerate_dropped,
            },
            "sensor": ws.sensor,
            "cell": {
                "name": cell.name, "source": cell.source, "setup": cell.setup, "joints": names,
                "limits": cell.chain.limits(), "velocities": cell.chain.velocities(), "home": cell.home,
                "settle_time": cell.settle_time, "clearance": cell.clearance,
                "tip_link": cell.chain.robot.links[cell.chain.tip].name,
            },
            "method": o.method,
            "seed": self.stage.seed,
            "ipcs": self.stage.candidates.len(),
            "objective_weights": o.weights,
            "bo_iterations": o.bo.iterations,
            "bo_initial_random": o.bo.initial_random,
            "bo_probe_bounded_fit": o.probe_bounded_fit,
            "cover_time_limit": self.options.cover.time_limit,
            "coverage_target": self.options.cover.coverage_target,
        });
        let c = &self.cover;
        let totals = serde_json::json!({
            "ipcs": self.stage.candidates.len(),
            "feasible": set.feasible.len(),
            "unfeasible": set.unfeasible.len(),
            "unfeasible_by_reason": crate::feasibility::Reason::ALL.iter().map(|x| (x.name(), set.count(*x))).collect::<std::collections::BTreeMap<_, _>>(),
            "refined_set": pool.len(),
            "refinement_dropped": r.dropped,
            "ofips": self.visiting_order.len(),
            "coverage": cov,
            "coverage_of_refined_set": r.coverage(&ws.inspectable),
            "coverage_of_feasible_candidates": self.stage.feasible_coverage(),
            "faces_uncovered": uncovered,
            "faces_no_pose_sees": c.uncoverable,
            "tour_time": self.tour.time,
            "unordered_time": self.tour.unordered_time,
            "tour_exact": self.tour.exact,
            "ilp": {
                "status": c.status, "lp_bound": c.lp_bound, "dual_bound": c.dual_bound, "gap": c.gap,
                "greedy_size": c.greedy.len(), "rows": c.rows, "unique_rows": c.unique_rows,
                "reduced_rows": c.reduced_rows, "seconds": c.seconds,
            },
            "objective_evaluations": r.objective_evaluations,
        });
        PlanDocument {
            schema: "viewplan-plan/1",
            viewplan_version: env!("CARGO_PKG_VERSION"),
            inputs,
            totals,
            poses,
            stage_seconds: self.times.clone(),
        }
    }
}

/// Writes `files` (name, bytes) into `dir` so that either all of them appear or none: they
/// go to a fresh temporary folder beside `dir`, which then takes `dir`'s place.
pub fn write_dir_atomically(dir: &std::path::Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    use anyhow::Context;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
    let tmp = tempfile::Builder::new()
        .prefix(".viewplan-out-")
        .tempdir_in(&parent)
        .with_context(|| format!("cannot create a temporary folder in {}", parent.display()))?;
    for (name, bytes) in files {
        std::fs::write(tmp.path().join(name), bytes).with_context(|| format!("cannot write {name}"))?;
    }
    let staged = tmp.keep();
    if dir.exists() {
        if !dir.is_dir() {
            let _ = std::fs::remove_dir_all(&staged);
            anyhow::bail!("{} exists and is not a folder", dir.display());
        }
        // Replace an earlier plan: move it aside, move the new one in, then delete the old.
        let old = parent.join(format!(".viewplan-old-{}", std::process::id()));
        std::fs::rename(dir, &old).with_context(|| format!("cannot replace {}", dir.display()))?;
        if let Err(e) = std::fs::rename(&staged, dir) {
            let _ = std::fs::rename(&old, dir);
            let _ = std::fs::remove_dir_all(&staged);
            return Err(e).with_context(|| format!("cannot move the plan into {}", dir.display()));
        }
        let _ = std::fs::remove_dir_all(&old);
    } else {
        std::fs::rename(&staged, dir)
            .with_context(|| format!("cannot move the plan into {}", dir.display()))?;
    }
    Ok(())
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
