//! The multi-view (global) step of the alignment (design §8b: scans refined "against the
//! model and jointly across overlapping scans"): after each scan has been aligned to the
//! model alone, all scans' unknowns are estimated together.
//!
//! The surface is cut into small patches ([`DEVIATION_PATCH`] cubes, located by each point's
//! projection on its model face). A point's model residual `d = nᵀ(p − s)` is its own noise
//! plus the part's deviation from its model in that patch, `δ`, which every scan seeing the
//! patch shares. So:
//!
//! - **the part's deviation** is measured from the patch means of the model residuals: a
//!   patch mean over `n` points has variance `σ²/n + var δ`, and `m² − s²/n` (with the
//!   patch's sample variance `s²`) estimates `var δ` without bias — zero, up to sampling,
//!   when the part is its model (`systematic_variance`);
//! - **the scans agree with one another** where two scans' patch means differ: `m_i − m_j`
//!   cancels `δ` and is noise alone when their poses are right. These mutual residuals, one
//!   per patch two scans share, move with both scans' twists (each scan's patch-mean row
//!   `[p × n; n]`); they compare scans through the model's surface, so no scan's points are
//!   paired with another scan's (a nearest-point pairing of noisy, faceted clouds is biased:
//!   it prefers the neighbour whose noise brings it closer, and pairs across facet edges);
//! - **the weights** are those of generalised least squares for such errors: a model
//!   residual counts with variance `σ² + n·var δ` (a patch's points together weigh no more
//!   than one measurement of its deviation, however densely it is scanned); a mutual
//!   residual with variance `σ_i²/n_i + σ_j²/n_j`, times the deviation's share of a patch
//!   mean's variance (its noise repeats what the model residuals already carry: when the
//!   part is its model the model is the better reference and the step keeps the single-scan
//!   estimates; when the deviation dominates, the scans are held to agree with one another);
//!   each scan's prior (the joints' positioning error) as in the single-scan estimate.
//!
//! The merged cloud then shows the part's one surface rather than several offset copies of
//! it, and the deviation an inspection looks for is measured against that surface.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector, Matrix6, Point3, Vector3, Vector6};
use rayon::prelude::*;

use super::model_samples::ModelSamples;
use super::point_to_plane_icp::{
    huber, robust_sigma, PoseParameters, HUBER, MAX_NORMAL_ANGLE_DEG, MIN_RAY_COSINE,
};

/// The side of the surface patches over which the part's deviation from its model is taken
/// as common to all points, metres: deviations worth inspecting (a warp, a dent, wear) are
/// smooth over millimetres, the noise is not.
pub const DEVIATION_PATCH: f64 = 2e-3;

/// The patch grid's corner, in patches from the object frame's origin: a fraction no CAD
/// dimension in round millimetres lands on, so a flat face (a top at 12 mm) lies inside one
/// layer of patches, not on the border between two.
const PATCH_GRID_OFFSET: f64 = 0.3711;

/// Two scans' means of a patch are compared only where their points' centroids on the
/// surface lie this close, metres: a patch one scan sees whole and the other only in part
/// (at its silhouette) averages different areas, and a deviation's slope across the patch
/// (a warp's, tens of micrometres per millimetre at a rim) would show as a disagreement no
/// pose could remove.
const MAX_CENTROID_OFFSET: f64 = 0.3e-3;

/// A patch's mean enters only with this many points of a scan.
const MIN_PATCH_POINTS: usize = 4;

/// How the multi-view step runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiViewOptions {
    /// Model residuals larger than this are dropped in the first iteration, metres; each
    /// scan's gate then shrinks by a fifth per iteration down to three of its robust standard
    /// deviations. The scans start aligned to the model, so this is the size of what the
    /// model alone can leave wrong (a part's deviation from it), not the pose error's.
    pub initial_gate: f64,
    /// The gates never fall below this, metres.
    pub min_gate: f64,
    pub max_iterations: usize,
    /// Two scans overlap when they share at least this many patches.
    pub min_shared_patches: usize,
}

