//! Certified clear cones: for each face, a cone of directions around its normal in which the
//! part is certainly absent, so that a shadow segment (condition 4 of design §3) from the
//! face's start point `s = p + ε·n` to a device centre inside that cone needs no traversal.
//!
//! Most faces a sensor sees lie on locally convex or flat surface: from their start point the
//! part falls away below the tangent plane, and every segment to a device within the
//! incidence limit is clear. Proving it once per face, when the part is loaded, replaces a
//! BVH traversal per pose and device by one dot product.
//!
//! The certificate is a closed cone `K = {s + t·d : t ≥ 0, ∠(d, n) ≤ α}` that no triangle
//! meets. A triangle entirely behind the plane through `s` normal to `n` cannot meet it (`α`
//! stays below 90°); for the others the smallest angle `∠(x − s, n)` over the triangle is
//! computed in the gnomonic projection about `n` (which maps the triangle, clipped to the
//! front, to a convex polygon: the smallest angle is the arctangent of its distance from the
//! origin). Groups of triangles are dismissed by a ball around them. Every bound keeps a
//! margin of 1e-7 rad and more over its rounding, so a segment the cone admits is one the
//! exact test (`segment_triangle`) calls clear: columns stay bit-identical to the brute force.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

use nalgebra::{Point3, Vector3};

use super::segment_triangle::P3;

/// A cluster's cones are proved once it has been asked for this many times, so a question
/// about one or two poses does not pay for them. Proving costs about what 30 poses'
/// traversals of the cluster cost; measured on the rabbit, proving after 2 uses beat 8 and
/// 24 both for 200 poses (coverage) and for refinement.
const USES_BEFORE_PROOF: u32 = 2;

/// The cosine that stands for "no cone": above 1, so no direction is inside it.
pub const NO_CONE: f64 = 2.0;

/// Triangles per leaf of the bounding-box hierarchy.
const LEAF: usize = 4;

/// Angular margin (radians) kept below every certified angle.
const MARGIN: f64 = 1e-7;

/// A node of a binary hierarchy of f64 boxes over consecutive triangles (the BVH's leaf
/// order is spatially coherent, so halving index ranges gives tight boxes).
#[derive(Clone, Copy, Debug)]
struct Node {
    centre: Vector3<f64>,
    half: Vector3<f64>,
    /// Rounding allowance of a plane test on this box: `1e-12 ×` its largest coordinate.
    tolerance: f64,
    /// Triangles `start..end`.
    start: u32,
    end: u32,
    /// Index of the second child (the first follows this node); 0 for a leaf.
    second: u32,
}

impl Node {
    /// Squared distance from `p` to the box's centre.
    fn distance2(&self, p: &Point3<f64>) -> f64 {
        (self.centre - p.coords).norm_squared()
    }
}

/// The cone `{x : ∠(x − apex, axis) ≤ α}` as the planes that bound it: every plane through
/// the apex whose normal is within `90° − α` of the axis has the whole cone on its front, so
/// a box behind one of them is outside the cone. Trigonometry once per change of `α`, none
/// per node.
struct Cone<'a> {
    apex: &'a Point3<f64>,
    axis: &'a Vector3<f64>,
    /// `|axis|` component-wise, for a box's reach along it.
    abs_axis: Vector3<f64>,
    alpha: f64,
    /// cos and sin of the tilt `90° − α − margin` allowed for a bounding plane's normal.
    cos_tilt: f64,
    sin_tilt: f64,
}

impl<'a> Cone<'a> {
    fn new(apex: &'a Point3<f64>, axis: &'a Vector3<f64>, alpha: f64) -> Self {
        let mut cone = Cone {
            apex,
            axis,
            abs_axis: axis.abs(),
            alpha: 0.0,
            cos_tilt: 1.0,
            sin_tilt: 0.0,
        };
        cone.narrow_to(alpha);
        cone
    }

    fn narrow_to(&mut self, alpha: f64) {
        self.alpha = alpha;
        let tilt = (std::f64::consts::FRAC_PI_2 - alpha - MARGIN).max(0.0);
        (self.sin_tilt, self.cos_tilt) = tilt.sin_cos();
    }

