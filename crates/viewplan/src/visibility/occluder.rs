//! Occluders of the cell (fixture, stage links, extra meshes) for condition 4 of design §3:
//! does a shadow segment pass through a solid? Analytic boxes, cylinders and spheres are
//! tested exactly in their own frames; meshes through their own BVH.

use std::sync::Arc;

use nalgebra::{Point3, Vector3};

use super::segment_bvh::SegmentMesh;
use crate::geometry::Pose;
use crate::mesh::MeshError;
use crate::shape::{Shape, ShapeMesh};
use crate::surface::Surface;

/// The shape of an occluder, in its own frame.
#[derive(Debug)]
pub enum OccluderShape {
    /// A box centred on its frame's origin, with these half extents.
    Cuboid { half_extents: Vector3<f64> },
    /// A solid cylinder about its frame's z axis, centred on the origin.
    Cylinder { radius: f64, half_height: f64 },
    /// A solid sphere about the origin.
    Sphere { radius: f64 },
    /// A triangle mesh with its own BVH (exact segment test).
    Mesh(Box<SegmentMesh>),
}

impl OccluderShape {
    /// The occluder of a primitive shape, or of a mesh shape whose triangles are `mesh`
    /// (loaded once by the caller, who may need them for collisions too).
    pub fn of(shape: &Shape, mesh: Option<&ShapeMesh>) -> Result<OccluderShape, MeshError> {
        Ok(match shape {
            Shape::Box { size } => OccluderShape::Cuboid {
                half_extents: Vector3::from(*size) * 0.5,
            },
            Shape::Cylinder { radius, length } => OccluderShape::Cylinder {
                radius: *radius,
                half_height: 0.5 * length,
            },
            Shape::Sphere { radius } => OccluderShape::Sphere { radius: *radius },
            Shape::Mesh { path, scale } => {
                let m = ShapeMesh::or_load(mesh, path, scale)?;
                OccluderShape::Mesh(Box::new(SegmentMesh::new(&m.corners())))
            }
        })
    }

    /// A ball (centre and radius in the shape's frame) holding the whole shape.
    fn bounding_ball(&self) -> (Point3<f64>, f64) {
        match self {
            OccluderShape::Cuboid { half_extents } => (Point3::origin(), half_extents.norm()),
            OccluderShape::Cylinder { radius, half_height } => (Point3::origin(), radius.hypot(*half_height)),
            OccluderShape::Sphere { radius } => (Point3::origin(), *radius),
            OccluderShape::Mesh(mesh) => mesh.bounding_ball(),
        }
    }
}

/// An occluder placed in the object frame: `pose` is the shape's frame in `O`.
#[derive(Clone, Debug)]
pub struct Occluder {
    pub shape: Arc<OccluderShape>,
    pub pose: Pose,
    /// `pose⁻¹`, computed once: a segment test maps its ends into the shape's frame.
    to_shape: Pose,
    /// A ball in `O` holding the occluder (centre, radius).
    ball: (Point3<f64>, f64),
}

impl Occluder {
    pub fn new(shape: Arc<OccluderShape>, pose: Pose) -> Self {
        let (centre, radius) = shape.bounding_ball();
        Occluder {
            shape,
            to_shape: pose.inverse(),
            ball: (pose * centre, radius),
            pose,
        }
    }

