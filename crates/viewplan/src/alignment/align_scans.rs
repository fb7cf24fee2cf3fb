//! A plan's scans aligned and merged (design §8b, "Alignment"): each cloud brought into the
//! object frame by forward kinematics of the joint values it was recorded at, masked by the
//! part's silhouette there, refined by robust point-to-plane ICP against the model, then by
//! all scans together against the model and one another (the multi-view step), then all
//! merged. For simulated scans (scans.json holds the true joint values) each scan's pose
//! error before and after is measured against the truth.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use super::joint_offsets::JointOffsets;
use super::merged_cloud::{faces_with_points, voxel_downsample};
use super::model_samples::ModelSamples;
use super::multi_view_icp::{align_jointly, MultiViewOptions, ViewToAlign};
use super::point_to_plane_icp::{align_to_model, IcpOptions, IcpResult, PoseParameters, RigidCorrection};
use super::silhouette_mask::Silhouette;
use crate::acquisition::{AcquisitionError, PointCloud, PositioningError, ScansFile};
use crate::bitset::BitSet;
use crate::export::PlanFile;
use crate::geometry::{degrees_for_display, Pose};
use crate::kinematics::JointType;
use crate::pipeline::Progress;
use crate::scene::Scene;

/// What ICP corrects in the pose forward kinematics gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Correction {
    /// The joint values the stage reached, with a Gaussian prior of its positioning error
    /// around the recorded ones (a MAP estimate; [`JointOffsets`]).
    Joints(PositioningError),
    /// A free rigid correction of the camera pose (six unknowns, no prior): for errors outside
    /// the joints, such as the hand-eye calibration's.
    Rigid,
}

/// The joints' prior when neither the user nor a simulation states the stage's error:
/// 0.5 mm and 0.2° per joint.
pub const DEFAULT_POSITIONING_ERROR: PositioningError = PositioningError {
    linear: 5e-4,
    angular: 0.2f64.to_radians(),
};

/// How scans are aligned and merged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignOptions {
    pub correction: Correction,
    /// The silhouette's widening for the pose error, metres.
    pub margin: f64,
    /// The merged cloud's voxel size, metres.
    pub voxel: f64,
    /// A face counts as measured with a point within this distance, metres.
    pub tolerance: f64,
    /// Spacing of the model samples the ICP pairs points with, metres.
    pub sample_spacing: f64,
    pub icp: IcpOptions,
    /// The multi-view step after each scan's ICP against the model; `None` leaves each scan
    /// where the model alone put it.
    pub multi_view: Option<MultiViewOptions>,
}

impl Default for AlignOptions {
    fn default() -> Self {
        AlignOptions {
            correction: Correction::Joints(DEFAULT_POSITIONING_ERROR),
            margin: 3e-3,
            voxel: 5e-4,
            tolerance: 5e-4,
            sample_spacing: 5e-4,
            icp: IcpOptions::default(),
            multi_view: Some(MultiViewOptions::default()),
        }
    }
}

/// A pose error: the displacement of the part's centre (metres) and the rotation (degrees)
/// between an estimated camera pose and the true one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseError {
    pub translation_m: f64,
    pub rotation_deg: f64,
}

/// One scan's alignment.
#[derive(Clone, Debug, Serialize)]
pub struct ScanAlignment {
    pub step: usize,
    pub points: usize,
    /// Points inside the silhouette (kept for registration).
    pub kept: usize,
    /// ICP inliers at the end.
    pub inliers: usize,
    pub iterations: usize,
    /// The correction ICP applied after FK: translation (m) and rotation vector (rad).
    pub correction_translation: [f64; 3],
    pub correction_rotation: [f64; 3],
    /// The joint values estimated (when ICP corrects the joints).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q_estimated: Option<Vec<f64>>,
    /// RMS point-to-plane distance of the paired points before and after ICP, metres.
    pub rms_before: f64,
    pub rms_after: f64,
    /// Against the true pose (simulated scans): after FK alone, and after ICP.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_fk: Option<PoseError>,
    /// Against the true pose after ICP against the model alone, before the multi-view step
    /// (when it ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_model_only: Option<PoseError>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_aligned: Option<PoseError>,
    /// The aligned pose's error after removing the error all scans share (their mean
    /// twist): how well the scans sit relative to one another. For a part that is not its
    /// model the common part is not defined by the scans — which placement of a warped part
    /// "fits" the model is a choice — so this is the figure that says whether they agree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_relative: Option<PoseError>,
    /// The aligned pose's predicted standard error from the scan's shape and noise (the
    /// Cramér–Rao bound): the RMS displacement of the part's centre and rotation angle.
    pub predicted_error: PoseError,
}

