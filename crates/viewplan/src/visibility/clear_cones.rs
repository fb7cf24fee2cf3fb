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
//!
//! Where the cone is narrower than the widest one condition 3 admits (`θ_max + 1°`), a second
//! certificate, the reach, bounds how far from `s` that wide cone is clear: a segment in it
//! but outside the clear cone is traversed only beyond the reach (`segment_bvh`), away from
//! the dense leaves at the face.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

use nalgebra::{Point3, Vector3};

use super::cone_hierarchy::{hierarchy, Cone, Node, MARGIN};
use super::segment_triangle::P3;

/// A cluster's cones are proved once it has been asked for this many times, so a question
/// about one or two poses does not pay for them. Proving costs about what 30 poses'
/// traversals of the cluster cost; measured on the rabbit, proving after 2 uses beat 8 and
/// 24 both for 200 poses (coverage) and for refinement.
const USES_BEFORE_PROOF: u32 = 2;

/// The cosine that stands for "no cone": above 1, so no direction is inside it.
pub const NO_CONE: f64 = 2.0;

/// One face's certificates (both about its normal, from its start point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClearCone {
    /// The cosine of the certified half-angle: no triangle meets the infinite cone;
    /// [`NO_CONE`] where nothing could be certified.
    pub cos: f64,
    /// The wide cone ([`ClearCones::wide_cos`], the widest any device can be seen in) is
    /// clear this far from the apex: a shadow segment in it needs a traversal only for its
    /// part farther than this (0: nothing certified; infinite with the whole cone clear).
    pub reach: f64,
}

/// No certificate: every segment is traversed in full.
pub const NO_CERTIFICATE: ClearCone = ClearCone {
    cos: NO_CONE,
    reach: 0.0,
};

/// The half-angle cap of every cone (radians).
fn capped(max_angle: f64) -> f64 {
    max_angle.min(85f64.to_radians())
}

/// What a proof seeks.
#[derive(Clone, Copy, Debug)]
enum Seek {
    /// The clear cone; the reach is left at 0 unless the whole wide cone is clear.
    Cone,
    /// The reach of a face whose cone is known (proved by `Seek::Cone`).
    Reach(ClearCone),
}

/// Each apex's clear cone (`Seek::Cone`) or, given `cones`, also its reach, for cones up to
/// `max_angle` (radians; capped at 85°). `apexes[i]` and `axes[i]` (unit) belong to one
/// face; `triangles` is the whole part, and `nodes` its hierarchy.
fn certificates(
    triangles: &[[P3; 3]],
    nodes: &[Node],
    apexes: &[Point3<f64>],
    axes: &[Vector3<f64>],
    max_angle: f64,
    cones: Option<&[ClearCone]>,
) -> Vec<ClearCone> {
    let max_angle = capped(max_angle);
    let mut hints = Hints::default();
    (0..apexes.len())
        .map(|i| {
            let seek = cones.map_or(Seek::Cone, |c| Seek::Reach(c[i]));
            let (apex, axis) = (&apexes[i], &axes[i]);
            certify(triangles, nodes, apex, axis, max_angle, seek, &mut hints)
        })
        .collect()
}

/// The clear cones of a part's faces, grouped as the caller's clusters and proved lazily:
/// a cluster's cones and their reaches once it has been asked for `USES_BEFORE_PROOF`
/// times. Which segments skip their traversal (or part of it) depends on the order of the
/// requests, the answers do not.
///
/// The reaches cost about what the cones cost (a second descent per face that has no whole
/// cone) and spare only part of some traversals: measured on the rabbit, a matrix of 50
/// poses takes some 20 % longer with them, one of 200 as long, one of 1 000 up to a quarter
/// less, and refinement a quarter less per evaluation. Proving them later (after 16, 32 or 48 uses of a cluster) lost
/// most of that gain without winning back the 50 poses, so every plan, whose refinement or
/// pool asks for hundreds of columns or more, gets them with the cones.
#[derive(Debug)]
pub struct ClearCones {
    nodes: Vec<Node>,
    max_angle: f64,
    /// See [`wide_cos`](Self::wide_cos).
    wide_cos: f64,
    /// Requests per cluster until it is proved; the request that finds `USES_BEFORE_PROOF`
    /// earlier ones is the one that proves it.
    uses: Vec<AtomicU32>,
    proved: Vec<OnceLock<Box<[ClearCone]>>>,
}