    /// False only when the occluder certainly blocks no segment from `eye` to any point
    /// within `radius` of `centre`: its ball is farther than `radius` plus its own radius
    /// from the segment `eye–centre` (every such segment lies within `radius` of it).
    pub fn may_block_between(&self, eye: &Point3<f64>, centre: &Point3<f64>, radius: f64) -> bool {
        let (o, r) = self.ball;
        let d = centre - eye;
        let t = ((o - eye).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        let t = if t.is_nan() { 0.0 } else { t };
        let gap = (o - (eye + d * t)).norm();
        gap <= (radius + r) * (1.0 + 1e-9) + 1e-9
    }

    /// A surface (e.g. an extra occluder mesh, already in the object frame) as an occluder.
    pub fn of_surface(surface: &Surface) -> Self {
        Occluder::new(
            Arc::new(OccluderShape::Mesh(Box::new(SegmentMesh::new(
                &(0..surface.face_count())
                    .map(|i| surface.triangle(i))
                    .collect::<Vec<_>>(),
            )))),
            Pose::identity(),
        )
    }

    /// Does the segment `a → b` (object frame) pass through the occluder?
    pub fn blocks(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        self.blocks_in_shape_frame(&(self.to_shape * a), &(self.to_shape * b))
    }

    /// [`blocks`](Self::blocks) for the segment's ends already in the shape's frame.
    fn blocks_in_shape_frame(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let (a, b) = (*a, *b);
        let d = b - a;
        match &*self.shape {
            OccluderShape::Cuboid { half_extents } => {
                let mut t = (0.0f64, 1.0f64);
                for k in 0..3 {
                    match clip_to_slab(a[k], d[k], half_extents[k], t) {
                        Some(inside) => t = inside,
                        None => return false,
                    }
                }
                true
            }
            OccluderShape::Cylinder { radius, half_height } => {
                let Some((t0, t1)) = clip_to_slab(a.z, d.z, *half_height, (0.0, 1.0)) else {
                    return false;
                };
                let qa = d.x * d.x + d.y * d.y;
                let qb = 2.0 * (a.x * d.x + a.y * d.y);
                let qc = a.x * a.x + a.y * a.y - radius * radius;
                interval_overlaps_quadratic(qa, qb, qc, t0, t1)
            }
            OccluderShape::Sphere { radius } => {
                let qa = d.norm_squared();
                let qb = 2.0 * a.coords.dot(&d);
                let qc = a.coords.norm_squared() - radius * radius;
                interval_overlaps_quadratic(qa, qb, qc, 0.0, 1.0)
            }
            OccluderShape::Mesh(mesh) => !mesh.segment_clear(&a, &b),
        }
    }
}

/// An occluder as seen from one eye (a device centre, for one pose): the cone of directions
/// from the eye that meet its bounding ball. A shadow segment from the eye whose direction
/// leaves the cone misses the ball, hence the occluder — a dot product and a cross term
/// instead of a test in the shape's frame, for what most segments of a pose are.
#[derive(Clone, Debug)]
pub struct OccluderInSight {
    occluder: Occluder,
    eye: Point3<f64>,
    /// The eye in the shape's frame, mapped once for all the segments of a pose.
    eye_in_shape: Point3<f64>,
    /// Unit direction from the eye to the ball's centre.
    axis: Vector3<f64>,
    /// `r²` and `D² − r²` of the ball (radius `r` grown by a margin, centre at `D`); `None`
    /// when the eye is inside it (every direction may meet it).
    cone: Option<(f64, f64)>,
}

impl OccluderInSight {
    pub fn new(occluder: Occluder, eye: Point3<f64>) -> Self {
        let (centre, radius) = occluder.ball;
        let to_centre = centre - eye;
        let distance = to_centre.norm();
        // The margin (1e-9 of the radius, 1e-7 of the distance, i.e. 1e-7 rad) dwarfs the
        // rounding of the test below, so every direction it rejects truly misses the ball.
        let r = radius * (1.0 + 1e-9) + 1e-7 * distance;
        let cone = (distance > r).then_some((r * r, distance * distance - r * r));
        OccluderInSight {
            axis: to_centre / distance.max(f64::MIN_POSITIVE),
            eye_in_shape: occluder.to_shape * eye,
            occluder,
            eye,
            cone,
        }
    }