/// One scan's report with its points and their normals (object frame), aligned and as FK put
/// them.
struct AlignedScan {
    report: ScanAlignment,
    estimate: Pose,
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    fk_points: Vec<Point3<f64>>,
    fk_normals: Vec<Vector3<f64>>,
}

/// What the multi-view step did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MultiViewSummary {
    pub iterations: usize,
    /// Overlapping scan pairs.
    pub pairs: usize,
    /// What the scans disagree by in the surface patches they share, the noise removed (RMS
    /// over 2 mm patches, along the normals, metres): after ICP against the model alone, and
    /// at the end.
    pub disagreement_before: f64,
    pub disagreement_after: f64,
    /// False when the part showed no deviation from its model and the single-scan estimates
    /// stand.
    pub moved: bool,
    /// The weight the scans' mutual residuals had: the share of a patch mean's variance
    /// that is the part's deviation from its model.
    pub deviation_share: f64,
    /// The part's deviation from its model the scans show: RMS over 2 mm surface patches,
    /// along the normals, metres.
    pub deviation: f64,
    /// The surface patches two scans must share to be compared (the option in use).
    #[serde(skip)]
    pub min_shared_patches: usize,
}

impl MultiViewSummary {
    /// What the step did, in one sentence for the terminal and the report: it moved the
    /// scans, or no two overlapped enough, or the part showed no deviation to remove.
    pub fn describe(&self) -> String {
        if self.moved {
            format!(
                "{} overlapping scan pairs, {} iterations; the part deviates from its model by {:.1} µm (RMS over 2 mm patches, noise removed), so the scans' mutual residuals weigh {:.2}; the scans disagree by {:.1} µm after ICP against the model, {:.1} µm after",
                self.pairs,
                self.iterations,
                self.deviation * 1e6,
                self.deviation_share,
                self.disagreement_before * 1e6,
                self.disagreement_after * 1e6
            )
        } else if self.pairs == 0 {
            format!(
                "no two scans share {} surface patches, so each stays where ICP against the model put it (the part deviates from its model by {:.1} µm)",
                self.min_shared_patches,
                self.deviation * 1e6
            )
        } else {
            format!(
                "{} overlapping scan pairs; the part shows no deviation from its model, so the scans stay where ICP against it put them (they disagree by {:.1} µm, noise removed)",
                self.pairs,
                self.disagreement_before * 1e6
            )
        }
    }
}

/// All scans aligned, and the merged cloud.
pub struct Alignment {
    pub scans: Vec<ScanAlignment>,
    /// The multi-view step, when it ran.
    pub multi_view: Option<MultiViewSummary>,
    /// In the object frame, one point per voxel.
    pub merged: PointCloud,
    /// The same points where forward kinematics alone put them, one per voxel.
    pub merged_fk: PointCloud,
    /// Each merged point's signed distance to its nearest face's plane, metres: after ICP
    /// and after FK alone.
    pub distance: Vec<f64>,
    pub distance_fk: Vec<f64>,
    /// Inspectable faces with a point within the tolerance, and those the plan's predicate
    /// sees from the commanded poses.
    pub faces_measured: usize,
    pub faces_predicted: usize,
    pub inspectable: usize,
}

/// The expected size of a pose error of twist covariance `covariance` (object frame): the RMS
/// displacement of `centre`, whose motion is `ω × c + v`, and the RMS rotation angle.
fn predicted_pose_error(covariance: &nalgebra::Matrix6<f64>, centre: &Point3<f64>) -> PoseError {
    let c = centre.coords;
    // δc = [−[c]×  I] ξ.
    let mut m = nalgebra::Matrix3x6::<f64>::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-c.cross_matrix()));
    m.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&nalgebra::Matrix3::identity());
    let displacement = m * covariance * m.transpose();
    let rotation = covariance.fixed_view::<3, 3>(0, 0);
    PoseError {
        translation_m: displacement.trace().max(0.0).sqrt(),
        rotation_deg: degrees_for_display(rotation.trace().max(0.0).sqrt()),
    }
}

