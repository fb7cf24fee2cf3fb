//! A simulated acquisition of a whole plan (design §8b, "Acquisition"): at each pose the
//! stage reaches the commanded joint values only up to its positioning error, and the sensor
//! records a cloud there. Each pose draws from its own random stream (the seed's stream
//! `step`), so a pose's scan does not depend on the others.

use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::part_warp::warped_part;
use super::{AcquisitionError, DepthNoise, PointCloud, PointSource, PositioningError, ScanOptions, Scanner};
use crate::bitset::BitSet;
use crate::export::PlanFile;
use crate::pipeline::Progress;
use crate::scene::Scene;

/// The schema tag of scans.json.
pub const SCANS_SCHEMA: &str = "viewplan-scans/1";

/// How a plan's scans were simulated (absent for clouds a real sensor recorded).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    pub subsample: u32,
    pub depth_noise: DepthNoise,
    pub joint_error: PositioningError,
    pub background: bool,
    pub seed: u64,
    /// The part as scanned is the model warped by this much at its rim, metres
    /// ([`warped_part`]); 0: the part is its model.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub warp: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// One scan in scans.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanEntry {
    /// The plan's step (1-based visiting order).
    pub step: usize,
    /// The cloud's file name, beside scans.json.
    pub file: String,
    pub points: usize,
    /// The joint values commanded (the plan's).
    pub q_commanded: Vec<f64>,
    /// The joint values the stage really reached (simulated scans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_true: Option<Vec<f64>>,
    /// Points on the part and on the cell's bodies (simulated scans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part_points: Option<usize>,
}

/// scans.json: the clouds of a plan and the joint values at which they were recorded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScansFile {
    pub schema: String,
    /// The plan.json the scans belong to, as given.
    pub plan: String,
    pub sensor: String,
    /// The clouds' frame and unit: `camera` and `m` (or `mm` for a real sensor's files).
    pub frame: String,
    pub units: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulated: Option<Simulation>,
    pub scans: Vec<ScanEntry>,
}

/// One simulated scan of a plan.
pub struct SimulatedScan {
    pub entry: ScanEntry,
    pub cloud: PointCloud,
}

/// A simulated acquisition and what it says of the plan.
pub struct PlanScans {
    pub scans: Vec<SimulatedScan>,
    pub file: ScansFile,
    /// Inspectable faces with at least one point of a scan on them.
    pub faces_with_points: usize,
    /// Inspectable faces the plan's predicate sees from the commanded poses.
    pub faces_predicted: usize,
    pub inspectable: usize,
}

/// Scans every pose of `plan` in `scene` (the plan's own: [`super::scene_of_plan`]).
pub fn scan_plan(
    scene: &Scene,
    plan: &PlanFile,
    simulation: &Simulation,
    progress: &dyn Progress,
) -> Result<PlanScans, AcquisitionError> {
    simulation
        .depth_noise
        .validate()
        .map_err(AcquisitionError::Option)?;
    simulation
        .joint_error
        .validate()
        .map_err(AcquisitionError::Option)?;
    if simulation.subsample == 0 {
        return Err(AcquisitionError::Option(
            "subsample 0: give 1 (every pixel) or more".into(),
        ));
    }
    let dof = scene.model.chain().dof();
    if let Some(p) = plan.poses.iter().find(|p| p.q.len() != dof) {
        return Err(AcquisitionError::Plan {
            path: plan.path.display().to_string(),
            problem: format!("step {} has {} joint values, the cell {dof}", p.step, p.q.len()),
        });
    }
    if !(simulation.warp.is_finite()
        && simulation.warp >= 0.0
        && simulation.warp <= 0.1 * scene.surface.diagonal())
    {
        return Err(AcquisitionError::Option(format!(
            "warp {} m: give a sag between 0 and a tenth of the part's size, e.g. 0.3mm",
            simulation.warp
        )));
    }
    // The scanner sees the part as built; the plan's predicate below is the model's.
    let as_built = if simulation.warp > 0.0 {
        let part = warped_part(&scene.surface, simulation.warp);
        Some(
            Scene::new(part, scene.sensor.clone(), scene.model.cell.clone())
                .map_err(|e| AcquisitionError::Input(e.to_string()))?,
        )
    } else {
        None
    };
    let scanner = Scanner::new(as_built.as_ref().unwrap_or(scene));
    let options = ScanOptions {
        subsample: simulation.subsample,
        depth_noise: simulation.depth_noise,
        background: simulation.background,
    };
    let faces = scene.surface.face_count();
    let mut with_points = BitSet::new(faces);
    let mut predicted = BitSet::new(faces);
    let mut scans = Vec::with_capacity(plan.poses.len());
    progress.start("scanning", plan.poses.len() as u64);
    for pose in &plan.poses {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(simulation.seed);
        rng.set_stream(pose.step as u64);
        let q_true = simulation
            .joint_error
            .reached(scene.model.chain(), &pose.q, &mut rng);
        let cloud = scanner.scan(&q_true, &options, &mut rng);
        for s in &cloud.sources {
            if let PointSource::Part(f) = s {
                with_points.set(*f as usize);
            }
        }
        let camera = scene.model.camera_in_object(&pose.q);
        predicted.union_with(&scene.visibility.column(&camera, &scene.model.occluders(&pose.q)));
        scans.push(SimulatedScan {
            entry: ScanEntry {
                step: pose.step,
                file: format!("scan-{:03}.ply", pose.step),
                points: cloud.len(),
                q_commanded: pose.q.clone(),
                q_true: Some(q_true),
                part_points: Some(cloud.part_points()),
            },
            cloud,
        });
        progress.step();
    }
    progress.finish();
    let mask = &scene.inspectable.mask;
    let count = |b: &BitSet| b.ones().filter(|&f| mask.get(f)).count();
    let file = ScansFile {
        schema: SCANS_SCHEMA.into(),
        plan: plan.path.display().to_string(),
        sensor: scene.sensor.name.clone(),
        frame: "camera".into(),
        units: "m".into(),
        simulated: Some(simulation.clone()),
        scans: scans.iter().map(|s| s.entry.clone()).collect(),
    };
    Ok(PlanScans {
        faces_with_points: count(&with_points),
        faces_predicted: count(&predicted),
        inspectable: scene.inspectable.count,
        scans,
        file,
    })
}