    /// Does the segment from the eye to `to` pass through the occluder? The verdict of
    /// [`Occluder::blocks`], which runs only for segments inside the cone.
    #[inline]
    pub fn blocks_to(&self, to: &Point3<f64>) -> bool {
        if let Some((r2, far2)) = self.cone {
            let d = to - self.eye;
            let along = d.dot(&self.axis);
            // The ball lies wholly ahead (its points have `along ≥ D − r > 0`); within the
            // cone `tan²θ = perp²/along² ≤ r²/(D² − r²)`.
            if along <= 0.0 || (d - self.axis * along).norm_squared() * far2 > along * along * r2 {
                return false;
            }
        }
        self.occluder
            .blocks_in_shape_frame(&self.eye_in_shape, &(self.occluder.to_shape * to))
    }
}

/// Which of one eye's occluders in sight may block a segment from the eye to some point of
/// one ball (a face cluster's start points): bit `k` for occluder `k`, those past the 63rd
/// always kept. A pose's occluders are filtered for the whole part's ball; the stage's links
/// sit under the part, so for a cluster higher up they are out of the way, and its segments
/// skip their cone tests: in `bench refine` on the rabbit, 76 900 occluder tests per
/// evaluation became 5 300.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OccluderSubset(u64);

impl OccluderSubset {
    /// Every occluder (no ball known).
    pub const ALL: OccluderSubset = OccluderSubset(u64::MAX);

    /// The occluders of `occluders` (all seen from one eye) that may block a segment from
    /// the eye to a point within `radius` of `centre` ([`Occluder::may_block_between`]).
    pub fn near(occluders: &[OccluderInSight], centre: &Point3<f64>, radius: f64) -> Self {
        let mut bits = 0u64;
        for (k, o) in occluders.iter().enumerate().take(Self::BITS) {
            if o.occluder.may_block_between(&o.eye, centre, radius) {
                bits |= 1 << k;
            }
        }
        OccluderSubset(bits)
    }

    /// Occluders past this many are always in the subset.
    const BITS: usize = 63;

    /// Is occluder `k` in the subset?
    #[inline]
    pub fn holds(self, k: usize) -> bool {
        k >= Self::BITS || (self.0 >> k) & 1 == 1
    }

