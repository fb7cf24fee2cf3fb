//! The part's faces in BVH leaf order, grouped in small clusters that a pose can dismiss at
//! once. A column (eq. 7) tests every face against conditions 1–3 of design §3 before any
//! shadow segment; for a cluster that lies wholly outside the depth of field or the image, or
//! whose every face is turned more than `θ_max` away from the device, those tests all fail and
//! are skipped; the other way round, where the ball lies wholly inside the image and the
//! depth of field, or every face is turned within `θ_max` of the device, those tests all pass
//! and are skipped too (`faces_toward`, `ViewCone::holds_ball`). The cluster tests are
//! conservative by a margin far above the rounding of the per-face tests, so a column is the
//! same bit for bit with and without them.
//!
//! Keeping the faces' centroids and normals in leaf order also makes a column read them from
//! consecutive memory (in face order they were a cache miss each).

use std::ops::Range;

use nalgebra::{Point3, Vector3};

/// Faces per cluster: consecutive BVH leaves, so spatially close.
const CLUSTER: usize = 32;

/// One face as a column reads it.
#[derive(Clone, Copy, Debug)]
pub struct FaceSample {
    pub centroid: Point3<f64>,
    pub normal: Vector3<f64>,
    /// The face's index in the surface.
    pub face: u32,
}

/// A run of consecutive samples with a ball around their centroids and a cone around their
/// normals.
#[derive(Clone, Debug)]
pub struct FaceCluster {
    /// Its place among the clusters.
    pub index: usize,
    pub samples: Range<usize>,
    pub centre: Point3<f64>,
    pub radius: f64,
    /// Unit mean normal.
    axis: Vector3<f64>,
    /// Largest angle between a normal and `axis` (radians); `π` where normals are not unit.
    spread: f64,
    /// `spread +` [`ANGLE_MARGIN`], and its cosine and sine.
    widened: f64,
    widened_cos_sin: (f64, f64),
}

impl FaceCluster {
    /// `v = eye − c` and `d² = |v|²`, where both incidence bounds below apply: the eye
    /// outside the cluster's ball and the normals unit (their spread under `π`).
    fn sight_of(&self, eye: &Point3<f64>) -> Option<(Vector3<f64>, f64)> {
        let v = eye - self.centre;
        let d2 = v.norm_squared();
        let usable =
            !d2.is_nan() && d2.sqrt() > self.radius * (1.0 + 1e-9) && self.spread < std::f64::consts::PI;
        usable.then_some((v, d2))
    }

    /// True only when every face of the cluster sees the point `eye` (outside the cluster's
    /// ball) at an incidence above the limit (condition 3: `∠(n, eye − p) ≤ θ_max`). By the
    /// triangle inequality of angles, `∠(n, eye − p) ≥ ∠(axis, eye − c) − spread − asin(r /
    /// |eye − c|)`, and the test asks `∠(axis, v) > S + asin(r/d)` with `S` the sum of
    /// `θ_max`, the spread and a margin of 1e-4 rad, `v = eye − c`, `d = |v|`. While
    /// `S + asin(r/d) < π` that is `axis·v < cos S·√(d² − r²) − sin S·r` (the cosine of the
    /// sum): no acos or asin per cluster and pose, which were a twentieth of a refinement's
    /// evaluation.
    pub fn faces_away_from(&self, eye: &Point3<f64>, limit: &IncidenceLimit) -> bool {
        let Some((v, d2)) = self.sight_of(eye) else {
            return false;
        };
        let r = self.radius;
        let sum = self.widened + limit.angle;
        if sum >= std::f64::consts::PI {
            return false;
        }
        let (cos_w, sin_w) = self.widened_cos_sin;
        let cos_sum = cos_w * limit.cos - sin_w * limit.sin;
        let sin_sum = sin_w * limit.cos + cos_w * limit.sin;
        // `asin(r/d) ≥ π − S` (no direction is that far from the axis): nothing is culled.
        if sum > std::f64::consts::FRAC_PI_2 && r * r >= sin_sum * sin_sum * d2 {
            return false;
        }
        self.axis.dot(&v) < cos_sum * (d2 - r * r).sqrt() - sin_sum * r
    }

