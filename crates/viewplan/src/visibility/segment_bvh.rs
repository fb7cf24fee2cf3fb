//! Shadow segments through a BVH (design §3, condition 4), exactly: `obvhs`'s compressed-wide
//! BVH (CWBVH, the fastest CPU traverser measured for this project) only proposes triangles,
//! and the exact test of `segment_triangle` decides. So the answer is the brute-force answer
//! bit for bit, whatever the traversal order or the thread count.
//!
//! The traversal is f32 and was never meant to be conservative, so four things make it so:
//! - the ray is the segment clipped (in f64) to the mesh's bounding box widened by 1 %, so
//!   it is never much longer than the mesh (the exact test still gets the whole segment);
//! - its boxes are built over each triangle's f64 bounding box widened by `WIDEN·(1 + size)`
//!   (1 µm for a part of a few cm), far above the f32 rounding of the boxes (≈ 6e-8 of a
//!   coordinate) and of the slab test (≈ 2.4e-7 of the ray's length, at most the widened box's
//!   diagonal);
//! - it clamps inverse direction components below f32's epsilon to `1/ε`, which on an axis
//!   the ray barely moves along would shrink the slab interval: a widening ≥ 2.4e-7 m keeps
//!   the clamped interval over the whole ray;
//! - it skips boxes met only within `1e-4` of the ray's origin: the ray starts a little
//!   before the segment (`LEAD`), so every box the segment meets is met beyond that.

use glam::Vec3A;
use nalgebra::Point3;
use obvhs::aabb::Aabb;
use obvhs::ray::Ray;

use super::box_hierarchy::BoxHierarchy;
use super::segment_triangle::{ShadowMesh, P3};

/// The ray starts this fraction of the segment's length before it (obvhs skips boxes before
/// `t = 1e-4`).
const LEAD: f32 = 1e-3;
/// Boxes are widened by `WIDEN · (1 + largest |coordinate|)` metres.
const WIDEN: f64 = 1e-6;
/// The ray ends this fraction of its length beyond the segment (f32 rounding of `t`).
const TRAIL: f32 = 1e-5;

/// A triangle mesh with a CWBVH for exact segment queries.
#[derive(Clone)]
pub struct SegmentMesh {
    /// The triangles in the BVH's leaf order: a leaf's triangles are read from consecutive
    /// memory (indexed by original number they were a cache miss each, a sixth of the time).
    mesh: ShadowMesh,
    bvh: BoxHierarchy,
    /// `position[i]`: where original triangle `i` sits in `mesh`.
    position: Vec<u32>,
    /// The mesh's bounding box widened by 1 % of its size (and the boxes' widening): rays
    /// are clipped to it.
    lo: P3,
    hi: P3,
}

impl std::fmt::Debug for SegmentMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SegmentMesh({} triangles)", self.mesh.len())
    }
}

impl SegmentMesh {
    /// A mesh of separate triangles.
    pub fn new(corners: &[[Point3<f64>; 3]]) -> Self {
        Self::of(ShadowMesh::new(corners))
    }

