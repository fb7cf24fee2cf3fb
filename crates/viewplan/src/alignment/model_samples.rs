//! The part's surface as dense samples with their faces, in a k-d tree (kiddo): the faces of
//! the samples nearest a measured point are the candidates for the face it lies on, and the
//! one at the least exact point-to-triangle distance is taken, so a point on a face is always
//! paired with that face's plane, near its edges too.

use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use nalgebra::{Point3, Vector3};

use crate::surface::Surface;

/// At most this many samples (the spacing grows to fit).
const MAX_SAMPLES: usize = 4_000_000;

/// Samples of the part's faces, each with its face.
pub struct ModelSamples {
    tree: ImmutableKdTree<f64, u32, 3, 32>,
    points: Vec<Point3<f64>>,
    faces: Vec<u32>,
    normals: Vec<Vector3<f64>>,
    triangles: Vec<[Point3<f64>; 3]>,
    /// The largest distance between neighbouring samples of a face, metres.
    pub spacing: f64,
}

/// The nearest sample to a point.
#[derive(Clone, Copy, Debug)]
pub struct NearestSample {
    pub face: u32,
    /// Distance to the face (exact, to the closest point of the triangle), metres.
    pub distance: f64,
    /// Signed distance to the face's plane along its outward normal, metres.
    pub plane_distance: f64,
    pub normal: Vector3<f64>,
}

impl ModelSamples {
    /// Samples every face on a barycentric grid whose steps are at most `spacing` metres
    /// along each edge (the corners and centroid included).
    pub fn new(surface: &Surface, spacing: f64) -> Self {
        let steps = |spacing: f64| -> Vec<usize> {
            (0..surface.face_count())
                .map(|i| {
                    let [a, b, c] = surface.triangle(i);
                    let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
                    ((longest / spacing).ceil() as usize).max(1)
                })
                .collect()
        };
        let mut spacing = spacing;
        let mut n = steps(spacing);
        while n.iter().map(|&k| (k + 1) * (k + 2) / 2 + 1).sum::<usize>() > MAX_SAMPLES {
            spacing *= 1.5;
            n = steps(spacing);
        }
        let (mut points, mut faces, mut normals) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &k) in n.iter().enumerate() {
            let [a, b, c] = surface.triangle(i);
            let mut push = |p: Point3<f64>| {
                points.push(p);
                faces.push(i as u32);
                normals.push(surface.normals[i]);
            };
            push(surface.centroids[i]);
            for u in 0..=k {
                for v in 0..=(k - u) {
                    let (s, t) = (u as f64 / k as f64, v as f64 / k as f64);
                    push(a + (b - a) * s + (c - a) * t);
                }
            }
        }
        let coords: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        ModelSamples {
            tree: ImmutableKdTree::new_from_slice(&coords),
            points,
            faces,
            normals,
            triangles: (0..surface.face_count()).map(|i| surface.triangle(i)).collect(),
            spacing,
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The face nearest to `p` (object frame) among those of its 16 nearest samples.
    pub fn nearest(&self, p: &Point3<f64>) -> NearestSample {
        let found = self
            .tree
            .nearest_n::<SquaredEuclidean>(&[p.x, p.y, p.z], std::num::NonZero::new(16).expect("16 > 0"));
        let mut best: Option<(f64, usize)> = None;
        for f in found {
            let k = f.item as usize;
            let face = self.faces[k] as usize;
            if best.is_some_and(|(_, b)| self.faces[b] as usize == face) {
                continue;
            }
            let d = (p - closest_on_triangle(p, &self.triangles[face])).norm();
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, k));
            }
        }
        // No sample found (an empty model, or a point that is not finite): nothing is near.
        let Some((distance, k)) = best else {
            return NearestSample {
                face: 0,
                distance: f64::INFINITY,
                plane_distance: f64::INFINITY,
                normal: Vector3::z(),
            };
        };
        let normal = self.normals[k];
        NearestSample {
            face: self.faces[k],
            distance,
            plane_distance: normal.dot(&(p - self.points[k])),
            normal,
        }
    }
}

/// The point of triangle `t` closest to `p` (by the triangle's Voronoi regions: corners,
/// edges, interior).
pub(crate) fn closest_on_triangle(p: &Point3<f64>, t: &[Point3<f64>; 3]) -> Point3<f64> {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom == 0.0 {
        // A degenerate triangle: its nearest corner.
        return *[a, b, c]
            .into_iter()
            .min_by(|x, y| (p - *x).norm().total_cmp(&(p - *y).norm()))
            .expect("three corners");
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_above_a_face_find_it_and_its_plane() {
        let cube = crate::test_support::cube();
        let samples = ModelSamples::new(&cube, 0.01);
        // 12 triangles with 10 steps along their longest edge (0.141 m / 0.01 → 15).
        assert!(samples.len() > 12 * 100);
        let p = Point3::new(0.013, -0.021, 0.05 + 3e-4);
        let s = samples.nearest(&p);
        assert!((s.plane_distance - 3e-4).abs() < 1e-15);
        assert_eq!(s.normal, Vector3::z());
        assert!(s.distance <= samples.spacing);
        let below = samples.nearest(&Point3::new(0.0, 0.0, -0.05 - 1e-3));
        assert!((below.plane_distance - 1e-3).abs() < 1e-15);
        // On the top, a hair from its edge with the +x side: still the top.
        let edge = samples.nearest(&Point3::new(0.05 - 1e-9, 0.02, 0.05));
        assert_eq!(edge.normal, Vector3::z());
        assert!(edge.plane_distance.abs() < 1e-15 && edge.distance < 1e-15);
    }

    #[test]
    fn closest_points_on_a_triangle_by_region() {
        let t = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let check = |p: [f64; 3], want: [f64; 3]| {
            let got = closest_on_triangle(&Point3::from(p), &t);
            assert!(
                (got - Point3::from(want)).norm() < 1e-15,
                "{p:?}: {got:?}, want {want:?}"
            );
        };
        check([0.2, 0.3, 5.0], [0.2, 0.3, 0.0]);
        check([-1.0, -1.0, 0.0], [0.0, 0.0, 0.0]);
        check([2.0, -0.5, 0.0], [1.0, 0.0, 0.0]);
        check([0.5, -2.0, 1.0], [0.5, 0.0, 0.0]);
        check([1.0, 1.0, 0.0], [0.5, 0.5, 0.0]);
        check([-3.0, 0.25, 0.0], [0.0, 0.25, 0.0]);
    }
}
