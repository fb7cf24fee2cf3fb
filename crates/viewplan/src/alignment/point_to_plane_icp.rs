//! Robust point-to-plane ICP of a cloud against the part's model (design §8b, "Alignment"):
//! each iteration pairs every point with its nearest model face, drops pairs farther than
//! a gate that shrinks from the pose error's scale to the noise's (by a fifth per iteration,
//! never below three robust standard deviations of the residuals nor `min_gate`), weighs the
//! rest with Huber's function (its knee at a quarter of the gate or more, so the few points on
//! the faces that pin a sliding direction keep their pull while the gate is wide), and solves
//! the linearised, noise-normalised least squares
//! `min Σ w (nᵀ(p + ω×p + t − s))² / σ² + Σ (θ_j − θ̄_j)² / σ_j²` with `(ω, t) = B·δθ`
//! for a step `δθ` of the unknowns ([`PoseParameters`]): a rigid correction of the camera pose
//! (`B = I`, no prior) or the stage's joint offsets (`B` the joints' twists, a Gaussian prior of
//! the stage's positioning error: a MAP estimate). A small damping keeps directions the cloud
//! cannot fix (a plane's sliding) where the forward-kinematics pre-alignment put them instead
//! of letting them drift.

use nalgebra::{
    DMatrix, DVector, Matrix6, Point3, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6,
};

use super::model_samples::ModelSamples;
use crate::geometry::Pose;

/// How the ICP runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcpOptions {
    /// Pairs farther apart than this are dropped in the first iterations, metres.
    pub initial_gate: f64,
    /// The gate never falls below this, metres (the sensor's noise level or so).
    pub min_gate: f64,
    pub max_iterations: usize,
}

impl Default for IcpOptions {
    fn default() -> Self {
        IcpOptions {
            initial_gate: 5e-3,
            min_gate: 2e-5,
            max_iterations: 60,
        }
    }
}

/// The unknowns an ICP estimates and how the camera pose depends on them.
pub trait PoseParameters {
    /// How many unknowns.
    fn dim(&self) -> usize;
    /// `H_O_C` at the current estimate: takes the cloud's camera-frame points into `O`.
    fn camera_in_object(&self) -> Pose;
    /// 6 × dim: column `j` is the object-frame twist `(ω, v)` per unit change of unknown `j`
    /// at the current estimate (a point `p` of the cloud moves by `ω × p + v`).
    fn twists(&self) -> DMatrix<f64>;
    /// The Gaussian prior, if any: per unknown its information `1/σ_j²` and the estimate's
    /// offset `θ_j − θ̄_j` from the prior mean.
    fn prior(&self) -> Option<(DVector<f64>, DVector<f64>)>;
    /// Moves the estimate by `delta`.
    fn apply(&mut self, delta: &DVector<f64>);
}

/// A rigid correction of the camera pose: `correction · H_O_C(q)`, six unknowns, no prior —
/// for calibration errors and stages whose error is not in their joints.
pub struct RigidCorrection {
    pub forward_kinematics: Pose,
    pub correction: Pose,
}

impl RigidCorrection {
    pub fn new(forward_kinematics: Pose) -> Self {
        RigidCorrection {
            forward_kinematics,
            correction: Pose::identity(),
        }
    }
}

impl PoseParameters for RigidCorrection {
    fn dim(&self) -> usize {
        6
    }
    fn camera_in_object(&self) -> Pose {
        self.correction * self.forward_kinematics
    }
    fn twists(&self) -> DMatrix<f64> {
        DMatrix::identity(6, 6)
    }
    fn prior(&self) -> Option<(DVector<f64>, DVector<f64>)> {
        None
    }
    fn apply(&mut self, delta: &DVector<f64>) {
        let step = Pose::from_parts(
            Translation3::new(delta[3], delta[4], delta[5]),
            UnitQuaternion::from_rotation_matrix(&Rotation3::new(Vector3::new(delta[0], delta[1], delta[2]))),
        );
        self.correction = step * self.correction;
    }
}