impl ClearCones {
    /// Cones of half-angle up to `max_angle` for `clusters` clusters of faces of the mesh
    /// `triangles`.
    pub fn new(triangles: &[[P3; 3]], clusters: usize, max_angle: f64) -> Self {
        ClearCones {
            nodes: hierarchy(triangles),
            max_angle,
            wide_cos: (capped(max_angle) - MARGIN).cos(),
            uses: (0..clusters).map(|_| AtomicU32::new(0)).collect(),
            proved: (0..clusters).map(|_| OnceLock::new()).collect(),
        }
    }

    /// How many clusters' cones are proved so far.
    pub fn proved(&self) -> usize {
        self.proved.iter().filter(|c| c.get().is_some()).count()
    }

    /// The cosine of the wide cone of every [`ClearCone::reach`], less the margin: a
    /// segment from an apex to a point `x` with `(x − apex)·axis ≥ wide_cos·|x − apex|` lies
    /// in it.
    pub fn wide_cos(&self) -> f64 {
        self.wide_cos
    }

    /// The certificates of cluster `k`'s faces (as `certificates`), once proved;
    /// `faces` gives their apexes and unit axes when a proof is due. `triangles` must be
    /// the mesh given to [`new`](Self::new).
    pub fn of_cluster(
        &self,
        k: usize,
        triangles: &[[P3; 3]],
        faces: impl FnOnce() -> (Vec<Point3<f64>>, Vec<Vector3<f64>>),
    ) -> Option<&[ClearCone]> {
        if let Some(c) = self.proved[k].get() {
            return Some(c);
        }
        let earlier = self.uses[k].fetch_add(1, Ordering::Relaxed);
        if earlier < USES_BEFORE_PROOF {
            return None;
        }
        // A later request, while another thread proves the cluster, goes on without its
        // cones rather than wait: poses are matrix columns taken cluster by cluster in the
        // same order, so waiting kept one thread idle while the other proved (on the rabbit's
        // 200 sphere poses the two threads were 1.6-1.8 busy cores).
        if earlier > USES_BEFORE_PROOF {
            return self.proved[k].get().map(|c| &**c);
        }
        // Sequential: a rayon job here could steal work that waits on this very cell.
        let (apexes, axes) = faces();
        let (nodes, max_angle) = (&self.nodes, self.max_angle);
        let cones = certificates(triangles, nodes, &apexes, &axes, max_angle, None);
        let reached = certificates(triangles, nodes, &apexes, &axes, max_angle, Some(&cones));
        // Only this thread sets the cell, so it never waits.
        Some(self.proved[k].get_or_init(|| reached.into_boxed_slice()))
    }
}