/// Each estimate's error against its truth once the mean error of all is removed: the
/// errors as object-frame twists about `centre` (rotation vector, displacement of the
/// centre), their mean subtracted.
fn relative_errors(estimates: &[Pose], truths: &[Pose], centre: &Point3<f64>) -> Vec<PoseError> {
    let twists: Vec<(Vector3<f64>, Vector3<f64>)> = estimates
        .iter()
        .zip(truths)
        .map(|(e, t)| {
            let error = t * e.inverse();
            (error.rotation.scaled_axis(), error * centre - centre)
        })
        .collect();
    let k = twists.len().max(1) as f64;
    let mean_w = twists.iter().map(|t| t.0).sum::<Vector3<f64>>() / k;
    let mean_v = twists.iter().map(|t| t.1).sum::<Vector3<f64>>() / k;
    twists
        .iter()
        .map(|(w, v)| PoseError {
            translation_m: (v - mean_v).norm(),
            rotation_deg: degrees_for_display((w - mean_w).norm()),
        })
        .collect()
}

/// Checks scans.json against the plan: each scan names a step of the plan, with as many
/// joint values as the cell has, near that step's (within 1 cm / 5° per joint).
pub fn check_scans_match_plan(
    scans: &ScansFile,
    plan: &PlanFile,
    scene: &Scene,
) -> Result<(), AcquisitionError> {
    let chain = scene.model.chain();
    let err = |problem: String| AcquisitionError::Plan {
        path: "scans.json".into(),
        problem,
    };
    for s in &scans.scans {
        let Some(pose) = plan.poses.iter().find(|p| p.step == s.step) else {
            return Err(err(format!(
                "scan `{}` names step {}, which the plan {} does not have",
                s.file,
                s.step,
                plan.path.display()
            )));
        };
        if s.q_commanded.len() != chain.dof() {
            return Err(err(format!(
                "scan `{}` has {} joint values, the cell {}",
                s.file,
                s.q_commanded.len(),
                chain.dof()
            )));
        }
        for (k, (&j, (a, b))) in chain
            .active
            .iter()
            .zip(s.q_commanded.iter().zip(&pose.q))
            .enumerate()
        {
            let far = match chain.robot.joints[j].kind {
                JointType::Prismatic => (a - b).abs() > 0.01,
                _ => (a - b).abs() > 5f64.to_radians(),
            };
            if !a.is_finite() || far {
                return Err(err(format!(
                    "scan `{}`: joint {} ({}) is {a}, the plan's step {} has {b}: these are not the plan's scans",
                    s.file,
                    k + 1,
                    chain.robot.joints[j].name,
                    s.step
                )));
            }
        }
    }
    Ok(())
}

/// One scan's unknowns: what ICP corrects.
enum ScanParameters<'a> {
    Joints(JointOffsets<'a>),
    Rigid(RigidCorrection),
}

impl ScanParameters<'_> {
    fn as_dyn(&mut self) -> &mut dyn PoseParameters {
        match self {
            ScanParameters::Joints(p) => p,
            ScanParameters::Rigid(p) => p,
        }
    }

    fn q(&self) -> Option<Vec<f64>> {
        match self {
            ScanParameters::Joints(p) => Some(p.q.clone()),
            ScanParameters::Rigid(_) => None,
        }
    }
}

/// One scan after ICP against the model alone: its points kept by the silhouette (camera
/// frame), their normals (the cloud's, else the model's where the points landed), and its
/// unknowns at that estimate.
struct ModelAligned<'a> {
    kept: usize,
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    has_normals: bool,
    fk: Pose,
    params: ScanParameters<'a>,
    icp: IcpResult,
}