    /// True when no point of `node`'s box is in the cone: the box is behind the apex plane,
    /// or behind the bounding plane tilted away from it by the largest allowed tilt (a box is
    /// behind the plane of normal `m` when `(c − apex)·m + Σ e_k·|m_k| < 0`).
    #[inline]
    fn misses(&self, node: &Node) -> bool {
        let v = node.centre - self.apex.coords;
        if v.dot(self.axis) + node.half.dot(&self.abs_axis) < -node.tolerance {
            return true;
        }
        self.tilted_normal(&v)
            .is_some_and(|m| v.dot(&m) + node.half.dot(&m.abs()) < -node.tolerance)
    }

    /// The same test for a triangle: all three corners behind the plane tilted away from
    /// the triangle's centroid (the triangle is convex, so it is behind too).
    fn misses_triangle(&self, t: &[P3; 3]) -> bool {
        let w = t.map(|c| Point3::from(c) - self.apex);
        let Some(m) = self.tilted_normal(&((w[0] + w[1] + w[2]) / 3.0)) else {
            return false;
        };
        let scale = 1.0 + w.iter().map(|w| w.amax()).fold(0.0, f64::max);
        w.iter().all(|w| w.dot(&m) < -1e-12 * scale)
    }

    /// The normal of the cone's bounding plane tilted (by the largest allowed tilt) away
    /// from the direction `v` from the apex; `None` when `v` lies on the axis.
    #[inline]
    fn tilted_normal(&self, v: &Vector3<f64>) -> Option<Vector3<f64>> {
        let across = v - self.axis * v.dot(self.axis);
        let len = across.norm();
        (len > 0.0).then(|| self.axis * self.cos_tilt - across * (self.sin_tilt / len))
    }
}

/// The hierarchy over `triangles`, root first.
fn hierarchy(triangles: &[[P3; 3]]) -> Vec<Node> {
    fn build(triangles: &[[P3; 3]], start: usize, end: usize, nodes: &mut Vec<Node>) {
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for c in triangles[start..end].iter().flatten() {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let me = nodes.len();
        let centre = Vector3::from([0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k])));
        let half = Vector3::from([0, 1, 2].map(|k| 0.5 * (hi[k] - lo[k])));
        nodes.push(Node {
            centre,
            half,
            tolerance: 1e-12 * (1.0 + centre.abs().max() + half.max()),
            start: start as u32,
            end: end as u32,
            second: 0,
        });
        if end - start > LEAF {
            let mid = start + (end - start) / 2;
            build(triangles, start, mid, nodes);
            nodes[me].second = nodes.len() as u32;
            build(triangles, mid, end, nodes);
        }
    }
    let mut nodes = Vec::with_capacity(2 * triangles.len().div_ceil(LEAF) + 1);
    if !triangles.is_empty() {
        build(triangles, 0, triangles.len(), &mut nodes);
    }
    nodes
}

/// The cosine of each apex's certified half-angle about its axis, at most `max_angle`
/// (radians; capped at 85°); [`NO_CONE`] where nothing could be certified.
/// `apexes[i]` and `axes[i]` (unit) belong to one face; `triangles` is the whole part, and
/// `nodes` its hierarchy.
fn cosines(
    triangles: &[[P3; 3]],
    nodes: &[Node],
    apexes: &[Point3<f64>],
    axes: &[Vector3<f64>],
    max_angle: f64,
) -> Vec<f64> {
    let max_angle = max_angle.min(85f64.to_radians());
    let mut hints = Vec::new();
    apexes
        .iter()
        .zip(axes)
        .map(|(apex, axis)| {
            let alpha = clear_angle(triangles, nodes, apex, axis, max_angle, &mut hints);
            if alpha > 0.0 {
                alpha.cos()
            } else {
                NO_CONE
            }
        })
        .collect()
}