/// One face's certificate (see [`ClearCone`]): with `Seek::Cone`, the largest angle
/// `≤ max_angle` (less the margin) about `axis` that no triangle comes within, seen from
/// `apex` (0 when none); with `Seek::Reach`, how far from the apex the cone of `max_angle`
/// is clear. The cone narrows as triangles are found and prunes more; the reach falls and
/// prunes by distance.
///
/// Why the reach: a shadow segment to a device outside the face's clear cone still lies in
/// the wide cone (condition 3 admits no wider one), and many such faces owe their narrow
/// cone to a part of the mesh far away (the rabbit's ear over its back). The segment's
/// traversal can then stop short of the face, where the hierarchy is densest: every segment
/// ends at the surface, so its last stretch enters the leaf boxes of the face's neighbours.
/// The reach is the least lower bound of the distance from the apex over the triangles that
/// may meet the wide cone, less a relative margin of 1e-6.
///
/// `hints` come from the neighbouring face's proof and, on return, hold this one's.
fn certify(
    triangles: &[[P3; 3]],
    nodes: &[Node],
    apex: &Point3<f64>,
    axis: &Vector3<f64>,
    max_angle: f64,
    seek: Seek,
    hints: &mut Hints,
) -> ClearCone {
    if let Seek::Reach(known) = seek {
        if known.reach > 0.0 {
            return known;
        }
    }
    if nodes.is_empty() {
        return ClearCone {
            cos: (max_angle - MARGIN).cos(),
            reach: f64::INFINITY,
        };
    }
    if (axis.norm() - 1.0).abs() > 1e-9 {
        return NO_CERTIFICATE;
    }
    // Both tested as `max_angle` wide at first: `Cone` widens every test by the margin.
    let wide = Cone::new(apex, axis, max_angle - MARGIN);
    let mut cone = Cone::new(apex, axis, max_angle - MARGIN);
    // The cone is sought while open: false once a triangle comes within angle 0.
    let mut open = matches!(seek, Seek::Cone);
    // The reach is sought (no farther than `REACH_CAP` of the part's size) while above 0.
    let mut reach = match seek {
        Seek::Cone => 0.0,
        Seek::Reach(_) => REACH_CAP * 2.0 * nodes[0].half.norm(),
    };
    let mut narrowed: Vec<u32> = Vec::new();
    let previous = hints.nearest;
    let mut nearest = previous;
    // Narrows the cone by triangle `k` and, where `near` (its node may be nearer than the
    // reach), lowers the reach.
    let mut meet = |k: u32, near: bool, cone: &mut Cone, open: &mut bool, reach: &mut f64| {
        let t = &triangles[k as usize];
        // Until it narrows, the cone is the wide one: one test serves both.
        let same = *open && cone.alpha == wide.alpha;
        let in_cone = *open && !cone.misses_triangle(t);
        if in_cone {
            let a = smallest_angle(t, apex, axis, max_angle) - MARGIN;
            if a < cone.alpha {
                // Kept as a hint even when it closes the cone: it closes the neighbours' too.
                narrowed.push(k);
                if a <= 0.0 {
                    *open = false;
                } else {
                    cone.narrow_to(a);
                }
            }
        }
        let in_wide = near && if same { in_cone } else { !wide.misses_triangle(t) };
        if in_wide && !wide.behind_apex(t) {
            let d = distance_lower_bound(t, apex);
            if d < *reach {
                *reach = d;
                nearest = Some(k);
            }
        }
    };
    for &t in &hints.narrowed {
        meet(t, true, &mut cone, &mut open, &mut reach);
    }
    if let Some(t) = previous {
        meet(t, true, &mut cone, &mut open, &mut reach);
    }
    let mut stack = Vec::with_capacity(64);
    stack.push(0usize);
    while let Some(i) = stack.pop() {
        if reach <= 0.0 && !open {
            break;
        }
        let node = &nodes[i];
        // Visited for the cone where the narrowed cone may meet it, for the reach where it
        // may be nearer than the reach and meet the wide cone (which the narrowed one, still
        // wide, then also does); the cheap tests first.
        let for_cone = open && !cone.misses(node);
        let same = open && cone.alpha == wide.alpha;
        let near = reach > 0.0
            && node.distance_lower_bound(apex) < reach
            && (for_cone || (!same && !wide.misses(node)));
        if !(for_cone || near) {
            continue;
        }
        if node.second != 0 {
            // The child nearer the apex first: the triangles that narrow the cone and bound
            // the reach are mostly the apex's neighbours, and both then prune more.
            let (a, b) = (i + 1, node.second as usize);
            if nodes[a].distance2(apex) <= nodes[b].distance2(apex) {
                stack.extend([b, a]);
            } else {
                stack.extend([a, b]);
            }
            continue;
        }
        for k in node.start..node.end {
            meet(k, near, &mut cone, &mut open, &mut reach);
        }
    }
    // The last few that narrowed it are the tightest.
    let keep = narrowed.len().saturating_sub(HINTS);
    hints.narrowed.clear();
    hints.narrowed.extend_from_slice(&narrowed[keep..]);
    hints.nearest = nearest;
    match seek {
        Seek::Cone => ClearCone {
            cos: if open { cone.alpha.cos() } else { NO_CONE },
            reach: if open && cone.alpha >= wide.alpha {
                f64::INFINITY
            } else {
                0.0
            },
        },
        Seek::Reach(known) => ClearCone {
            cos: known.cos,
            reach: (reach * (1.0 - 1e-6)).max(0.0),
        },
    }
}

