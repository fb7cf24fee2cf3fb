//! The exact shadow-segment test of condition 4 (design §3): does the closed segment from a
//! face's start point `p_i + ε·n_i` to a device centre meet a closed triangle? "Exact" means
//! exact for the f64 coordinates given, by Shewchuk's adaptive orientation predicates (the
//! `robust` crate), so every accelerated query that only skips triangles which provably cannot
//! meet a segment returns the brute-force answer bit for bit — whatever the traversal or the
//! thread count (see `segment_bvh`). Rounded tests (f32 Möller–Trumbore, as in GPU-style
//! BVHs) disagree with each other on grazing and edge-on triangles; this one cannot.
//!
//! A triangle with exactly collinear corners (zero area) blocks nothing.

use nalgebra::Point3;
use robust::{orient2d, orient3d, Coord, Coord3D};

use crate::mesh::{cross, dot, sub};

/// A point as f64 coordinates.
pub type P3 = [f64; 3];

/// `max_k |v_k|`, for rounding bounds.
#[inline]
fn max_abs(v: &P3) -> f64 {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

#[inline]
fn c3(p: &P3) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact: does the closed segment `a–b` meet the closed triangle `t`?
pub fn segment_meets_triangle(a: &P3, b: &P3, t: &[P3; 3]) -> bool {
    let oa = orient3d(c3(&t[0]), c3(&t[1]), c3(&t[2]), c3(a));
    let ob = orient3d(c3(&t[0]), c3(&t[1]), c3(&t[2]), c3(b));
    if (oa > 0.0 && ob > 0.0) || (oa < 0.0 && ob < 0.0) {
        return false;
    }
    if oa == 0.0 && ob == 0.0 {
        return coplanar_segment_meets_triangle(a, b, t);
    }
    line_meets_triangle(a, b, t)
}

/// For a segment that crosses or touches the triangle's plane in one point: that point lies
/// in the triangle iff the line a–b passes through it, i.e. the three edge orientations seen
/// along the line never have strictly opposite signs.
#[inline]
fn line_meets_triangle(a: &P3, b: &P3, t: &[P3; 3]) -> bool {
    let opposite = |u: f64, v: f64| (u > 0.0 && v < 0.0) || (u < 0.0 && v > 0.0);
    let d = sub(*b, *a);
    let s0 = line_side(a, b, &d, &t[0], &t[1]);
    let s1 = line_side(a, b, &d, &t[1], &t[2]);
    if opposite(s0, s1) {
        return false;
    }
    let s2 = line_side(a, b, &d, &t[2], &t[0]);
    !(opposite(s0, s2) || opposite(s1, s2))
}

/// The sign of `det[b − a, p − a, q − a]` (which side of the line a–b the edge p→q passes):
/// in floating point where that is certain, else from the exact predicate (`orient3d(a, b,
/// p, q)` is the same determinant negated).
#[inline]
fn line_side(a: &P3, b: &P3, d: &P3, p: &P3, q: &P3) -> f64 {
    let (u, v) = (sub(*p, *a), sub(*q, *a));
    let det = dot(*d, cross(u, v));
    // Rounding of the differences, the cross product and the dot product stays below
    // 54·u·|d|∞·|u|∞·|v|∞ (u = 2⁻⁵³); 128 leaves a factor above 2.
    let bound = 128.0 * 0.5 * f64::EPSILON * max_abs(d) * max_abs(&u) * max_abs(&v) + f64::MIN_POSITIVE;
    if det > bound {
        1.0
    } else if det < -bound {
        -1.0
    } else {
        let exact = orient3d(c3(a), c3(b), c3(p), c3(q));
        if exact > 0.0 {
            -1.0
        } else if exact < 0.0 {
            1.0
        } else {
            0.0
        }
    }
}

/// The segment lies in the triangle's plane: decide in the coordinate plane where the triangle
/// is largest (its normal's largest component is dropped, so the projection is one to one on
/// the plane).
fn coplanar_segment_meets_triangle(a: &P3, b: &P3, t: &[P3; 3]) -> bool {
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0])).map(f64::abs);
    let drop = if n[0] >= n[1] && n[0] >= n[2] {
        0
    } else if n[1] >= n[2] {
        1
    } else {
        2
    };
    let (i, j) = ((drop + 1) % 3, (drop + 2) % 3);
    let p = |q: &P3| Coord { x: q[i], y: q[j] };
    let (pa, pb) = (p(a), p(b));
    let tri = [p(&t[0]), p(&t[1]), p(&t[2])];
    let area = orient2d(tri[0], tri[1], tri[2]);
    if area == 0.0 {
        return false;
    }
    let inside = |q: Coord<f64>| (0..3).all(|k| orient2d(tri[k], tri[(k + 1) % 3], q) * area.signum() >= 0.0);
    inside(pa) || inside(pb) || (0..3).any(|k| segments_meet_2d(pa, pb, tri[k], tri[(k + 1) % 3]))
}