impl Default for MultiViewOptions {
    fn default() -> Self {
        MultiViewOptions {
            initial_gate: 1e-3,
            min_gate: 2e-5,
            max_iterations: 25,
            min_shared_patches: 10,
        }
    }
}

/// One scan in the multi-view step: its points and unit normals in the camera frame (the
/// same length) and its unknowns, already aligned to the model.
pub struct ViewToAlign<'a> {
    pub points: &'a [Point3<f64>],
    pub normals: &'a [Vector3<f64>],
    pub params: &'a mut dyn PoseParameters,
}

/// What the multi-view step found.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiViewResult {
    pub iterations: usize,
    /// Scan pairs that overlap (`i < j`), where the model alone put them.
    pub pairs: Vec<(usize, usize)>,
    /// What the scans disagree by, the noise removed: the RMS over the patches two scans
    /// share of the systematic part of their patch means' difference (along the normals,
    /// metres), after the model-only alignment and at the end.
    pub disagreement_before: f64,
    pub disagreement_after: f64,
    /// The part's deviation from its model that the scans show: its RMS over patches, along
    /// the normals, metres (where the model-only alignment left the scans).
    pub deviation: f64,
    /// The weight the mutual residuals had: the share of a patch mean's variance that is
    /// the part's deviation (0 when the part is its model, towards 1 when it dominates).
    pub deviation_share: f64,
    /// Whether the step moved the scans: it keeps the single-scan estimates when the part
    /// shows no deviation from its model.
    pub moved: bool,
    /// Per scan: the model residuals' RMS (inliers) and their count, at the end.
    pub model_rms_after: Vec<f64>,
    pub inliers: Vec<usize>,
    /// Per scan: the estimate's covariance as an object-frame twist `(ω, v)`, from the joint
    /// information of all scans (as if the residuals were independent given the weights).
    pub twist_covariance: Vec<Matrix6<f64>>,
}

/// One model residual, linearised: `nᵀ(p − s) + [p × n; n]ᵀξ` for the scan's twist `ξ`.
struct ModelRow {
    /// The surface patch the point lies in.
    patch: PatchKey,
    /// The grid cube it lies in (all faces in it).
    cube: [i64; 3],
    /// `[p × n; n]`.
    a: Vector6<f64>,
    /// `nᵀ(p − s)`, metres.
    d: f64,
    /// The point projected on its face.
    on_surface: Vector3<f64>,
    /// The cosine between the camera ray and the normal: the depth noise along the ray
    /// shows in `d` times this.
    cos: f64,
}

/// A scan's residuals in one patch.
#[derive(Clone, Copy)]
struct PatchMean {
    n: usize,
    /// Means of `d` and of the rows `a`.
    d: f64,
    a: Vector6<f64>,
    /// The sample variance of `d`.
    variance: f64,
    /// The points' centroid on the model surface.
    centroid: Vector3<f64>,
    /// The mean of `cos²` (the noise variance of `d` is `σ²` times it, `σ` along the ray).
    cos2: f64,
}

/// A patch: a cube of the grid and a class of face normals in it (faces meeting at a sharp
/// edge inside a cube lie apart, and a deviation moves them differently: a warp lifts a top
/// and leaves a vertical flank; the facets of one curved face, a few degrees apart, stay
/// together so a patch holds enough points of a scan).
type PatchKey = ([i8; 3], [i64; 3]);

/// The normal classes: each component rounded to a multiple of 1/[`NORMAL_CLASSES`] (about
/// 30° apart).
const NORMAL_CLASSES: f64 = 2.0;

/// The patch of a point on the model's surface (the measured point projected on its face:
/// the noise must not decide the patch, or a patch border along a face would sort the
/// points by the sign of their noise).
fn patch_of(normal: &Vector3<f64>, on_surface: &Point3<f64>) -> PatchKey {
    (
        normal.map(|c| (c * NORMAL_CLASSES).round() as i8).into(),
        [on_surface.x, on_surface.y, on_surface.z]
            .map(|c| (c / DEVIATION_PATCH - PATCH_GRID_OFFSET).floor() as i64),
    )
}