/// The reach is sought up to this fraction of the part's bounding-box diagonal. A traversal
/// that stops that far from the surface has left the dense leaves behind; seeking farther
/// visits every node of the wide cone out to the nearest triangle in it, which on the rabbit
/// cost more in proofs than it saved in traversals (a cap of 0.01 saved too little).
const REACH_CAP: f64 = 0.05;

/// Triangles handed from one face's proof to the next.
const HINTS: usize = 6;

/// What one face's proof hands to the next: the triangles that narrowed its cone (the last
/// [`HINTS`]) and the one that bounded its reach. Tried first, they narrow the neighbour's
/// cone and lower its reach early, so its traversal prunes more (the answers, minima over
/// all triangles, do not depend on the order).
#[derive(Debug, Default)]
struct Hints {
    narrowed: Vec<u32>,
    nearest: Option<u32>,
}

/// The distance from `p` to the triangle `t`, bounded below by the larger of the distances
/// to its plane and to its bounding ball about the centroid (before their rounding; NaN for
/// NaN corners).
fn distance_bound(t: &[P3; 3], p: &Point3<f64>) -> f64 {
    let e1 = Vector3::from(t[1]) - Vector3::from(t[0]);
    let e2 = Vector3::from(t[2]) - Vector3::from(t[0]);
    let normal = e1.cross(&e2);
    let to_plane = if normal.norm() > 0.0 {
        ((Point3::from(t[0]) - p).dot(&normal) / normal.norm()).abs()
    } else {
        0.0
    };
    let centre = Point3::from([0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0));
    let radius = t
        .iter()
        .map(|c| (Point3::from(*c) - centre).norm())
        .fold(0.0, f64::max);
    let to_ball = (centre - p).norm() - radius * (1.0 + 1e-9);
    to_plane.max(to_ball)
}