/// The clear cones of a part's faces, grouped as the caller's clusters and proved lazily:
/// a cluster's cones once it has been asked for [`USES_BEFORE_PROOF`] times. Which
/// segments skip their traversal depends on the order of the requests, the answers do not.
#[derive(Debug)]
pub struct ClearCones {
    nodes: Vec<Node>,
    max_angle: f64,
    uses: Vec<AtomicU32>,
    proved: Vec<OnceLock<Box<[f64]>>>,
}

impl ClearCones {
    /// Cones of half-angle up to `max_angle` for `clusters` clusters of faces of the mesh
    /// `triangles`.
    pub fn new(triangles: &[[P3; 3]], clusters: usize, max_angle: f64) -> Self {
        ClearCones {
            nodes: hierarchy(triangles),
            max_angle,
            uses: (0..clusters).map(|_| AtomicU32::new(0)).collect(),
            proved: (0..clusters).map(|_| OnceLock::new()).collect(),
        }
    }

    /// How many clusters' cones are proved so far.
    pub fn proved(&self) -> usize {
        self.proved.iter().filter(|c| c.get().is_some()).count()
    }

    /// The cosines of cluster `k`'s faces' cones (as `cosines`), once proved;
    /// `faces` gives their apexes and unit axes when the proof is due. `triangles` must be
    /// the mesh given to [`new`](Self::new).
    pub fn of_cluster(
        &self,
        k: usize,
        triangles: &[[P3; 3]],
        faces: impl FnOnce() -> (Vec<Point3<f64>>, Vec<Vector3<f64>>),
    ) -> Option<&[f64]> {
        if let Some(c) = self.proved[k].get() {
            return Some(c);
        }
        if self.uses[k].fetch_add(1, Ordering::Relaxed) < USES_BEFORE_PROOF {
            return None;
        }
        // Sequential: a rayon job here could steal work that waits on this very cell.
        Some(self.proved[k].get_or_init(|| {
            let (apexes, axes) = faces();
            cosines(triangles, &self.nodes, &apexes, &axes, self.max_angle).into_boxed_slice()
        }))
    }
}

/// The largest angle `≤ max_angle` (less the margin) about `axis` that no triangle comes
/// within, seen from `apex`; 0 when none. The cone narrows as triangles are found, and
/// prunes more.
///
/// `hints` holds triangles that narrowed a neighbouring face's cone: tried first, they narrow
/// this one early so the traversal prunes more (the answer, a minimum over all triangles,
/// does not depend on the order); on return it holds the triangles that narrowed this cone.
fn clear_angle(
    triangles: &[[P3; 3]],
    nodes: &[Node],
    apex: &Point3<f64>,
    axis: &Vector3<f64>,
    max_angle: f64,
    hints: &mut Vec<u32>,
) -> f64 {
    if nodes.is_empty() {
        return max_angle - MARGIN;
    }
    if (axis.norm() - 1.0).abs() > 1e-9 {
        return 0.0;
    }
    let mut cone = Cone::new(apex, axis, max_angle - MARGIN);
    let mut narrowed: Vec<u32> = Vec::new();
    for &t in hints.iter() {
        let a = smallest_angle(&triangles[t as usize], apex, axis, max_angle) - MARGIN;
        if a < cone.alpha {
            if a <= 0.0 {
                return 0.0;
            }
            cone.narrow_to(a);
            narrowed.push(t);
        }
    }
    let mut stack = Vec::with_capacity(64);
    stack.push(0usize);
    while let Some(i) = stack.pop() {
        let node = &nodes[i];
        if cone.misses(node) {
            continue;
        }
        if node.second != 0 {
            // The child nearer the apex first: the triangles that narrow the cone are
            // mostly the apex's neighbours, and a narrower cone prunes more.
            let (a, b) = (i + 1, node.second as usize);
            if nodes[a].distance2(apex) <= nodes[b].distance2(apex) {
                stack.extend([b, a]);
            } else {
                stack.extend([a, b]);
            }
            continue;
        }
        for k in node.start..node.end {
            let t = &triangles[k as usize];
            if cone.misses_triangle(t) {
                continue;
            }
            let a = smallest_angle(t, apex, axis, max_angle) - MARGIN;
            if a < cone.alpha {
                if a <= 0.0 {
                    return 0.0;
                }
                cone.narrow_to(a);
                narrowed.push(k);
            }
        }
    }
    // The last few that narrowed it are the tightest.
    let keep = narrowed.len().saturating_sub(HINTS);
    hints.clear();
    hints.extend_from_slice(&narrowed[keep..]);
    cone.alpha
}