/// The model residuals of one scan placed at `pose`, within `gate`.
fn model_rows(view: &ViewToAlign<'_>, model: &ModelSamples, gate: f64) -> Vec<ModelRow> {
    let pose = view.params.camera_in_object();
    let eye = pose * Point3::origin();
    let min_cos = MAX_NORMAL_ANGLE_DEG.to_radians().cos();
    view.points
        .par_iter()
        .zip(view.normals)
        .filter_map(|(p, n)| {
            let (p, n) = (pose * p, pose * n);
            let s = model.nearest(&p);
            if s.distance > gate || n.dot(&s.normal) < min_cos {
                return None;
            }
            let cos = (p - eye)
                .try_normalize(0.0)
                .map_or(1.0, |ray| ray.dot(&s.normal).abs())
                .max(MIN_RAY_COSINE);
            let patch = patch_of(&s.normal, &(p - s.normal * s.plane_distance));
            Some(ModelRow {
                patch,
                cube: patch.1,
                a: Vector6::from_iterator(p.coords.cross(&s.normal).iter().chain(s.normal.iter()).copied()),
                d: s.plane_distance,
                on_surface: (p - s.normal * s.plane_distance).coords,
                cos,
            })
        })
        .collect()
}

/// A scan's patch means (patches with at least [`MIN_PATCH_POINTS`] of its points), its
/// rows grouped by `key`.
fn patch_means<K: Ord + Copy>(rows: &[ModelRow], key: impl Fn(&ModelRow) -> K) -> BTreeMap<K, PatchMean> {
    let mut sums = BTreeMap::<K, (usize, f64, f64, Vector6<f64>, f64, Vector3<f64>)>::new();
    for r in rows {
        let e = sums
            .entry(key(r))
            .or_insert((0, 0.0, 0.0, Vector6::zeros(), 0.0, Vector3::zeros()));
        e.5 += r.on_surface;
        e.0 += 1;
        e.1 += r.d;
        e.2 += r.d * r.d;
        e.3 += r.a;
        e.4 += r.cos * r.cos;
    }
    sums.into_iter()
        .filter(|(_, s)| s.0 >= MIN_PATCH_POINTS)
        .map(|(key, (n, sum, squares, a, cos2, centroid))| {
            let k = n as f64;
            let d = sum / k;
            (
                key,
                PatchMean {
                    n,
                    d,
                    a: a / k,
                    variance: ((squares - k * d * d) / (k - 1.0)).max(0.0),
                    cos2: cos2 / k,
                    centroid: centroid / k,
                },
            )
        })
        .collect()
}