/// A lower bound of the distance from `p` to the triangle `t`: [`distance_bound`] less its
/// rounding, 0 where it is not a number.
fn distance_lower_bound(t: &[P3; 3], p: &Point3<f64>) -> f64 {
    let scale = t
        .iter()
        .map(|c| (Point3::from(*c) - p).amax())
        .fold(0.0, f64::max);
    let lb = distance_bound(t, p) - 1e-12 * scale;
    if lb.is_nan() {
        0.0
    } else {
        lb.max(0.0)
    }
}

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
    let lb = distance_bound(t, apex);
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

    fn random_direction(rng: &mut rand_chacha::ChaCha8Rng) -> Vector3<f64> {
        Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize()
    }

    /// A mesh, face numbers, and those faces' start points and normals.
    type StartPoints = (ShadowMesh, Vec<usize>, Vec<Point3<f64>>, Vec<Vector3<f64>>);

    /// The gear's mesh, every `step`-th face, and those faces' start points and normals.
    fn gear_start_points(step: usize) -> StartPoints {
        let s = crate::test_support::example_surface("gear");
        let mesh = ShadowMesh::indexed(
            s.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
            s.triangles.clone(),
        );
        let eps = 1e-4 * s.diagonal();
        let faces: Vec<usize> = (0..s.face_count()).step_by(step).collect();
        let apexes = faces
            .iter()
            .map(|&i| s.centroids[i] + s.normals[i] * eps)
            .collect();
        let axes = faces.iter().map(|&i| s.normals[i]).collect();
        (mesh, faces, apexes, axes)
    }

    /// The certificate's claim, checked by the exact test: segments from the apex to random
    /// points inside the certified cone are clear of every triangle.
    #[test]
    fn segments_inside_a_certified_cone_are_clear() {
        let (mesh, faces, apexes, axes) = gear_start_points(7);
        let triangles = mesh.triangles();
        let cosines: Vec<f64> = certificates(
            triangles,
            &hierarchy(triangles),
            &apexes,
            &axes,
            61f64.to_radians(),
            None,
        )
        .iter()
        .map(|c| c.cos)
        .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut certified, mut blocked_outside) = (0, 0);
        for (k, &c) in cosines.iter().enumerate() {
            let (apex, n) = (apexes[k], axes[k]);
            for _ in 0..8 {
                let d = random_direction(&mut rng);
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
    /// The cones, then their reaches, as a cluster gets them.
    fn both_stages(
        triangles: &[[P3; 3]],
        apexes: &[Point3<f64>],
        axes: &[Vector3<f64>],
        max_angle: f64,
    ) -> Vec<ClearCone> {
        let nodes = hierarchy(triangles);
        let cones = certificates(triangles, &nodes, apexes, axes, max_angle, None);
        let reached = certificates(triangles, &nodes, apexes, axes, max_angle, Some(&cones));
        for (c, r) in cones.iter().zip(&reached) {
            assert_eq!(c.cos, r.cos, "the reach keeps the cone");
            assert!(
                c.reach == 0.0 || c.reach == r.reach,
                "a whole cone's reach is infinite"
            );
        }
        reached
    }

    /// A floor with a wall 1 away: the cone about the floor's normal narrows to the wall's
    /// top edge (20 up, so atan(1/20)), and the wide cone is clear out to the wall.
    #[test]
    fn a_wall_bounds_the_cone_and_the_reach() {
        let floor = [
            [[-20.0, -20.0, 0.0], [20.0, -20.0, 0.0], [20.0, 20.0, 0.0]],
            [[-20.0, -20.0, 0.0], [20.0, 20.0, 0.0], [-20.0, 20.0, 0.0]],
        ];
        let wall = [
            [[1.0, -20.0, 0.0], [1.0, 20.0, 0.0], [1.0, 20.0, 20.0]],
            [[1.0, -20.0, 0.0], [1.0, 20.0, 20.0], [1.0, -20.0, 20.0]],
        ];
        let triangles: Vec<[P3; 3]> = floor.into_iter().chain(wall).collect();
        let apex = Point3::new(0.0, 0.0, 1e-3);
        let c = both_stages(&triangles, &[apex], &[Vector3::z()], 61f64.to_radians())[0];
        let alpha = c.cos.acos();
        let want = (1.0f64).atan2(20.0 - 1e-3);
        assert!(alpha < want && alpha > want - 1e-6, "{alpha} vs {want}");
        assert!(c.reach < 1.0 && c.reach > 0.999, "{}", c.reach);
        // Without the wall the whole wide cone is clear.
        let c = both_stages(&triangles[..2], &[apex], &[Vector3::z()], 61f64.to_radians())[0];
        assert_eq!(c.reach, f64::INFINITY);
        assert!((c.cos.acos() - (61f64.to_radians() - MARGIN)).abs() < 1e-12);
    }

    /// The reach's claim, checked by the exact test: segments from the apex within the wide
    /// cone and shorter than the reach are clear of every triangle.
    #[test]
    fn segments_within_a_certified_reach_are_clear() {
        let (mesh, faces, apexes, axes) = gear_start_points(3);
        let triangles = mesh.triangles();
        let max_angle = 61f64.to_radians();
        let certified = both_stages(triangles, &apexes, &axes, max_angle);
        let wide_cos = (max_angle - MARGIN).cos();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (mut bounded, mut checked) = (0, 0);
        for (k, c) in certified.iter().enumerate() {
            if !(c.reach > 0.0 && c.reach.is_finite()) {
                continue;
            }
            bounded += 1;
            let (apex, n) = (apexes[k], axes[k]);
            for _ in 0..8 {
                let d = random_direction(&mut rng);
                if d.dot(&n) < wide_cos {
                    continue;
                }
                // Up to just short of the reach, the longest segments most often.
                let length = c.reach * (1.0 - rng.random_range(0.0..1.0f64).powi(4)) * (1.0 - 1e-12);
                let end = apex + d * length;
                checked += 1;
                assert!(
                    mesh.segment_clear_brute_force(&[end.x, end.y, end.z], &[apex.x, apex.y, apex.z]),
                    "face {}: a segment within the reach is blocked",
                    faces[k]
                );
            }
        }
        assert!(bounded > 50, "faces with a finite reach: {bounded}");
        assert!(checked > 100, "segments checked: {checked}");
    }
}