/// What the ICP found.
#[derive(Clone, Debug)]
pub struct IcpResult {
    /// The correction: `correction · H_O_C(commanded)` is the estimate (the aligned points are
    /// `correction · p` for `p` pre-aligned).
    pub correction: Pose,
    pub iterations: usize,
    /// Points kept as inliers in the last iteration.
    pub inliers: usize,
    /// RMS of the point-to-plane distances of the inliers before and after, metres.
    pub rms_before: f64,
    pub rms_after: f64,
    /// The estimate's covariance as an object-frame twist `(ω, v)` (rad², m²): the inverse of
    /// the last iteration's information (data and prior) mapped through the unknowns' twists
    /// — what the cloud's shape and noise allow, the Cramér–Rao bound at the estimate.
    pub twist_covariance: Matrix6<f64>,
    /// The robust standard deviation of the last residuals along the camera rays (the depth
    /// noise), metres.
    pub sigma: f64,
}

/// Huber's constant, in robust standard deviations.
pub(crate) const HUBER: f64 = 1.345;

/// A robust spread of residuals from their absolute values: 1.4826 × their median (the
/// standard deviation for Gaussian ones), never below 1e-12; NaN for none.
pub(crate) fn robust_sigma(mut abs: Vec<f64>) -> f64 {
    if abs.is_empty() {
        return f64::NAN;
    }
    let mid = abs.len() / 2;
    abs.select_nth_unstable_by(mid, f64::total_cmp);
    (1.4826 * abs[mid]).max(1e-12)
}

/// Huber's weight of residual `r` with its knee at `knee`.
pub(crate) fn huber(r: f64, knee: f64) -> f64 {
    if r.abs() <= knee {
        1.0
    } else {
        knee / r.abs()
    }
}

/// A point is paired with a face only when their normals are within this angle (where the
/// cloud has normals): background a mask leaves — the fixture's top beside the part, the
/// stage seen through a bore — faces another way than the part's faces near it.
pub(crate) const MAX_NORMAL_ANGLE_DEG: f64 = 45.0;

/// The depth noise of a triangulating sensor lies along the camera ray, so a point's
/// distance to its face's plane spreads with the cosine between ray and normal; below this
/// cosine (incidence beyond ~78°) a residual is not trusted more.
pub(crate) const MIN_RAY_COSINE: f64 = 0.2;