/// Triangles handed from one face's proof to the next.
const HINTS: usize = 6;

/// The smallest angle `∠(x − apex, axis)` over the triangle `t`, or any value above
/// `max_angle` when it exceeds `max_angle` (< 90°); 0 when the triangle is too close to the
/// apex to tell.
fn smallest_angle(t: &[P3; 3], apex: &Point3<f64>, axis: &Vector3<f64>, max_angle: f64) -> f64 {
    let w = t.map(|c| Point3::from(c) - apex);
    let h = w.map(|v| v.dot(axis));
    let scale = w.iter().map(|v| v.amax()).fold(0.0, f64::max);
    // Wholly behind the apex plane (by more than the rounding of `h`): no angle below 90°.
    if h.iter().all(|&h| h < -1e-12 * scale) {
        return f64::INFINITY;
    }
    // Points within angle `max_angle` have `h ≥ |x − apex|·cos(max_angle)`. A lower bound
    // `lb` of the triangle's distance from the apex makes `h ≥ h_min = lb·cos/2` hold for all
    // of them, so clipping the triangle to `h ≥ h_min` loses none.
    let e1 = Vector3::from(t[1]) - Vector3::from(t[0]);
    let e2 = Vector3::from(t[2]) - Vector3::from(t[0]);
    let normal = e1.cross(&e2);
    let to_plane = if normal.norm() > 0.0 {
        (w[0].dot(&normal) / normal.norm()).abs()
    } else {
        0.0
    };
    let centre = Point3::from([0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0));
    let radius = t
        .iter()
        .map(|c| (Point3::from(*c) - centre).norm())
        .fold(0.0, f64::max);
    let to_ball = (centre - apex).norm() - radius * (1.0 + 1e-9);
    let lb = to_plane.max(to_ball);
    if lb.is_nan() || lb <= 1e-9 * scale {
        return 0.0;
    }
    let h_min = 0.5 * lb * max_angle.cos();
    // Clip to the front (Sutherland–Hodgman against one plane).
    let mut front = [Vector3::zeros(); 4];
    let mut count = 0;
    for k in 0..3 {
        let (a, b) = (w[k], w[(k + 1) % 3]);
        let (ha, hb) = (h[k], h[(k + 1) % 3]);
        if ha >= h_min {
            front[count] = a;
            count += 1;
        }
        if (ha >= h_min) != (hb >= h_min) {
            let s = (h_min - ha) / (hb - ha);
            front[count] = a + (b - a) * s;
            count += 1;
        }
    }
    if count == 0 {
        return f64::INFINITY;
    }
    // Gnomonic coordinates in a basis normal to the axis.
    let u = axis.cross(&if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    });
    let u = u.normalize();
    let v = axis.cross(&u);
    let mut q = [[0.0; 2]; 4];
    for (x, q) in front[..count].iter().zip(&mut q) {
        let hx = x.dot(axis).max(h_min);
        *q = [x.dot(&u) / hx, x.dot(&v) / hx];
    }
    let distance = polygon_distance_from_origin(&q[..count]);
    // The clip point's rounding moves `q` by ~1e-15 relative: far inside MARGIN.
    distance.atan()
}