    /// The BVH over a prepared mesh.
    pub fn of(mesh: ShadowMesh) -> Self {
        let margin = WIDEN * (1.0 + mesh.extent());
        let boxes: Vec<Aabb> = (0..mesh.len())
            .map(|i| {
                let t = mesh.triangle(i);
                let lo = [0, 1, 2].map(|k| (t[0][k].min(t[1][k]).min(t[2][k]) - margin) as f32);
                let hi = [0, 1, 2].map(|k| (t[0][k].max(t[1][k]).max(t[2][k]) + margin) as f32);
                Aabb::new(Vec3A::from(lo), Vec3A::from(hi))
            })
            .collect();
        let bvh = BoxHierarchy::new(&boxes);
        let mesh = mesh.reordered(bvh.primitive_indices());
        let mut position = vec![0u32; mesh.len()];
        for (k, &i) in bvh.primitive_indices().iter().enumerate() {
            position[i as usize] = k as u32;
        }
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for v in mesh.triangles().iter().flatten() {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        let pad = 0.01 * (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max) + 2.0 * margin;
        SegmentMesh {
            mesh,
            bvh,
            position,
            lo: lo.map(|v| v - pad),
            hi: hi.map(|v| v + pad),
        }
    }

    /// A ball holding every triangle (centre, radius), in the mesh's frame.
    pub fn bounding_ball(&self) -> (Point3<f64>, f64) {
        let centre = Point3::from([0, 1, 2].map(|k| 0.5 * (self.lo[k] + self.hi[k])));
        let half = nalgebra::Vector3::from([0, 1, 2].map(|k| 0.5 * (self.hi[k] - self.lo[k])));
        if self.is_empty() {
            return (Point3::origin(), 0.0);
        }
        (centre, half.norm() * (1.0 + 1e-9))
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.mesh.is_empty()
    }

    /// The corners of triangle `i`.
    pub fn triangle(&self, i: usize) -> &[P3; 3] {
        self.mesh.triangle(self.position[i] as usize)
    }

    /// The triangles in BVH leaf order (triangle `k` is `leaf_order()[k]`).
    pub fn leaf_triangles(&self) -> &[[P3; 3]] {
        self.mesh.triangles()
    }

    /// Triangle indices in BVH leaf order (spatially coherent: consecutive segments to nearby
    /// faces traverse the same nodes).
    pub fn leaf_order(&self) -> &[u32] {
        self.bvh.primitive_indices()
    }

    /// True when no triangle meets the closed segment `a–b`.
    pub fn segment_clear(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        self.segment_clear_up_to(a, b, 1.0)
    }

    /// The same answer as [`segment_clear`](Self::segment_clear), for a segment whose points
    /// nearer `b` than `clear_near_b` the caller knows to meet no triangle (a face's certified
    /// clear reach, `clear_cones`): only the rest is traversed, where the hierarchy is sparse.
    pub fn segment_clear_beyond(&self, a: &Point3<f64>, b: &Point3<f64>, clear_near_b: f64) -> bool {
        let length = (b - a).norm();
        if clear_near_b >= length {
            return true;
        }
        self.segment_clear_up_to(a, b, 1.0 - clear_near_b / length)
    }

    /// True when no triangle meets the closed segment `a–b`, given that none meets its points
    /// `a + t·(b − a)` with `t > t_end`: the traversal covers `t ≤ t_end`, and each triangle
    /// it proposes is tested exactly against the whole segment.
    fn segment_clear_up_to(&self, a: &Point3<f64>, b: &Point3<f64>, t_end: f64) -> bool {
        let (pa, pb): (P3, P3) = ([a.x, a.y, a.z], [b.x, b.y, b.z]);
        if self.mesh.is_empty() {
            return true;
        }
        let d = b - a;
        // The part of the segment in the widened bounding box: none, no triangle met.
        let (mut t0, mut t1) = (0.0f64, t_end);
        for k in 0..3 {
            if d[k] == 0.0 {
                if a[k] < self.lo[k] || a[k] > self.hi[k] {
                    return true;
                }
                continue;
            }
            let (u, v) = ((self.lo[k] - a[k]) / d[k], (self.hi[k] - a[k]) / d[k]);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
        if t0.is_nan() || t1.is_nan() || t0 > t1 {
            return true;
        }
        let (start, end) = (a + d * t0, a + d * t1);
        let o = Vec3A::new(start.x as f32, start.y as f32, start.z as f32);
        let e = Vec3A::new(end.x as f32, end.y as f32, end.z as f32);
        let dir = e - o;
        let ray = Ray::new(o - dir * LEAD, dir, 0.0, 1.0 + LEAD + TRAIL);
        self.bvh.ray_traverse_miss(ray, |_, id| {
            // `id` is the leaf position, which is where `mesh` keeps the triangle.
            if self.mesh.blocks(id, &pa, &pb) {
                0.0
            } else {
                f32::INFINITY
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface;
    use rand::{Rng, SeedableRng};

    fn gear_mesh() -> (crate::surface::Surface, ShadowMesh) {
        let s = example_surface("gear");
        let mesh = ShadowMesh::indexed(
            s.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
            s.triangles.clone(),
        );
        (s, mesh)
    }

    #[test]
    fn bvh_equals_brute_force_on_a_part_and_on_axis_aligned_segments() {
        let (s, mesh) = gear_mesh();
        let bvh = SegmentMesh::of(mesh.clone());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let c = s.bbox_center();
        let mut blocked = 0;
        for n in 0..3000 {
            let i = rng.random_range(0..s.face_count());
            let b = s.centroids[i] + s.normals[i] * 1e-4 * s.diagonal();
            let mut a = c + nalgebra::Vector3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
            );
            if n % 3 == 0 {
                // Axis-aligned: two coordinates shared with the end.
                let keep = rng.random_range(0..3);
                for k in 0..3 {
                    if k != keep {
                        a[k] = b[k];
                    }
                }
            }
            let fast = bvh.segment_clear(&a, &b);
            let slow = mesh.segment_clear_brute_force(&[a.x, a.y, a.z], &[b.x, b.y, b.z]);
            assert_eq!(fast, slow, "{a:?} -> {b:?}");
            blocked += usize::from(!fast);
        }
        assert!(blocked > 300 && blocked < 2700, "both outcomes: {blocked}");
    }

    #[test]
    fn segments_in_a_face_plane_touching_corners_and_starting_on_the_mesh() {
        // The gear's flat top and bottom: segments lying exactly in their plane (the
        // coplanar case, where f32 traversals lose the boxes of zero thickness), segments
        // ending on corners, and very short ones starting on a triangle.
        let (s, mesh) = gear_mesh();
        let bvh = SegmentMesh::of(mesh.clone());
        let top = s.bbox_max.z;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut met = 0;
        let mut check = |a: Point3<f64>, b: Point3<f64>| {
            let want = mesh.segment_clear_brute_force(&[a.x, a.y, a.z], &[b.x, b.y, b.z]);
            assert_eq!(bvh.segment_clear(&a, &b), want, "{a:?} -> {b:?}");
            met += usize::from(!want);
        };
        for _ in 0..400 {
            let x = rng.random_range(-0.06..0.06);
            let y = rng.random_range(-0.06..0.06);
            check(Point3::new(x, y, top), Point3::new(x + 0.3, y - 0.2, top));
            check(Point3::new(x, y, top + 1e-9), Point3::new(-x, 0.4, top + 1e-9));
        }
        for v in mesh.triangles().iter().flatten().step_by(13) {
            let v = Point3::new(v[0], v[1], v[2]);
            check(Point3::new(0.3, -0.2, 0.4), v);
            check(v, v + nalgebra::Vector3::new(1e-7, 0.0, 1e-7));
        }
        assert!(met > 400, "segments meet the mesh: {met}");
    }

    #[test]
    fn many_coincident_triangles_block_as_brute_force_says() {
        // The gear with one face repeated 3 000 times (a tree PLOC would chain thousands deep,
        // past the wide traversal's stack, which then skips subtrees): the median-split tree
        // must find every blocker the brute force finds.
        let (s, _) = gear_mesh();
        let mut corners: Vec<[Point3<f64>; 3]> = s
            .triangles
            .iter()
            .map(|t| t.map(|v| s.vertices[v as usize]))
            .collect();
        let repeated = corners[100];
        corners.extend(std::iter::repeat_n(repeated, 3000));
        let bvh = SegmentMesh::new(&corners);
        assert!(bvh.bvh.is_median_split());
        let mesh = ShadowMesh::new(&corners);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let centre = Point3::from((repeated[0].coords + repeated[1].coords + repeated[2].coords) / 3.0);
        let mut blocked = 0;
        for n in 0..2000 {
            let i = rng.random_range(0..s.face_count());
            let b = s.centroids[i] + s.normals[i] * 1e-4 * s.diagonal();
            // Half the segments aim through the repeated face.
            let a = if n % 2 == 0 {
                centre + (centre - b) * rng.random_range(0.1..2.0)
            } else {
                s.bbox_center()
                    + nalgebra::Vector3::new(
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                    )
            };
            let fast = bvh.segment_clear(&a, &b);
            let slow = mesh.segment_clear_brute_force(&[a.x, a.y, a.z], &[b.x, b.y, b.z]);
            assert_eq!(fast, slow, "{a:?} -> {b:?}");
            blocked += usize::from(!fast);
        }
        assert!(
            blocked > 1000,
            "segments through the repeated face are blocked: {blocked}"
        );
    }

    #[test]
    fn long_segments_from_far_away() {
        let (s, mesh) = gear_mesh();
        let bvh = SegmentMesh::of(mesh.clone());
        let far = Point3::new(3.0, -2.0, 40.0);
        for i in (0..s.face_count()).step_by(97) {
            let b = s.centroids[i] + s.normals[i] * 1e-5;
            assert_eq!(
                bvh.segment_clear(&far, &b),
                mesh.segment_clear_brute_force(&[far.x, far.y, far.z], &[b.x, b.y, b.z])
            );
        }
    }
    /// `segment_clear_beyond` with an honest promise (no triangle within the given distance
    /// of `b`: a lower bound of the distance to each triangle, by brute force) gives the
    /// brute-force answer, whether the promise covers part of the segment or all of it.
    #[test]
    fn a_segment_clear_near_its_end_is_traversed_only_beyond() {
        let (s, mesh) = gear_mesh();
        let bvh = SegmentMesh::of(mesh.clone());
        let free_within = |b: &Point3<f64>| {
            mesh.triangles()
                .iter()
                .map(|t| {
                    let [p, q, r] = t.map(|c| Point3::from(c) - b);
                    let n = (q - p).cross(&(r - p));
                    let centre = (p + q + r) / 3.0;
                    let radius = [p, q, r].iter().map(|v| (v - centre).norm()).fold(0.0, f64::max);
                    (p.dot(&n) / n.norm()).abs().max(centre.norm() - radius) * (1.0 - 1e-9)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let c = s.bbox_center();
        let (mut blocked, mut wholly_promised) = (0, 0);
        for _ in 0..400 {
            let around = |rng: &mut rand_chacha::ChaCha8Rng, r: f64| {
                c + nalgebra::Vector3::new(
                    rng.random_range(-r..r),
                    rng.random_range(-r..r),
                    rng.random_range(-r..r),
                )
            };
            let (a, b) = (around(&mut rng, 0.3), around(&mut rng, 0.08));
            let near = free_within(&b);
            let want = mesh.segment_clear_brute_force(&[a.x, a.y, a.z], &[b.x, b.y, b.z]);
            assert_eq!(bvh.segment_clear_beyond(&a, &b, near), want, "{a:?} -> {b:?}");
            blocked += usize::from(!want);
            wholly_promised += usize::from(near >= (b - a).norm());
        }
        assert!(blocked > 50 && blocked < 350, "both outcomes: {blocked}");
        assert!(
            wholly_promised < 40,
            "most promises cover part of the segment: {wholly_promised}"
        );
    }
}