/// Aligns the cloud `points` (camera frame) to `model`, moving `params` from their start;
/// `normals` are the points' unit normals in the camera frame, or empty when the cloud has
/// none.
pub fn align_to_model(
    points: &[Point3<f64>],
    normals: &[Vector3<f64>],
    params: &mut dyn PoseParameters,
    model: &ModelSamples,
    options: &IcpOptions,
) -> IcpResult {
    let with_normals = normals.len() == points.len();
    let min_cos = MAX_NORMAL_ANGLE_DEG.to_radians().cos();
    let start = params.camera_in_object();
    let mut gate = options.initial_gate;
    let mut rms_before = f64::NAN;
    let mut rms_after = f64::NAN;
    let mut sigma = f64::NAN;
    let mut inliers = 0;
    let mut iterations = 0;
    let mut twist_covariance = Matrix6::<f64>::from_diagonal_element(f64::INFINITY);
    for it in 0..options.max_iterations {
        iterations = it + 1;
        let pose = params.camera_in_object();
        let eye = pose * Point3::origin();
        // (point, normal, signed distance to the face's plane, cosine between the camera ray
        // and the normal).
        let pairs: Vec<(Point3<f64>, Vector3<f64>, f64, f64)> = points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let p = pose * p;
                let s = model.nearest(&p);
                let agree = !with_normals || (pose * normals[i]).dot(&s.normal) >= min_cos;
                let cos = (p - eye).normalize().dot(&s.normal).abs().max(MIN_RAY_COSINE);
                (s.distance <= gate && agree).then_some((p, s.normal, s.plane_distance, cos))
            })
            .collect();
        inliers = pairs.len();
        if pairs.len() < 6 {
            break;
        }
        let rms = (pairs.iter().map(|p| p.2 * p.2).sum::<f64>() / pairs.len() as f64).sqrt();
        if it == 0 {
            rms_before = rms;
        }
        rms_after = rms;
        // Each residual in units of the depth noise along its ray (distance / cos): the
        // noise's spread is the same for all of them then, so a plain least squares of the
        // scaled rows is the best linear estimate (weighted by cos⁻²).
        sigma = robust_sigma(pairs.iter().map(|(_, _, d, c)| (d / c).abs()).collect());
        let mut h = Matrix6::<f64>::zeros();
        let mut g = Vector6::<f64>::zeros();
        let knee = (HUBER * sigma).max(0.25 * gate);
        for (p, n, d, c) in &pairs {
            let r = d / c;
            let w = huber(r, knee);
            let a = Vector6::from_iterator(p.coords.cross(n).iter().chain(n.iter()).copied()) / *c;
            h += a * a.transpose() * w;
            g -= a * (w * r);
        }
        // In units of the residuals' variance, so a prior's information adds up with the data's.
        let b = params.twists();
        let bt = b.transpose();
        let to_dyn = |m: &Matrix6<f64>| DMatrix::from_fn(6, 6, |r, c| m[(r, c)]);
        let mut hq = &bt * to_dyn(&h) * &b / (sigma * sigma);
        let mut gq = &bt * DVector::from_column_slice(g.as_slice()) / (sigma * sigma);
        if let Some((information, offset)) = params.prior() {
            for j in 0..params.dim() {
                hq[(j, j)] += information[j];
                gq[j] -= information[j] * offset[j];
            }
        }
        let scale = hq.trace() / params.dim() as f64;
        for j in 0..params.dim() {
            hq[(j, j)] += 1e-9 * scale.max(1e-30);
        }
        let Some(factor) = hq.cholesky() else {
            break;
        };
        let x = factor.solve(&gq);
        let covariance = &b * factor.inverse() * &bt;
        twist_covariance = Matrix6::from_fn(|r, c| covariance[(r, c)]);
        params.apply(&x);
        let twist = &b * &x;
        let settled = Vector3::new(twist[0], twist[1], twist[2]).norm() < 1e-12
            && Vector3::new(twist[3], twist[4], twist[5]).norm() < 1e-13;
        let narrowest = (3.0 * sigma).max(options.min_gate);
        if settled && gate <= narrowest {
            break;
        }
        gate = (0.8 * gate).max(narrowest);
    }
    IcpResult {
        correction: params.camera_in_object() * start.inverse(),
        iterations,
        inliers,
        rms_before,
        rms_after,
        twist_covariance,
        sigma,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alignment::model_samples::ModelSamples;
    use rand::{Rng, SeedableRng};

    /// Points on the gear's visible faces from above and from a side, exactly on the surface.
    fn gear_points() -> (crate::surface::Surface, Vec<Point3<f64>>) {
        let s = crate::test_support::example_surface("gear");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut points = Vec::new();
        for i in 0..s.face_count() {
            let [a, b, c] = s.triangle(i);
            let n = s.normals[i];
            // Faces towards +z and +x: a view from above one side.
            if n.z > 0.3 || n.x > 0.3 {
                for _ in 0..3 {
                    let (u, v): (f64, f64) = (rng.random(), rng.random());
                    let (u, v) = if u + v > 1.0 { (1.0 - u, 1.0 - v) } else { (u, v) };
                    points.push(a + (b - a) * u + (c - a) * v);
                }
            }
        }
        (s, points)
    }

    #[test]
    fn a_displaced_cloud_comes_back_and_an_aligned_one_stays() {
        let (s, truth) = gear_points();
        let model = ModelSamples::new(&s, 5e-4);
        let options = IcpOptions::default();
        let stay = align_to_model(
            &truth,
            &[],
            &mut RigidCorrection::new(Pose::identity()),
            &model,
            &options,
        );
        assert!(stay.rms_before < 1e-15);
        assert!(stay.correction.translation.vector.norm() < 1e-12);
        assert!(stay.correction.rotation.angle() < 1e-12);
        // Moved by 0.8 mm and 0.3°: brought back to within a micrometre and 0.001°.
        let error = Pose::from_parts(
            Translation3::new(0.6e-3, -0.4e-3, 0.3e-3),
            UnitQuaternion::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, 0.5)),
                0.3f64.to_radians(),
            ),
        );
        let moved: Vec<Point3<f64>> = truth.iter().map(|p| error * p).collect();
        let back = align_to_model(
            &moved,
            &[],
            &mut RigidCorrection::new(Pose::identity()),
            &model,
            &options,
        );
        let residual = back.correction * error;
        let centre = s.bbox_center();
        assert!((residual * centre - centre).norm() < 1e-6, "{:?}", residual);
        assert!(residual.rotation.angle() < 1e-3f64.to_radians());
        assert!(back.rms_after < 1e-6 && back.rms_before > 1e-4);
    }
}
