//! Ray casting on the part's triangles: `obvhs`'s compressed-wide BVH (CWBVH, the fastest CPU
//! traverser measured for this project) in f32, with early-exit any-hit traversal for shadow
//! segments (condition 4 of design §3) and closest-hit rays for rendering. A brute-force f64
//! segment test is the reference it is checked against.

use glam::Vec3A;
use nalgebra::{Point3, Vector3};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;

use crate::surface::Surface;

/// A triangle mesh in f32 with a CWBVH, for segment (shadow-ray) queries.
pub struct TriangleBvh {
    bvh: CwBvh,
    /// Triangles in BVH primitive order (so leaf ids index them directly).
    triangles: Vec<Triangle>,
    /// For each BVH primitive, the original triangle index.
    original: Vec<u32>,
}

impl std::fmt::Debug for TriangleBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TriangleBvh({} triangles)", self.triangles.len())
    }
}

impl TriangleBvh {
    /// Builds the BVH over triangles given by their corners.
    pub fn new(corners: &[[Point3<f64>; 3]]) -> Self {
        let to = |p: &Point3<f64>| Vec3A::new(p.x as f32, p.y as f32, p.z as f32);
        let tris: Vec<Triangle> = corners
            .iter()
            .map(|c| Triangle {
                v0: to(&c[0]),
                v1: to(&c[1]),
                v2: to(&c[2]),
            })
            .collect();
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let triangles = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
        let original = bvh.primitive_indices.clone();
        TriangleBvh {
            bvh,
            triangles,
            original,
        }
    }

    /// The triangles of a surface.
    pub fn of_surface(surface: &Surface) -> Self {
        let corners: Vec<_> = (0..surface.face_count()).map(|i| surface.triangle(i)).collect();
        TriangleBvh::new(&corners)
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Original triangle indices in BVH leaf order (spatially coherent).
    pub fn leaf_order(&self) -> &[u32] {
        &self.original
    }

    /// True when no triangle meets the closed segment `a → b`.
    #[inline]
    pub fn segment_clear(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        if self.triangles.is_empty() {
            return true;
        }
        let o = Vec3A::new(a.x as f32, a.y as f32, a.z as f32);
        let e = Vec3A::new(b.x as f32, b.y as f32, b.z as f32);
        // Unnormalised direction: t runs from 0 at `a` to 1 at `b`.
        let ray = Ray::new(o, e - o, 0.0, 1.0);
        self.bvh
            .ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
    }

    /// The nearest triangle hit by the ray `origin + t·dir` (`t > 0`): its original index and
    /// `t` (in units of `dir`). For rendering.
    pub fn closest_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>) -> Option<(usize, f64)> {
        if self.triangles.is_empty() {
            return None;
        }
        let o = Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32);
        let d = Vec3A::new(dir.x as f32, dir.y as f32, dir.z as f32);
        let ray = Ray::new(o, d, 1e-6, f32::INFINITY);
        let mut hit = obvhs::ray::RayHit::none();
        self.bvh
            .ray_traverse(ray, &mut hit, |ray, id| self.triangles[id].intersect(ray))
            .then(|| (self.original[hit.primitive_id as usize] as usize, hit.t as f64))
    }

    /// Brute-force reference for [`segment_clear`](Self::segment_clear): every triangle
    /// tested, in f64 (Möller–Trumbore, closed segment).
    pub fn segment_clear_brute_force(corners: &[[Point3<f64>; 3]], a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let d = b - a;
        !corners.iter().any(|[v0, v1, v2]| {
            let e1 = v1 - v0;
            let e2 = v2 - v0;
            let p = d.cross(&e2);
            let det = e1.dot(&p);
            if det.abs() < 1e-300 {
                return false;
            }
            let inv = 1.0 / det;
            let s = a - v0;
            let u = s.dot(&p) * inv;
            if !(0.0..=1.0).contains(&u) {
                return false;
            }
            let q = s.cross(&e1);
            let v = d.dot(&q) * inv;
            if v < 0.0 || u + v > 1.0 {
                return false;
            }
            let t = e2.dot(&q) * inv;
            (0.0..=1.0).contains(&t)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface;

    #[test]
    fn bvh_equals_brute_force_segments() {
        use rand::{Rng, SeedableRng};
        let s = example_surface("gear");
        let corners: Vec<_> = (0..s.face_count()).map(|i| s.triangle(i)).collect();
        let bvh = TriangleBvh::new(&corners);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let c = s.bbox_center();
        let mut blocked = 0;
        for _ in 0..3000 {
            let a = c + Vector3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
            );
            let i = rng.random_range(0..s.face_count());
            let b = s.centroids[i] + s.normals[i] * 1e-4 * s.diagonal();
            let fast = bvh.segment_clear(&a, &b);
            let slow = TriangleBvh::segment_clear_brute_force(&corners, &a, &b);
            assert_eq!(fast, slow, "segment {a:?} -> {b:?}");
            blocked += usize::from(!slow);
        }
        assert!(
            blocked > 300 && blocked < 2700,
            "both outcomes exercised: {blocked}"
        );
    }
}