/// The variance of what patch means share beyond their noise, and the mean noise variance
/// of a patch mean: `values` gives per patch (or pair of patches) the mean `m` and its noise
/// variance estimated from the sample variances; the mean of `m² − noise` estimates the
/// systematic part's variance whatever the noise's size or distribution (independent from
/// point to point), and counts when it exceeds [`SIGNIFICANT`] standard errors.
fn systematic_variance(values: impl Iterator<Item = (f64, f64)>) -> Systematic {
    let excess: Vec<(f64, f64)> = values.map(|(m, v)| (m * m - v, v)).collect();
    let count = excess.len();
    if count < 2 {
        return Systematic::NONE;
    }
    let k = count as f64;
    let mean = excess.iter().map(|e| e.0).sum::<f64>() / k;
    let spread = (excess.iter().map(|e| (e.0 - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    let standard_error = spread / k.sqrt();
    Systematic {
        // Below three standard errors the excess is the sampling's, not the part's.
        variance: if mean > SIGNIFICANT * standard_error && mean > MIN_SYSTEMATIC * MIN_SYSTEMATIC {
            mean
        } else {
            0.0
        },
        noise: excess.iter().map(|e| e.1).sum::<f64>() / k,
    }
}

/// A systematic part is taken as present when its estimate exceeds this many of its standard
/// errors.
const SIGNIFICANT: f64 = 3.0;

/// Nor below this size, metres: rounding's, not a part's.
const MIN_SYSTEMATIC: f64 = 1e-7;

/// What patch means share beyond their noise.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Systematic {
    /// Its variance (m²): 0 unless significant.
    variance: f64,
    /// The mean noise variance of a patch mean (m²).
    noise: f64,
}

impl Systematic {
    const NONE: Systematic = Systematic {
        variance: 0.0,
        noise: 0.0,
    };
}

/// The deviation's variance from all scans' model residuals, and its share of a patch
/// mean's variance. The patches here are whole cubes: split by face, a cube's points near a
/// facet edge (paired with the neighbouring facet where the noise takes them past the edge)
/// bias their facet's mean, and an exact part would show a deviation of a few micrometres.
fn deviation_of(rows: &[Vec<ModelRow>]) -> (f64, f64) {
    let means: Vec<BTreeMap<[i64; 3], PatchMean>> =
        rows.iter().map(|r| patch_means(r, |row| row.cube)).collect();
    let Systematic { variance, noise } = systematic_variance(
        means
            .iter()
            .flat_map(|m| m.values())
            .map(|p| (p.d, p.variance / p.n as f64)),
    );
    let share = if variance > 0.0 {
        variance / (variance + noise)
    } else {
        0.0
    };
    (variance, share)
}

/// The patches scans `i < j` share, per overlapping pair.
fn shared_patches(means: &[BTreeMap<PatchKey, PatchMean>], pairs: &[(usize, usize)]) -> Vec<Vec<PatchKey>> {
    pairs
        .iter()
        .map(|&(i, j)| {
            means[i]
                .iter()
                .filter(|(k, a)| {
                    means[j]
                        .get(*k)
                        .is_some_and(|b| (a.centroid - b.centroid).norm() <= MAX_CENTROID_OFFSET)
                })
                .map(|(k, _)| *k)
                .collect()
        })
        .collect()
}

/// What the scans disagree by in the patches they share, the noise removed.
fn disagreement(means: &[BTreeMap<PatchKey, PatchMean>], pairs: &[(usize, usize)]) -> f64 {
    let shared = shared_patches(means, pairs);
    let values = pairs.iter().zip(&shared).flat_map(|(&(i, j), keys)| {
        keys.iter().map(move |k| {
            let (a, b) = (&means[i][k], &means[j][k]);
            (a.d - b.d, a.variance / a.n as f64 + b.variance / b.n as f64)
        })
    });
    systematic_variance(values).variance.sqrt()
}

/// Refines all `views` together (each already aligned to `model` alone), moving their
/// parameters.
pub fn align_jointly(
    views: &mut [ViewToAlign<'_>],
    model: &ModelSamples,
    options: &MultiViewOptions,
) -> MultiViewResult {
    let n = views.len();
    let mut gate = vec![options.initial_gate; n];
    let rows_of = |views: &[ViewToAlign<'_>], gate: &[f64]| -> Vec<Vec<ModelRow>> {
        views
            .iter()
            .zip(gate)
            .map(|(v, &g)| model_rows(v, model, g))
            .collect()
    };
    let mut rows = rows_of(views, &gate);
    let mut means: Vec<BTreeMap<PatchKey, PatchMean>> =
        rows.iter().map(|r| patch_means(r, |row| row.patch)).collect();
    // Which scans overlap is decided once, where the model put them.
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            means[i].keys().filter(|k| means[j].contains_key(*k)).count() >= options.min_shared_patches
        })
        .collect();
    let disagreement_before = disagreement(&means, &pairs);
    let (variance, deviation_share) = deviation_of(&rows);
    let deviation = variance.sqrt();
    let mut iterations = 0;
    let mut moved = false;
    let mut twist_covariance = vec![Matrix6::from_diagonal_element(f64::INFINITY); n];
    // The part is its model, or no scans overlap: the single-scan estimates stand.
    let run = variance > 0.0 && !pairs.is_empty();
    let mut paired = vec![false; n];
    for &(i, j) in &pairs {
        paired[i] = true;
        paired[j] = true;
    }
    for it in 0..options.max_iterations {
        if !run {
            break;
        }
        moved = true;
        iterations = it + 1;
        // Each scan's noise along its rays (robust), and the deviation now.
        let sigma: Vec<f64> = rows
            .iter()
            .map(|r| robust_sigma(r.iter().map(|row| (row.d / row.cos).abs()).collect()))
            .collect();
        let (variance, share) = deviation_of(&rows);

        // The normal equations in all scans' unknowns, block by block.
        let dims: Vec<usize> = views.iter().map(|v| v.params.dim()).collect();
        let offsets: Vec<usize> = dims
            .iter()
            .scan(0, |at, d| {
                let o = *at;
                *at += d;
                Some(o)
            })
            .collect();
        let total: usize = dims.iter().sum();
        let b: Vec<DMatrix<f64>> = views.iter().map(|v| v.params.twists()).collect();
        let mut h = DMatrix::<f64>::zeros(total, total);
        let mut g = DVector::<f64>::zeros(total);
        let to_dyn6 = |m: &Matrix6<f64>| DMatrix::from_fn(6, 6, |r, c| m[(r, c)]);
        let to_dyn_vec = |v: &Vector6<f64>| DVector::from_column_slice(v.as_slice());
        let add_block = |h: &mut DMatrix<f64>, i: usize, j: usize, block: &DMatrix<f64>| {
            let mut view = h.view_mut((offsets[i], offsets[j]), (dims[i], dims[j]));
            view += block;
        };
        for i in 0..n {
            let s = sigma[i];
            if rows[i].len() < 6 || !s.is_finite() {
                continue;
            }
            let knee = (HUBER * s).max(0.25 * gate[i]);
            let (mut hh, mut gg) = (Matrix6::<f64>::zeros(), Vector6::<f64>::zeros());
            // Noise of its own plus the deviation all the scan's points share. A scan no other
            // overlaps has only the model to go by, and unknowns without a prior (a free
            // rigid correction) only the model to hold where the scans sit as a whole: those
            // keep their single-scan weights.
            let held = views[i].params.prior().is_some();
            let shared = if paired[i] && held {
                rows[i].len() as f64 * variance
            } else {
                0.0
            };
            for r in &rows[i] {
                let noise = s * s * r.cos * r.cos;
                let w = huber(r.d / r.cos, knee) / (noise + shared);
                hh += r.a * r.a.transpose() * w;
                gg -= r.a * (w * r.d);
            }
            let bt = b[i].transpose();
            add_block(&mut h, i, i, &(&bt * to_dyn6(&hh) * &b[i]));
            let mut part = g.rows_mut(offsets[i], dims[i]);
            part += &bt * to_dyn_vec(&gg);
        }
        if share > 0.0 {
            let shared = shared_patches(&means, &pairs);
            for (&(i, j), keys) in pairs.iter().zip(&shared) {
                let (si, sj) = (sigma[i], sigma[j]);
                if !(si.is_finite() && sj.is_finite()) {
                    continue;
                }
                let (mut hii, mut hij, mut hjj) = (
                    Matrix6::<f64>::zeros(),
                    Matrix6::<f64>::zeros(),
                    Matrix6::<f64>::zeros(),
                );
                let (mut gi, mut gj) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
                for k in keys {
                    let (p, q) = (&means[i][k], &means[j][k]);
                    let noise = si * si * p.cos2 / p.n as f64 + sj * sj * q.cos2 / q.n as f64;
                    let r = p.d - q.d;
                    let w = share * huber(r / noise.sqrt(), HUBER) / noise;
                    // r + a_iᵀξ_i − a_jᵀξ_j.
                    hii += p.a * p.a.transpose() * w;
                    hij -= p.a * q.a.transpose() * w;
                    hjj += q.a * q.a.transpose() * w;
                    gi -= p.a * (w * r);
                    gj += q.a * (w * r);
                }
                let (bit, bjt) = (b[i].transpose(), b[j].transpose());
                add_block(&mut h, i, i, &(&bit * to_dyn6(&hii) * &b[i]));
                let cross = &bit * to_dyn6(&hij) * &b[j];
                add_block(&mut h, j, i, &cross.transpose());
                add_block(&mut h, i, j, &cross);
                add_block(&mut h, j, j, &(&bjt * to_dyn6(&hjj) * &b[j]));
                let mut part = g.rows_mut(offsets[i], dims[i]);
                part += &bit * to_dyn_vec(&gi);
                let mut part = g.rows_mut(offsets[j], dims[j]);
                part += &bjt * to_dyn_vec(&gj);
            }
        }
        for (i, view) in views.iter().enumerate() {
            if let Some((information, offset)) = view.params.prior() {
                for k in 0..dims[i] {
                    let at = offsets[i] + k;
                    h[(at, at)] += information[k];
                    g[at] -= information[k] * offset[k];
                }
            }
            // The same small damping as the single-scan estimate: a direction no residual
            // fixes stays where it is.
            let block_trace: f64 = (0..dims[i]).map(|k| h[(offsets[i] + k, offsets[i] + k)]).sum();
            let scale = (block_trace / dims[i].max(1) as f64).max(1e-30);
            for k in 0..dims[i] {
                let at = offsets[i] + k;
                h[(at, at)] += 1e-9 * scale;
            }
        }
        let Some(factor) = h.cholesky() else {
            break;
        };
        let x = factor.solve(&g);
        let inverse = factor.inverse();
        let mut settled = true;
        for (i, view) in views.iter_mut().enumerate() {
            let step = x.rows(offsets[i], dims[i]).into_owned();
            let block = inverse.view((offsets[i], offsets[i]), (dims[i], dims[i]));
            let covariance = &b[i] * block * b[i].transpose();
            twist_covariance[i] = Matrix6::from_fn(|r, c| covariance[(r, c)]);
            let twist = &b[i] * &step;
            settled &= Vector3::new(twist[0], twist[1], twist[2]).norm() < 1e-12
                && Vector3::new(twist[3], twist[4], twist[5]).norm() < 1e-13;
            view.params.apply(&step);
        }
        let mut narrowest = true;
        for i in 0..n {
            let floor = (3.0 * sigma[i]).max(options.min_gate);
            if floor.is_finite() {
                narrowest &= gate[i] <= floor;
                gate[i] = (0.8 * gate[i]).max(floor);
            }
        }
        rows = rows_of(views, &gate);
        means = rows.iter().map(|r| patch_means(r, |row| row.patch)).collect();
        if settled && narrowest {
            break;
        }
    }
    // Where the scans ended, compared at the gate they started with.
    let final_means: Vec<BTreeMap<PatchKey, PatchMean>> = rows_of(views, &vec![options.initial_gate; n])
        .iter()
        .map(|r| patch_means(r, |row| row.patch))
        .collect();
    let rms = |rows: &[ModelRow]| {
        if rows.is_empty() {
            f64::NAN
        } else {
            (rows.iter().map(|r| r.d * r.d).sum::<f64>() / rows.len() as f64).sqrt()
        }
    };
    MultiViewResult {
        iterations,
        disagreement_before,
        disagreement_after: disagreement(&final_means, &pairs),
        deviation,
        deviation_share,
        moved,
        model_rms_after: rows.iter().map(|r| rms(r)).collect(),
        inliers: rows.iter().map(Vec::len).collect(),
        pairs,
        twist_covariance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acquisition::PositioningError;
    use crate::alignment::joint_offsets::JointOffsets;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    /// Patch means of `n` points each with noise σ, plus an offset per patch of spread `shared`.
    fn patch_values(patches: usize, n: usize, sigma: f64, shared: f64, seed: u64) -> Vec<(f64, f64)> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, sigma).unwrap();
        let offset = Normal::new(0.0, shared.max(1e-300)).unwrap();
        (0..patches)
            .map(|_| {
                let o = if shared > 0.0 {
                    offset.sample(&mut rng)
                } else {
                    0.0
                };
                let d: Vec<f64> = (0..n).map(|_| o + noise.sample(&mut rng)).collect();
                let k = n as f64;
                let m = d.iter().sum::<f64>() / k;
                let s2 = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1.0);
                (m, s2 / k)
            })
            .collect()
    }

    #[test]
    fn the_systematic_part_is_found_without_the_noise_and_none_where_there_is_none() {
        // Noise alone (0.1 mm, 12 points a patch, 5000 patches): nothing systematic, at any seed.
        for seed in 0..5 {
            let found = systematic_variance(patch_values(5000, 12, 1e-4, 0.0, seed).into_iter());
            assert_eq!(found.variance, 0.0, "seed {seed}: {found:?}");
            // The noise of a patch mean is σ²/n.
            assert!((found.noise / (1e-8 / 12.0) - 1.0).abs() < 0.05, "{found:?}");
        }
        // A shared 20 µm under 100 µm of noise (the patch mean's noise is 29 µm): found
        // within a tenth of its variance.
        let found = systematic_variance(patch_values(5000, 12, 1e-4, 2e-5, 7).into_iter());
        assert!(
            (found.variance / 4e-10 - 1.0).abs() < 0.1,
            "{:e}",
            found.variance.sqrt()
        );
    }

    fn stage(surface: &crate::surface::Surface) -> crate::cell::CellModel {
        crate::cell::CellModel::new(crate::cell::Cell::default_stage(), surface).expect("the default stage")
    }

    /// Points on the gear's faces the camera at `q` sees (twelve per face), in the camera
    /// frame.
    fn view_points(
        model: &crate::cell::CellModel,
        surface: &crate::surface::Surface,
        q: &[f64],
    ) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        let camera = model.camera_in_object(q);
        let eye = camera * Point3::origin();
        let to_camera = camera.inverse();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        (0..surface.face_count())
            .filter(|&i| surface.normals[i].dot(&(eye - surface.centroids[i]).normalize()) > 0.3)
            .flat_map(|i| {
                let [a, b, c] = surface.triangle(i);
                (0..12)
                    .map(|_| {
                        let (u, v): (f64, f64) = (rand::Rng::random(&mut rng), rand::Rng::random(&mut rng));
                        let (u, v) = if u + v > 1.0 { (1.0 - u, 1.0 - v) } else { (u, v) };
                        (
                            to_camera * (a + (b - a) * u + (c - a) * v),
                            to_camera * surface.normals[i],
                        )
                    })
                    .collect::<Vec<_>>()
            })
            .unzip()
    }

    #[test]
    fn scans_of_a_part_that_is_its_model_stay_where_the_model_put_them() {
        let surface = crate::test_support::example_surface("gear");
        let model = stage(&surface);
        let samples = ModelSamples::new(&surface, 5e-4);
        let configurations = [[0.0, 0.6, -0.5], [0.0, 0.6, 0.2], [0.0, 0.3, -0.2]];
        let clouds: Vec<_> = configurations
            .iter()
            .map(|q| view_points(&model, &surface, q))
            .collect();
        let error = PositioningError {
            linear: 5e-4,
            angular: 0.2f64.to_radians(),
        };
        let mut params: Vec<JointOffsets> = configurations
            .iter()
            .map(|q| JointOffsets::new(&model, q, &error))
            .collect();
        let mut views: Vec<ViewToAlign> = clouds
            .iter()
            .zip(params.iter_mut())
            .map(|((points, normals), p)| ViewToAlign {
                points,
                normals,
                params: p,
            })
            .collect();
        let result = align_jointly(&mut views, &samples, &MultiViewOptions::default());
        assert!(!result.moved && result.deviation == 0.0, "{result:?}");
        assert!(!result.pairs.is_empty());
        assert_eq!(result.disagreement_before, 0.0);
        for (p, q) in params.iter().zip(&configurations) {
            assert_eq!(p.q, q.to_vec());
        }
    }
}