    /// True only when every face of the cluster sees the point `eye` (outside the cluster's
    /// ball) within the incidence limit (condition 3 holds for each). The other side of
    /// [`faces_away_from`](Self::faces_away_from)'s bound: `∠(n, eye − p) ≤ ∠(axis, eye − c)
    /// + spread + asin(r/d)`, so it asks `∠(axis, v) < A − asin(r/d)` with `A = θ_max −`
    /// the spread and the margin, i.e. (the cosine of the difference, both angles in
    /// `[0, π/2)`) `axis·v > cos A·√(d² − r²) + sin A·r`.
    pub fn faces_toward(&self, eye: &Point3<f64>, limit: &IncidenceLimit) -> bool {
        let Some((v, d2)) = self.sight_of(eye) else {
            return false;
        };
        let r = self.radius;
        let a = limit.angle - self.widened;
        if !(a > 0.0 && a < std::f64::consts::FRAC_PI_2) {
            return false;
        }
        let (cos_w, sin_w) = self.widened_cos_sin;
        let cos_a = limit.cos * cos_w + limit.sin * sin_w;
        let sin_a = limit.sin * cos_w - limit.cos * sin_w;
        // `asin(r/d) ≥ A`: some direction from the ball may be as far from the axis as `A`.
        if r * r >= sin_a * sin_a * d2 {
            return false;
        }
        self.axis.dot(&v) > cos_a * (d2 - r * r).sqrt() + sin_a * r
    }
}

/// The margin (radians) of the clusters' incidence bounds over what the per-face test
/// computes. The spread is an acos of `n·axis`, and a normal `1 ± δ` long (unit within the
/// 1e-9 the clusters accept) moves a small angle by up to `√(2δ)` ≈ 4.5e-5 rad; the acos's own
/// rounding near 0 is some 1e-8.
const ANGLE_MARGIN: f64 = 1e-4;

/// The incidence limit `θ_max` of condition 3 (radians), with its cosine and sine.
#[derive(Clone, Copy, Debug)]
pub struct IncidenceLimit {
    angle: f64,
    cos: f64,
    sin: f64,
}

impl IncidenceLimit {
    pub fn new(angle: f64) -> Self {
        IncidenceLimit {
            angle,
            cos: angle.cos(),
            sin: angle.sin(),
        }
    }

    /// `cos θ_max`, the per-face test's bound.
    #[inline]
    pub fn cos(&self) -> f64 {
        self.cos
    }
}

/// The part's faces in leaf order, clustered.
#[derive(Clone, Debug)]
pub struct FaceClusters {
    samples: Vec<FaceSample>,
    clusters: Vec<FaceCluster>,
}

impl FaceClusters {
    /// The faces in the order `order` (face indices, each once), with their centroids and
    /// normals.
    pub fn new(order: &[u32], centroids: &[Point3<f64>], normals: &[Vector3<f64>]) -> Self {
        let samples: Vec<FaceSample> = order
            .iter()
            .map(|&f| FaceSample {
                centroid: centroids[f as usize],
                normal: normals[f as usize],
                face: f,
            })
            .collect();
        let clusters = (0..samples.len())
            .step_by(CLUSTER)
            .enumerate()
            .map(|(k, start)| cluster(&samples, k, start..(start + CLUSTER).min(samples.len())))
            .collect();
        FaceClusters { samples, clusters }
    }

    pub fn clusters(&self) -> &[FaceCluster] {
        &self.clusters
    }

    pub fn samples(&self, cluster: &FaceCluster) -> &[FaceSample] {
        &self.samples[cluster.samples.clone()]
    }
}