/// Aligns `clouds` (in the order of `scans.scans`, camera frame, metres) and merges them.
pub fn align_scans(
    scene: &Scene,
    scans: &ScansFile,
    clouds: &[PointCloud],
    options: &AlignOptions,
    progress: &dyn Progress,
) -> Alignment {
    let model = ModelSamples::new(&scene.surface, options.sample_spacing);
    let centre = scene.surface.bbox_center();
    let error_of = |estimate: &Pose, truth: &Pose| {
        let e = truth * estimate.inverse();
        PoseError {
            translation_m: (e * centre - centre).norm(),
            rotation_deg: degrees_for_display(e.rotation.angle()),
        }
    };
    progress.start("aligning", clouds.len() as u64);
    let mut aligned: Vec<ModelAligned> = scans
        .scans
        .par_iter()
        .zip(clouds)
        .map(|(entry, cloud)| {
            let fk = scene.model.camera_in_object(&entry.q_commanded);
            let silhouette = Silhouette::render(scene, &fk, 4, options.margin);
            let kept: Vec<usize> = (0..cloud.len())
                .filter(|&i| silhouette.contains(&cloud.points[i]))
                .collect();
            let points: Vec<Point3<f64>> = kept.iter().map(|&i| cloud.points[i]).collect();
            let has_normals = cloud.normals.len() == cloud.len();
            let camera_normals: Vec<Vector3<f64>> = if has_normals {
                kept.iter().map(|&i| cloud.normals[i]).collect()
            } else {
                Vec::new()
            };
            let mut params = match &options.correction {
                Correction::Joints(error) => {
                    ScanParameters::Joints(JointOffsets::new(&scene.model, &entry.q_commanded, error))
                }
                Correction::Rigid => ScanParameters::Rigid(RigidCorrection::new(fk)),
            };
            let icp = align_to_model(&points, &camera_normals, params.as_dyn(), &model, &options.icp);
            let normals = if has_normals {
                camera_normals
            } else {
                // A cloud without normals: the model's, where each point landed.
                let estimate = params.as_dyn().camera_in_object();
                let to_camera = estimate.inverse();
                points
                    .iter()
                    .map(|p| to_camera * model.nearest(&(estimate * p)).normal)
                    .collect()
            };
            progress.step();
            ModelAligned {
                kept: kept.len(),
                points,
                normals,
                has_normals,
                fk,
                params,
                icp,
            }
        })
        .collect();
    progress.finish();
    let model_only: Vec<Pose> = aligned
        .iter_mut()
        .map(|a| a.params.as_dyn().camera_in_object())
        .collect();
    let multi_view = options.multi_view.map(|mv| {
        progress.start("aligning scans to one another", 0);
        let mut views: Vec<ViewToAlign> = aligned
            .iter_mut()
            .map(|a| ViewToAlign {
                points: &a.points,
                normals: &a.normals,
                params: a.params.as_dyn(),
            })
            .collect();
        let result = align_jointly(&mut views, &model, &mv);
        progress.finish();
        result
    });
    let results: Vec<AlignedScan> = aligned
        .into_iter()
        .zip(&scans.scans)
        .zip(clouds)
        .enumerate()
        .map(|(i, ((mut a, entry), cloud))| {
            let estimate = a.params.as_dyn().camera_in_object();
            let fk = a.fk;
            let (rms_after, inliers, covariance) = match &multi_view {
                Some(m) if m.moved => (m.model_rms_after[i], m.inliers[i], m.twist_covariance[i]),
                _ => (a.icp.rms_after, a.icp.inliers, a.icp.twist_covariance),
            };
            let correction = estimate * fk.inverse();
            let truth = entry.q_true.as_ref().map(|q| scene.model.camera_in_object(q));
            let t = correction.translation.vector;
            let r = correction.rotation.scaled_axis();
            let points: Vec<Point3<f64>> = a.points.iter().map(|p| estimate * p).collect();
            let normals: Vec<Vector3<f64>> = a.normals.iter().map(|n| estimate * n).collect();
            let fk_points = a.points.iter().map(|p| fk * p).collect();
            let fk_normals = if a.has_normals {
                a.normals.iter().map(|n| fk * n).collect()
            } else {
                normals.clone()
            };
            AlignedScan {
                report: ScanAlignment {
                    step: entry.step,
                    points: cloud.len(),
                    kept: a.kept,
                    inliers,
                    iterations: a.icp.iterations,
                    correction_translation: [t.x, t.y, t.z],
                    correction_rotation: [r.x, r.y, r.z],
                    q_estimated: a.params.q(),
                    rms_before: a.icp.rms_before,
                    rms_after,
                    error_fk: truth.as_ref().map(|h| error_of(&fk, h)),
                    error_model_only: match (&truth, &multi_view) {
                        (Some(h), Some(_)) => Some(error_of(&model_only[i], h)),
                        _ => None,
                    },
                    error_aligned: truth.as_ref().map(|h| error_of(&estimate, h)),
                    error_relative: None,
                    predicted_error: predicted_pose_error(&covariance, &centre),
                },
                estimate,
                points,
                normals,
                fk_points,
                fk_normals,
            }
        })
        .collect();
    let (mut all_points, mut all_normals) = (Vec::new(), Vec::new());
    let (mut fk_points, mut fk_normals) = (Vec::new(), Vec::new());
    let mut reports = Vec::new();
    let truths: Option<Vec<Pose>> = scans
        .scans
        .iter()
        .map(|e| e.q_true.as_ref().map(|q| scene.model.camera_in_object(q)))
        .collect();
    let relative = truths.map(|truths| {
        let estimates: Vec<Pose> = results.iter().map(|r| r.estimate).collect();
        relative_errors(&estimates, &truths, &centre)
    });
    for (i, mut scan) in results.into_iter().enumerate() {
        if let Some(rel) = &relative {
            scan.report.error_relative = Some(rel[i]);
        }
        all_points.extend(scan.points);
        all_normals.extend(scan.normals);
        fk_points.extend(scan.fk_points);
        fk_normals.extend(scan.fk_normals);
        reports.push(scan.report);
    }
    let faces = scene.surface.face_count();
    let measured = faces_with_points(&all_points, &model, faces, options.tolerance);
    let mut predicted = BitSet::new(faces);
    for s in &scans.scans {
        let camera = scene.model.camera_in_object(&s.q_commanded);
        predicted.union_with(
            &scene
                .visibility
                .column(&camera, &scene.model.occluders(&s.q_commanded)),
        );
    }
    let mask = &scene.inspectable.mask;
    let count = |b: &BitSet| b.ones().filter(|&f| mask.get(f)).count();
    let merged = voxel_downsample(&all_points, &all_normals, options.voxel);
    let merged_fk = voxel_downsample(&fk_points, &fk_normals, options.voxel);
    let signed = |cloud: &PointCloud| -> Vec<f64> {
        cloud
            .points
            .par_iter()
            .map(|p| model.nearest(p).plane_distance)
            .collect()
    };
    Alignment {
        scans: reports,
        multi_view: multi_view.map(|m| MultiViewSummary {
            iterations: m.iterations,
            pairs: m.pairs.len(),
            disagreement_before: m.disagreement_before,
            disagreement_after: m.disagreement_after,
            moved: m.moved,
            deviation_share: m.deviation_share,
            deviation: m.deviation,
            min_shared_patches: options.multi_view.map_or(0, |o| o.min_shared_patches),
        }),
        distance: signed(&merged),
        distance_fk: signed(&merged_fk),
        merged,
        merged_fk,
        faces_measured: count(&measured),
        faces_predicted: count(&predicted),
        inspectable: scene.inspectable.count,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_multi_view_sentence_says_which_case_it_is() {
        let moved = MultiViewSummary {
            iterations: 4,
            pairs: 37,
            disagreement_before: 39.3e-6,
            disagreement_after: 0.0,
            moved: true,
            deviation_share: 0.25,
            deviation: 43.5e-6,
            min_shared_patches: 10,
        };
        let m = moved.describe();
        assert!(
            m.starts_with("37 overlapping scan pairs, 4 iterations") && m.contains("39.3 µm"),
            "{m}"
        );
        // No pairs: the threshold quoted is the one in use.
        let alone = MultiViewSummary {
            pairs: 0,
            moved: false,
            min_shared_patches: 25,
            ..moved
        };
        assert!(alone
            .describe()
            .starts_with("no two scans share 25 surface patches"));
        let exact = MultiViewSummary {
            moved: false,
            deviation: 0.0,
            ..moved
        };
        assert!(exact.describe().contains("shows no deviation"));
    }
}