    /// Does an occluder of the subset block the segment from the eye to `to`? The verdict
    /// of [`OccluderInSight::blocks_to`] over all of `occluders` when `to` lies in the ball
    /// the subset was made for.
    #[inline]
    pub fn any_blocks_to(self, occluders: &[OccluderInSight], to: &Point3<f64>) -> bool {
        occluders
            .iter()
            .enumerate()
            .any(|(k, o)| self.holds(k) && o.blocks_to(to))
    }
}

/// The part `[t0, t1]` of the segment `a + t·d` inside the slab `|x| ≤ h` of one axis, or
/// `None` when it misses the slab (the slab test of boxes and cylinders' end caps).
fn clip_to_slab(a: f64, d: f64, h: f64, (t0, t1): (f64, f64)) -> Option<(f64, f64)> {
    if d.abs() < 1e-300 {
        return (a.abs() <= h).then_some((t0, t1));
    }
    let (mut ta, mut tb) = ((-h - a) / d, (h - a) / d);
    if ta > tb {
        std::mem::swap(&mut ta, &mut tb);
    }
    let (t0, t1) = (t0.max(ta), t1.min(tb));
    (t0 <= t1).then_some((t0, t1))
}

/// Is `q(t) = qa·t² + qb·t + qc ≤ 0` for some `t ∈ [t0, t1]`?
fn interval_overlaps_quadratic(qa: f64, qb: f64, qc: f64, t0: f64, t1: f64) -> bool {
    if qa < 1e-300 {
        return qc <= 0.0 || qb * t0 + qc <= 0.0 || qb * t1 + qc <= 0.0;
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return false;
    }
    let s = disc.sqrt();
    let (r0, r1) = ((-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa));
    r0 <= t1 && r1 >= t0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_blocks_exactly_the_segments_through_it() {
        let b = Occluder::new(
            Arc::new(
                OccluderShape::of(
                    &Shape::Box {
                        size: [0.2, 0.1, 0.02],
                    },
                    None,
                )
                .unwrap(),
            ),
            Pose::translation(0.0, 0.0, 0.5),
        );
        // Straight through the middle, through a corner region, past an edge, stopping short.
        assert!(b.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(0.0, 0.0, 1.0)));
        assert!(b.blocks(&Point3::new(0.099, 0.049, 0.0), &Point3::new(0.099, 0.049, 1.0)));
        assert!(!b.blocks(&Point3::new(0.101, 0.0, 0.0), &Point3::new(0.101, 0.0, 1.0)));
        assert!(!b.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(0.0, 0.0, 0.489)));
        // Parallel to a face, inside and outside its slab.
        assert!(b.blocks(&Point3::new(-1.0, 0.0, 0.5), &Point3::new(1.0, 0.0, 0.5)));
        assert!(!b.blocks(&Point3::new(-1.0, 0.0, 0.52), &Point3::new(1.0, 0.0, 0.52)));
    }

    /// A box, a cylinder, a sphere and a one-triangle mesh, a few centimetres each.
    fn one_of_each_shape() -> [OccluderShape; 4] {
        [
            OccluderShape::Cuboid {
                half_extents: Vector3::new(0.05, 0.02, 0.03),
            },
            OccluderShape::Cylinder {
                radius: 0.03,
                half_height: 0.06,
            },
            OccluderShape::Sphere { radius: 0.04 },
            OccluderShape::Mesh(Box::new(SegmentMesh::new(&[[
                Point3::new(-0.05, -0.05, 0.0),
                Point3::new(0.05, -0.05, 0.0),
                Point3::new(0.0, 0.06, 0.01),
            ]]))),
        ]
    }

    #[test]
    fn an_occluder_dismissed_for_a_ball_blocks_no_segment_into_it() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let shapes = one_of_each_shape();
        let mut r = || rng.random_range(-0.4..0.4);
        let (mut dismissed, mut kept_and_blocking) = (0, 0);
        for shape in shapes {
            let shape = Arc::new(shape);
            for _ in 0..400 {
                let pose = Pose::new(Vector3::new(r(), r(), r()), Vector3::new(r(), r(), r()) * 4.0);
                let o = Occluder::new(shape.clone(), pose);
                let (eye, centre, radius) =
                    (Point3::new(r(), r(), r()) * 2.0, Point3::new(r(), r(), r()), 0.1);
                let may = o.may_block_between(&eye, &centre, radius);
                dismissed += usize::from(!may);
                for _ in 0..30 {
                    let d = Vector3::new(r(), r(), r());
                    if d.norm() > 0.4 {
                        continue;
                    }
                    let end = centre + d * (radius / 0.4);
                    let blocks = o.blocks(&eye, &end);
                    assert!(may || !blocks, "a dismissed occluder blocks");
                    kept_and_blocking += usize::from(blocks);
                }
            }
        }
        assert!(
            dismissed > 200 && kept_and_blocking > 100,
            "{dismissed} {kept_and_blocking}"
        );
    }

    #[test]
    fn an_occluder_in_sight_blocks_exactly_what_the_occluder_blocks() {
        // Every shape at random poses, seen from eyes near and far (some inside its ball),
        // segments aimed at random points around the ball and at its rim (grazing): the
        // cone's verdict is the shape test's, and the cone rejects most segments.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let shapes = one_of_each_shape();
        let (mut rejected, mut blocked) = (0, 0);
        for shape in shapes {
            let shape = Arc::new(shape);
            for _ in 0..200 {
                let mut r = || rng.random_range(-0.4..0.4);
                let pose = Pose::new(Vector3::new(r(), r(), r()), Vector3::new(r(), r(), r()) * 4.0);
                let o = Occluder::new(shape.clone(), pose);
                let (centre, radius) = o.ball;
                let eye = centre + Vector3::new(r(), r(), r()) * rng.random_range(0.1..3.0);
                let seen = OccluderInSight::new(o.clone(), eye);
                for k in 0..40 {
                    let mut r = || rng.random_range(-1.0..1.0);
                    let dir = Vector3::new(r(), r(), r()).normalize();
                    // Half the ends around the ball, half just past its rim as seen from
                    // the eye (the cone's edge).
                    let end = if k % 2 == 0 {
                        centre + dir * radius * 3.0 * rng.random_range(0.0..1.0)
                    } else {
                        let axis = (centre - eye).normalize();
                        let across = (dir - axis * dir.dot(&axis)).normalize();
                        let rim = centre + across * radius * rng.random_range(0.999..1.001);
                        eye + (rim - eye) * rng.random_range(0.5..2.0)
                    };
                    let exact = o.blocks(&eye, &end);
                    assert_eq!(seen.blocks_to(&end), exact, "eye {eye:?} end {end:?}");
                    blocked += usize::from(exact);
                    rejected += usize::from(seen.cone.is_some_and(|(r2, far2)| {
                        let d = end - eye;
                        let along = d.dot(&seen.axis);
                        along <= 0.0 || (d - seen.axis * along).norm_squared() * far2 > along * along * r2
                    }));
                }
            }
        }
        assert!(
            rejected > 5000 && blocked > 1000,
            "{rejected} rejected, {blocked} blocked"
        );
    }

    #[test]
    fn a_subset_blocks_what_all_occluders_block_within_its_ball() {
        // Occluders of every shape around a small ball (a cluster's start points), seen from
        // eyes all round: for points in the ball the subset's verdict is that of every
        // occluder, and it leaves some occluders out. Past the 63rd, all are kept.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut left_out, mut blocked) = (0, 0);
        for round in 0..300 {
            let count = if round % 50 == 0 { 70 } else { 6 };
            let placed: Vec<Occluder> = (0..count)
                .map(|k| {
                    let mut r = || rng.random_range(-0.3..0.3);
                    let shape = Vec::from(one_of_each_shape()).swap_remove(k % 4);
                    Occluder::new(
                        Arc::new(shape),
                        Pose::new(Vector3::new(r(), r(), r()), Vector3::new(r(), r(), r()) * 8.0),
                    )
                })
                .collect();
            let mut r = || rng.random_range(-1.0..1.0);
            let eye = Point3::new(r(), r(), r()) * 0.8;
            let (centre, radius) = (Point3::new(r(), r(), r()) * 0.1, 0.02);
            let seen: Vec<OccluderInSight> = placed
                .iter()
                .map(|o| OccluderInSight::new(o.clone(), eye))
                .collect();
            let subset = OccluderSubset::near(&seen, &centre, radius);
            left_out += (0..count).filter(|&k| !subset.holds(k)).count();
            assert!((OccluderSubset::BITS..count).all(|k| subset.holds(k)));
            for _ in 0..40 {
                let d = Vector3::new(r(), r(), r());
                if d.norm() > 1.0 {
                    continue;
                }
                let to = centre + d * radius;
                let all = seen.iter().any(|o| o.blocks_to(&to));
                assert_eq!(subset.any_blocks_to(&seen, &to), all);
                assert_eq!(OccluderSubset::ALL.any_blocks_to(&seen, &to), all);
                blocked += usize::from(all);
            }
        }
        assert!(
            left_out > 1000 && blocked > 300,
            "{left_out} left out, {blocked} blocked"
        );
    }

    #[test]
    fn occluder_primitives_match_geometry() {
        let cyl = Occluder::new(
            Arc::new(OccluderShape::Cylinder {
                radius: 0.01,
                half_height: 0.02,
            }),
            Pose::identity(),
        );
        assert!(cyl.blocks(&Point3::new(-1.0, 0.0, 0.0), &Point3::new(1.0, 0.0, 0.0)));
        assert!(!cyl.blocks(&Point3::new(-1.0, 0.011, 0.0), &Point3::new(1.0, 0.011, 0.0)));
        assert!(!cyl.blocks(&Point3::new(-1.0, 0.0, 0.021), &Point3::new(1.0, 0.0, 0.021)));
        assert!(cyl.blocks(&Point3::new(0.0, 0.0, -1.0), &Point3::new(0.0, 0.0, 1.0)));
        assert!(
            !cyl.blocks(&Point3::new(0.0, 0.0, 0.5), &Point3::new(0.0, 0.0, 0.03)),
            "segment ends before it"
        );
        let sph = Occluder::new(
            Arc::new(OccluderShape::Sphere { radius: 0.1 }),
            Pose::translation(1.0, 0.0, 0.0),
        );
        assert!(sph.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(2.0, 0.05, 0.0)));
        assert!(!sph.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(2.0, 0.25, 0.0)));
    }
}