fn cluster(samples: &[FaceSample], index: usize, range: Range<usize>) -> FaceCluster {
    let run = &samples[range.clone()];
    let (mut lo, mut hi) = (Point3::from([f64::MAX; 3]), Point3::from([f64::MIN; 3]));
    let mut sum = Vector3::zeros();
    let mut unit = true;
    for s in run {
        lo = lo.inf(&s.centroid);
        hi = hi.sup(&s.centroid);
        sum += s.normal;
        unit &= (s.normal.norm() - 1.0).abs() < 1e-9;
    }
    let centre = nalgebra::center(&lo, &hi);
    let radius = run
        .iter()
        .map(|s| (s.centroid - centre).norm())
        .fold(0.0, f64::max)
        * (1.0 + 1e-12);
    let length = sum.norm();
    let (axis, spread) = if unit && length > 1e-6 * run.len() as f64 {
        let axis = sum / length;
        let spread = run
            .iter()
            .map(|s| s.normal.dot(&axis).clamp(-1.0, 1.0).acos())
            .fold(0.0, f64::max)
            + 1e-9;
        (axis, spread)
    } else {
        (Vector3::z(), std::f64::consts::PI)
    };
    let widened = spread + ANGLE_MARGIN;
    FaceCluster {
        index,
        samples: range,
        centre,
        radius,
        axis,
        spread,
        widened,
        widened_cos_sin: (widened.cos(), widened.sin()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// 40 faces with centroids within 1 cm of the origin and unit normals about `base`
    /// (perturbed by up to `spread` per component before normalising).
    fn random_patch(rng: &mut rand_chacha::ChaCha8Rng, base: Vector3<f64>, spread: f64) -> FaceClusters {
        let n = 40;
        let centroids: Vec<Point3<f64>> = (0..n)
            .map(|_| {
                Point3::new(
                    rng.random_range(-0.01..0.01),
                    rng.random_range(-0.01..0.01),
                    rng.random_range(-0.01..0.01),
                )
            })
            .collect();
        let normals: Vec<Vector3<f64>> = (0..n)
            .map(|_| {
                (base
                    + spread
                        * Vector3::<f64>::new(
                            rng.random_range(-1.0..1.0),
                            rng.random_range(-1.0..1.0),
                            rng.random_range(-1.0..1.0),
                        ))
                .normalize()
            })
            .collect();
        let order: Vec<u32> = (0..n as u32).collect();
        FaceClusters::new(&order, &centroids, &normals)
    }

    #[test]
    fn a_cluster_facing_away_holds_no_face_within_the_incidence_limit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let limit = 60f64.to_radians();
        let (mut culled, mut agreed) = (0, 0);
        for _ in 0..300 {
            // A patch of faces around a random normal, spread up to ~40°.
            let base = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let spread = rng.random_range(0.0..0.7);
            let clusters = random_patch(&mut rng, base, spread);
            for _ in 0..20 {
                let eye = Point3::new(
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                );
                for c in clusters.clusters() {
                    let away = c.faces_away_from(&eye, &IncidenceLimit::new(limit));
                    // The angles' own test, `∠(axis, v) − spread − asin(r/d)` against the
                    // limit and the margin: the same verdict wherever it is not within 1e-9.
                    let v = eye - c.centre;
                    let d = v.norm();
                    if d > c.radius * (1.0 + 1e-9) {
                        let tilt = (c.axis.dot(&v) / d).clamp(-1.0, 1.0).acos();
                        let excess = tilt - c.spread - (c.radius / d).asin() - limit - ANGLE_MARGIN;
                        if excess.abs() > 1e-9 {
                            assert_eq!(away, excess > 0.0, "excess {excess}");
                            agreed += 1;
                        }
                    }
                    if !away {
                        continue;
                    }
                    culled += 1;
                    for s in clusters.samples(c) {
                        let u = eye - s.centroid;
                        assert!(
                            s.normal.dot(&u) < limit.cos() * u.norm(),
                            "a culled face is within the limit"
                        );
                    }
                }
            }
        }
        assert!(culled > 500, "clusters are culled: {culled}");
        assert!(agreed > 5000, "{agreed} verdicts compared");
    }

    #[test]
    fn a_cluster_facing_the_eye_holds_only_faces_within_the_incidence_limit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let limit = 60f64.to_radians();
        let (mut settled, mut agreed) = (0, 0);
        for _ in 0..300 {
            // A patch of faces around the +z normal, spread up to ~30°, seen from above.
            let spread = rng.random_range(0.0..0.5);
            let clusters = random_patch(&mut rng, Vector3::z(), spread);
            for _ in 0..20 {
                let eye = Point3::new(
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.1..0.5),
                );
                for c in clusters.clusters() {
                    let toward = c.faces_toward(&eye, &IncidenceLimit::new(limit));
                    assert!(!(toward && c.faces_away_from(&eye, &IncidenceLimit::new(limit))));
                    // The angles' own test, `∠(axis, v) + spread + asin(r/d)` against the
                    // limit less the margin: the same verdict wherever it is not within 1e-9.
                    let v = eye - c.centre;
                    let d = v.norm();
                    if d > c.radius * (1.0 + 1e-9) {
                        let tilt = (c.axis.dot(&v) / d).clamp(-1.0, 1.0).acos();
                        let room = limit - ANGLE_MARGIN - c.spread - (c.radius / d).asin() - tilt;
                        if room.abs() > 1e-9 {
                            assert_eq!(toward, room > 0.0, "room {room}");
                            agreed += 1;
                        }
                    }
                    if !toward {
                        continue;
                    }
                    settled += 1;
                    for s in clusters.samples(c) {
                        let u = eye - s.centroid;
                        assert!(
                            s.normal.dot(&u) >= limit.cos() * u.norm(),
                            "a settled face is beyond the limit"
                        );
                    }
                }
            }
        }
        assert!(settled > 500, "clusters are settled: {settled}");
        assert!(agreed > 5000, "{agreed} verdicts compared");
    }

    #[test]
    fn clusters_hold_every_face_once_in_the_order_given() {
        let n = 100;
        let centroids: Vec<Point3<f64>> = (0..n).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        let normals = vec![Vector3::z(); n];
        let order: Vec<u32> = (0..n as u32).rev().collect();
        let c = FaceClusters::new(&order, &centroids, &normals);
        let faces: Vec<u32> = c
            .clusters()
            .iter()
            .flat_map(|k| c.samples(k).iter().map(|s| s.face))
            .collect();
        assert_eq!(faces, order);
        assert_eq!(c.clusters().len(), n.div_ceil(CLUSTER));
        for k in c.clusters() {
            for s in c.samples(k) {
                assert!((s.centroid - k.centre).norm() <= k.radius);
            }
        }
    }
}