/// Exact: do the closed 2D segments `a–b` and `c–d` meet?
fn segments_meet_2d(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let d1 = orient2d(c, d, a);
    let d2 = orient2d(c, d, b);
    let d3 = orient2d(a, b, c);
    let d4 = orient2d(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Touching or collinear: an endpoint on the other segment (collinear, so a box test is exact).
    let on = |p: Coord<f64>, q: Coord<f64>, r: Coord<f64>| {
        p.x.min(q.x) <= r.x && r.x <= p.x.max(q.x) && p.y.min(q.y) <= r.y && r.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// A triangle's plane in floating point with a certified error bound: `side(p)` has the sign
/// of the exact orientation of `p` against the triangle whenever `|side(p)| > error(p)`.
/// Most triangles a shadow segment is tested against have both its ends strictly on one side;
/// this settles them in a dozen flops, and the exact predicates run for the rest.
#[derive(Clone, Copy, Debug)]
struct TrianglePlane {
    n: P3,
    d: f64,
    /// `error(p) = k·|p|₁ + k0`.
    k: f64,
    k0: f64,
}

impl TrianglePlane {
    fn of(t: &[P3; 3]) -> Self {
        let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
        let n = cross(e1, e2);
        let d = dot(n, t[0]);
        // Rounding of the edges, the cross product, both dot products and the difference is
        // below 16·u·E·(|p|₁ + |v0|₁) with E = |e1|∞·|e2|∞ (u = 2⁻⁵³); 64 leaves a factor 4.
        let k = 64.0 * f64::EPSILON * 0.5 * max_abs(&e1) * max_abs(&e2);
        let v0 = t[0][0].abs() + t[0][1].abs() + t[0][2].abs();
        TrianglePlane {
            n,
            d,
            k,
            k0: k * v0 + f64::MIN_POSITIVE,
        }
    }

    /// The certain sign of `p` against the plane: `1`, `-1`, or `0` when too close to tell.
    #[inline]
    fn side(&self, p: &P3) -> i8 {
        let s = self.n[0] * p[0] + self.n[1] * p[1] + self.n[2] * p[2] - self.d;
        let err = self.k * (p[0].abs() + p[1].abs() + p[2].abs()) + self.k0;
        if s > err {
            1
        } else if s < -err {
            -1
        } else {
            0
        }
    }
}

/// A triangle mesh prepared for exact shadow-segment queries: corners in f64 and each
/// triangle's certified plane.
#[derive(Clone, Debug)]
pub struct ShadowMesh {
    triangles: Vec<[P3; 3]>,
    planes: Vec<TrianglePlane>,
    /// Largest |coordinate| of any corner, for rounding margins.
    extent: f64,
}

impl ShadowMesh {
    /// A mesh of separate triangles.
    pub fn new(corners: &[[Point3<f64>; 3]]) -> Self {
        Self::of_triangles(corners.iter().map(|c| c.map(|p| [p.x, p.y, p.z])).collect())
    }

    /// A mesh of shared corners and triangles indexing them (as a `Surface` holds it).
    pub fn indexed(vertices: Vec<P3>, indices: Vec<[u32; 3]>) -> Self {
        Self::of_triangles(indices.iter().map(|t| t.map(|v| vertices[v as usize])).collect())
    }

    fn of_triangles(triangles: Vec<[P3; 3]>) -> Self {
        let planes = triangles.iter().map(TrianglePlane::of).collect();
        let extent = triangles
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |m, c| m.max(c.abs()));
        ShadowMesh {
            triangles,
            planes,
            extent,
        }
    }

    /// The same triangles in the order `order` (triangle `k` of the result is triangle
    /// `order[k]` of this mesh): a BVH's leaf order, so that the triangles of one leaf lie
    /// next to one another in memory.
    pub fn reordered(&self, order: &[u32]) -> Self {
        ShadowMesh {
            triangles: order.iter().map(|&i| self.triangles[i as usize]).collect(),
            planes: order.iter().map(|&i| self.planes[i as usize]).collect(),
            extent: self.extent,
        }
    }

    /// Every triangle's corners.
    pub fn triangles(&self) -> &[[P3; 3]] {
        &self.triangles
    }

    pub fn extent(&self) -> f64 {
        self.extent
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The corners of triangle `i`.
    pub fn triangle(&self, i: usize) -> &[P3; 3] {
        &self.triangles[i]
    }

    /// Exact: does the closed segment `a–b` meet triangle `i`? The certified plane settles
    /// segments strictly on one side; the predicates decide the rest.
    #[inline]
    pub fn blocks(&self, i: usize, a: &P3, b: &P3) -> bool {
        let plane = &self.planes[i];
        let (sa, sb) = (plane.side(a), plane.side(b));
        if sa != 0 && sa == sb {
            return false;
        }
        if sa != 0 && sb == -sa {
            // Certainly crossing the plane: only the line test remains.
            return line_meets_triangle(a, b, &self.triangles[i]);
        }
        segment_meets_triangle(a, b, &self.triangles[i])
    }

    /// The reference: every triangle tested. True when none meets `a–b`.
    pub fn segment_clear_brute_force(&self, a: &P3, b: &P3) -> bool {
        !(0..self.len()).any(|i| segment_meets_triangle(a, b, &self.triangles[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const T: [P3; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn crossing_touching_and_missing_segments() {
        let hit = |a: P3, b: P3| segment_meets_triangle(&a, &b, &T);
        assert!(hit([0.2, 0.2, -1.0], [0.2, 0.2, 1.0]), "through the inside");
        assert!(!hit([0.6, 0.6, -1.0], [0.6, 0.6, 1.0]), "outside the hypotenuse");
        assert!(
            hit([0.5, 0.5, -1.0], [0.5, 0.5, 1.0]),
            "exactly on the hypotenuse"
        );
        assert!(hit([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]), "through a corner");
        assert!(hit([0.2, 0.2, 0.0], [0.2, 0.2, 1.0]), "starting on the triangle");
        assert!(
            !hit([0.2, 0.2, 1e-300], [0.2, 0.2, 1.0]),
            "starting just above it"
        );
        assert!(
            !hit([0.2, 0.2, -1.0], [0.2, 0.2, -1e-300]),
            "ending just below it"
        );
        // In the triangle's plane: overlapping, touching a corner, beside it.
        assert!(hit([-1.0, 0.2, 0.0], [1.0, 0.2, 0.0]));
        assert!(hit([-1.0, 1.0, 0.0], [0.0, 1.0, 0.0]));
        assert!(!hit([-1.0, 1.0, 0.0], [-1e-300, 1.0, 0.0]));
        assert!(hit([0.1, 0.1, 0.0], [0.2, 0.1, 0.0]), "inside, in the plane");
        // Zero-area triangles block nothing.
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(!segment_meets_triangle(
            &[0.5, 0.0, -1.0],
            &[0.5, 0.0, 1.0],
            &flat
        ));
    }

    #[test]
    fn certified_plane_agrees_with_the_exact_predicate() {
        // Far from the origin, small triangles, points very near the plane: where the plane
        // is sure, it has the exact predicate's sign.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut sure = 0;
        for _ in 0..20_000 {
            let c: P3 = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), 0.7];
            let s = 10f64.powf(rng.random_range(-6.0..-2.0));
            let t = [0, 1, 2].map(|_| {
                [
                    c[0] + s * rng.random_range(-1.0..1.0),
                    c[1] + s * rng.random_range(-1.0..1.0),
                    c[2] + s * rng.random_range(-1.0..1.0),
                ]
            });
            let plane = TrianglePlane::of(&t);
            let u: f64 = rng.random_range(0.0..1.0);
            let v: f64 = rng.random_range(0.0..1.0 - u);
            let off = 10f64.powf(rng.random_range(-20.0..-3.0)) * rng.random_range(-1.0..1.0);
            let p: P3 = [0, 1, 2].map(|k| {
                t[0][k] + u * (t[1][k] - t[0][k]) + v * (t[2][k] - t[0][k]) + off * (k as f64 - 1.0)
            });
            let exact = orient3d(c3(&t[0]), c3(&t[1]), c3(&t[2]), c3(&p));
            match plane.side(&p) {
                0 => {}
                s => {
                    sure += 1;
                    // orient3d is positive below the plane, i.e. against the normal.
                    assert_eq!(s as f64, -exact.signum(), "{t:?} {p:?}");
                }
            }
        }
        assert!(sure > 10_000, "the filter settles most points: {sure}");
    }

    #[test]
    fn filtered_line_sides_agree_with_the_exact_predicate() {
        // Lines passing very near triangle edges, far from the origin: where the float
        // determinant is trusted it has the exact predicate's sign, and where it is not the
        // exact one is used.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut trusted = 0;
        for _ in 0..20_000 {
            let p: P3 = [0, 1, 2].map(|_| rng.random_range(-1.0..1.0));
            let e: P3 = [0, 1, 2].map(|_| rng.random_range(-1e-3..1e-3));
            let q: P3 = [0, 1, 2].map(|k| p[k] + e[k]);
            let m: P3 = [0, 1, 2].map(|k| p[k] + 0.5 * e[k]);
            let a: P3 = [0.3, -0.2, 0.7];
            let off = 10f64.powf(rng.random_range(-18.0..-4.0)) * rng.random_range(-1.0..1.0);
            // b on the line from a through a point off the edge's midpoint by `off`.
            let b: P3 = [0, 1, 2].map(|k| a[k] + 1.3 * (m[k] + off * (k as f64) - a[k]));
            let d = sub(b, a);
            let exact = -orient3d(c3(&a), c3(&b), c3(&p), c3(&q)).signum();
            let got = line_side(&a, &b, &d, &p, &q);
            if got != 0.0 {
                assert_eq!(got, exact, "{a:?} {b:?} {p:?} {q:?}");
            }
            let det = dot(d, cross(sub(p, a), sub(q, a)));
            trusted += usize::from(det.abs() > 1e-12);
        }
        assert!(trusted > 5_000, "the float path decides most: {trusted}");
    }

    #[test]
    fn filtered_test_equals_exact_test() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let tris: Vec<[Point3<f64>; 3]> = (0..200)
            .map(|_| {
                let c = Point3::new(
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                );
                [0, 1, 2].map(|_| {
                    c + nalgebra::Vector3::new(
                        rng.random_range(-0.03..0.03),
                        rng.random_range(-0.03..0.03),
                        rng.random_range(-0.03..0.03),
                    )
                })
            })
            .collect();
        let mesh = ShadowMesh::new(&tris);
        let mut hits = 0;
        for _ in 0..500 {
            let a: P3 = [0, 1, 2].map(|_| rng.random_range(-0.15..0.15));
            // Segments aimed at triangle corners and edges as well as anywhere.
            let t = mesh.triangle(rng.random_range(0..mesh.len()));
            let w = [rng.random_range(0.0..1.0), 0.0, 0.0];
            let target: P3 = match rng.random_range(0..3) {
                0 => t[0],
                1 => [0, 1, 2].map(|k| t[1][k] + w[0] * (t[2][k] - t[1][k])),
                _ => [0, 1, 2].map(|_| rng.random_range(-0.15..0.15)),
            };
            let b: P3 = [0, 1, 2].map(|k| a[k] + 1.5 * (target[k] - a[k]));
            for i in 0..mesh.len() {
                let fast = mesh.blocks(i, &a, &b);
                assert_eq!(fast, segment_meets_triangle(&a, &b, mesh.triangle(i)));
                hits += usize::from(fast);
            }
        }
        assert!(hits > 500, "segments do hit: {hits}");
    }
}