/// Distance from the origin to a convex polygon (0 inside).
fn polygon_distance_from_origin(q: &[[f64; 2]]) -> f64 {
    let n = q.len();
    if n == 1 {
        return q[0][0].hypot(q[0][1]);
    }
    let (mut pos, mut neg) = (true, true);
    let mut best = f64::INFINITY;
    for k in 0..n {
        let (a, b) = (q[k], q[(k + 1) % n]);
        let cross = a[0] * b[1] - a[1] * b[0];
        pos &= cross > 0.0;
        neg &= cross < 0.0;
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let s = if len2 > 0.0 {
            (-(a[0] * d[0] + a[1] * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((a[0] + s * d[0]).hypot(a[1] + s * d[1]));
    }
    if n >= 3 && (pos || neg) {
        0.0
    } else {
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::visibility::segment_triangle::ShadowMesh;
    use rand::{Rng, SeedableRng};

    #[test]
    fn angles_on_hand_made_triangles() {
        let apex = Point3::origin();
        let z = Vector3::z();
        let limit = 80f64.to_radians();
        // Straight above the apex: angle 0.
        let over = [[-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [0.0, 1.0, 1.0]];
        assert_eq!(smallest_angle(&over, &apex, &z, limit), 0.0);
        // A triangle whose nearest direction is 45° off the axis: x ≥ 1 at height 1.
        let side = [[1.0, -1.0, 1.0], [3.0, -1.0, 1.0], [1.0, 1.0, 1.0]];
        let a = smallest_angle(&side, &apex, &z, limit);
        assert!((a - std::f64::consts::FRAC_PI_4).abs() < 1e-12, "{a}");
        // Behind the apex plane.
        let below = [[-1.0, -1.0, -1e-3], [1.0, -1.0, -1e-3], [0.0, 1.0, -1e-3]];
        assert!(smallest_angle(&below, &apex, &z, limit) > limit);
        // Straddling the apex plane at x ∈ [1, 2]: the nearest direction is horizontal-ish,
        // beyond the limit.
        let straddle = [[1.0, 0.0, -1.0], [2.0, 0.0, 0.1], [1.0, 1.0, 0.05]];
        let a = smallest_angle(&straddle, &apex, &z, limit);
        let want = (1.0f64).atan2(0.1).min(2.0f64.atan2(0.1));
        assert!(a > limit || (a - want).abs() < 1e-9, "{a} vs {want}");
    }

    /// The certificate's claim, checked by the exact test: segments from the apex to random
    /// points inside the certified cone are clear of every triangle.
    #[test]
    fn segments_inside_a_certified_cone_are_clear() {
        let s = crate::test_support::example_surface("gear");
        let mesh = ShadowMesh::indexed(
            s.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
            s.triangles.clone(),
        );
        let eps = 1e-4 * s.diagonal();
        let faces: Vec<usize> = (0..s.face_count()).step_by(7).collect();
        let apexes: Vec<Point3<f64>> = faces
            .iter()
            .map(|&i| s.centroids[i] + s.normals[i] * eps)
            .collect();
        let axes: Vec<Vector3<f64>> = faces.iter().map(|&i| s.normals[i]).collect();
        let triangles = mesh.triangles();
        let cosines = cosines(
            triangles,
            &hierarchy(triangles),
            &apexes,
            &axes,
            61f64.to_radians(),
        );
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut certified, mut blocked_outside) = (0, 0);
        for (k, &c) in cosines.iter().enumerate() {
            let (apex, n) = (apexes[k], axes[k]);
            for _ in 0..8 {
                let d = Vector3::<f64>::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                let far = apex + d * rng.random_range(0.05..0.8);
                let inside = (far - apex).dot(&n) >= c * (far - apex).norm();
                let clear = mesh.segment_clear_brute_force(&[far.x, far.y, far.z], &[apex.x, apex.y, apex.z]);
                if inside {
                    certified += 1;
                    assert!(clear, "face {}: a certified segment is blocked", faces[k]);
                } else if !clear {
                    blocked_outside += 1;
                }
            }
        }
        assert!(certified > 500, "cones certify segments: {certified}");
        assert!(
            blocked_outside > 100,
            "the gear blocks segments: {blocked_outside}"
        );
        // Most faces of the gear get a cone: its flanks and faces are flat or convex.
        let some = cosines.iter().filter(|&&c| c <= 1.0).count();
        assert!(some * 2 > cosines.len(), "{some} of {}", cosines.len());
    }
}
