//! The geometry the clear-cone proofs (`clear_cones`) descend: a binary hierarchy of f64
//! boxes over the part's triangles in BVH leaf order, and a cone about a face's normal as the
//! planes that bound it, which tells a box or a triangle wholly outside it. Every test keeps a
//! margin over its rounding, so "outside" is certain.

use nalgebra::{Point3, Vector3};

use super::segment_triangle::P3;

/// Triangles per leaf of the bounding-box hierarchy.
const LEAF: usize = 4;

/// Angular margin (radians) kept below every certified angle.
pub(super) const MARGIN: f64 = 1e-7;

/// A node of a binary hierarchy of f64 boxes over consecutive triangles (the BVH's leaf
/// order is spatially coherent, so halving index ranges gives tight boxes).
#[derive(Clone, Copy, Debug)]
pub(super) struct Node {
    centre: Vector3<f64>,
    pub(super) half: Vector3<f64>,
    /// Rounding allowance of a plane test on this box: `1e-12 ×` its largest coordinate.
    tolerance: f64,
    /// Triangles `start..end`.
    pub(super) start: u32,
    pub(super) end: u32,
    /// Index of the second child (the first follows this node); 0 for a leaf.
    pub(super) second: u32,
    /// The triangles' area-weighted mean normal (unit; zero where they have no area) and
    /// the range of `normal·(x − centre)` over their corners: a slab that, with the box,
    /// bounds a patch of surface tilted against the axes far more tightly than the box.
    normal: Vector3<f64>,
    slab: [f64; 2],
}

impl Node {
    /// A lower bound of the distance from `p` to the box.
    pub(super) fn distance_lower_bound(&self, p: &Point3<f64>) -> f64 {
        let gap = (self.centre - p.coords).abs() - self.half;
        gap.sup(&Vector3::zeros()).norm() - self.tolerance
    }

    /// Squared distance from `p` to the box's centre.
    pub(super) fn distance2(&self, p: &Point3<f64>) -> f64 {
        (self.centre - p.coords).norm_squared()
    }

    /// An upper bound of `d·(x − centre)` over the node's box (before rounding).
    #[inline]
    fn box_extent(&self, d: &Vector3<f64>) -> f64 {
        self.half.dot(&d.abs())
    }

    /// An upper bound of `d·(x − centre)` over the node's triangles (before rounding) from
    /// the slab: the part of `d` along the slab's normal bounded by its range, the rest by
    /// the box. Often far tighter than [`box_extent`](Self::box_extent) near a face.
    ///
    /// Why the slab: near a face, the boxes of its neighbours straddle its tangent plane
    /// wherever the surface runs oblique to the axes, and a proof (`clear_cones`) descends
    /// them; the slab of a patch of smooth surface is thin and puts it behind the plane. On
    /// the rabbit it spares a fifth of the proofs' nodes and half of their leaves.
    #[inline]
    fn slab_extent(&self, d: &Vector3<f64>) -> f64 {
        let along = d.dot(&self.normal);
        let across = d - self.normal * along;
        along * if along >= 0.0 { self.slab[1] } else { self.slab[0] } + self.half.dot(&across.abs())
    }

    /// True when the node lies wholly behind the plane through `apex` of normal `m`
    /// (`v = centre − apex`) by the bound `extent`.
    #[inline]
    fn behind(&self, v: &Vector3<f64>, m: &Vector3<f64>, extent: fn(&Node, &Vector3<f64>) -> f64) -> bool {
        v.dot(m) + extent(self, m) < -self.tolerance
    }
}

/// The cone `{x : ∠(x − apex, axis) ≤ α}` as the planes that bound it: every plane through
/// the apex whose normal is within `90° − α` of the axis has the whole cone on its front, so
/// a box behind one of them is outside the cone. Trigonometry once per change of `α`, none
/// per node.
pub(super) struct Cone<'a> {
    apex: &'a Point3<f64>,
    axis: &'a Vector3<f64>,
    pub(super) alpha: f64,
    /// cos and sin of the tilt `90° − α − margin` allowed for a bounding plane's normal.
    cos_tilt: f64,
    sin_tilt: f64,
}

impl<'a> Cone<'a> {
    pub(super) fn new(apex: &'a Point3<f64>, axis: &'a Vector3<f64>, alpha: f64) -> Self {
        let mut cone = Cone {
            apex,
            axis,
            alpha: 0.0,
            cos_tilt: 1.0,
            sin_tilt: 0.0,
        };
        cone.narrow_to(alpha);
        cone
    }

    pub(super) fn narrow_to(&mut self, alpha: f64) {
        self.alpha = alpha;
        let tilt = (std::f64::consts::FRAC_PI_2 - alpha - MARGIN).max(0.0);
        (self.sin_tilt, self.cos_tilt) = tilt.sin_cos();
    }

    /// True when no point of `node`'s triangles is in the cone: they are behind the apex
    /// plane, or behind the bounding plane tilted away from the node by the largest allowed
    /// tilt, by the bound of the node's box (behind the plane of normal `m` when
    /// `(c − apex)·m + Σ e_k·|m_k| < 0`) or of its slab.
    #[inline]
    pub(super) fn misses(&self, node: &Node) -> bool {
        let v = node.centre - self.apex.coords;
        let tilted = self.tilted_normal(&v);
        // The box's bounds first: they settle most nodes, far from the apex, for less.
        [Node::box_extent, Node::slab_extent].into_iter().any(|extent| {
            node.behind(&v, self.axis, extent) || tilted.is_some_and(|m| node.behind(&v, &m, extent))
        })
    }

    /// True when all three corners of `t` are behind the apex plane (by more than the
    /// rounding): the triangle cannot meet a cone narrower than 90°.
    pub(super) fn behind_apex(&self, t: &[P3; 3]) -> bool {
        let w = t.map(|c| Point3::from(c) - self.apex);
        let scale = 1.0 + w.iter().map(|w| w.amax()).fold(0.0, f64::max);
        w.iter().all(|w| w.dot(self.axis) < -1e-12 * scale)
    }

    /// The same test for a triangle: all three corners behind the plane tilted away from
    /// the triangle's centroid (the triangle is convex, so it is behind too).
    pub(super) fn misses_triangle(&self, t: &[P3; 3]) -> bool {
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
pub(super) fn hierarchy(triangles: &[[P3; 3]]) -> Vec<Node> {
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
        let normal = triangles[start..end]
            .iter()
            .map(|[a, b, c]| {
                (Vector3::from(*b) - Vector3::from(*a)).cross(&(Vector3::from(*c) - Vector3::from(*a)))
            })
            .sum::<Vector3<f64>>()
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros);
        let slab = triangles[start..end]
            .iter()
            .flatten()
            .map(|c| normal.dot(&(Vector3::from(*c) - centre)))
            .fold([f64::MAX, f64::MIN], |[lo, hi], h| [lo.min(h), hi.max(h)]);
        nodes.push(Node {
            centre,
            half,
            tolerance: 1e-12 * (1.0 + centre.abs().max() + half.max()),
            start: start as u32,
            end: end as u32,
            second: 0,
            normal,
            slab,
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A flat grid of `n × n` squares of side `h` (two triangles each) about the origin, in
    /// the plane spanned by the unit vectors `u` and `w`.
    fn flat_grid(u: &Vector3<f64>, w: &Vector3<f64>, n: usize, h: f64) -> Vec<[P3; 3]> {
        let at = |i: usize, j: usize| {
            let p = u * ((i as f64 - n as f64 / 2.0) * h) + w * ((j as f64 - n as f64 / 2.0) * h);
            [p.x, p.y, p.z]
        };
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .flat_map(|(i, j)| {
                [
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                    [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                ]
            })
            .collect()
    }

    #[test]
    fn box_and_slab_bounds_hold_every_corner() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        // Small random triangles along a curve: consecutive ones are near each other, as in
        // a BVH's leaf order.
        let triangles: Vec<[P3; 3]> = (0..300)
            .map(|i| {
                let t = i as f64 * 0.01;
                let c = [t.cos(), (2.0 * t).sin(), 0.3 * t];
                [0, 1, 2].map(|_| [0, 1, 2].map(|k| c[k] + rng.random_range(-0.02..0.02)))
            })
            .collect();
        let nodes = hierarchy(&triangles);
        let mut slab_tighter = 0;
        for node in &nodes {
            for _ in 0..40 {
                let d = Vector3::from([0, 1, 2].map(|_| rng.random_range(-1.0..1.0f64)));
                let reach = triangles[node.start as usize..node.end as usize]
                    .iter()
                    .flatten()
                    .map(|c| d.dot(&(Vector3::from(*c) - node.centre)))
                    .fold(f64::MIN, f64::max);
                assert!(node.box_extent(&d) >= reach - 1e-12);
                assert!(node.slab_extent(&d) >= reach - 1e-12);
                slab_tighter += usize::from(node.slab_extent(&d) < node.box_extent(&d));
            }
        }
        assert!(slab_tighter > 0, "the slab is tighter than the box somewhere");
    }

    #[test]
    fn a_tilted_patch_is_behind_a_plane_its_box_straddles() {
        // A flat patch 2 cm wide whose normal is (1, 1, 1)/√3, and an apex 0.1 mm above its
        // centre with the patch's normal as axis: every point of the patch is behind the
        // apex plane, but its box, 2 cm deep along every axis, straddles it.
        let normal = Vector3::new(1.0, 1.0, 1.0).normalize();
        let u = Vector3::new(1.0, -1.0, 0.0).normalize();
        let w = normal.cross(&u);
        let triangles = flat_grid(&u, &w, 8, 0.0025);
        let nodes = hierarchy(&triangles);
        let root = &nodes[0];
        let above = Point3::from(normal * 1e-4);
        let cone = Cone::new(&above, &normal, 60f64.to_radians());
        let v = root.centre - above.coords;
        assert!(
            !root.behind(&v, &normal, Node::box_extent),
            "the box alone straddles the plane"
        );
        assert!(root.behind(&v, &normal, Node::slab_extent));
        assert!(cone.misses(root));
        // From 0.1 mm below, looking up through the patch, the patch is in the cone.
        let below = Point3::from(-normal * 1e-4);
        assert!(!Cone::new(&below, &normal, 60f64.to_radians()).misses(root));
        // And a narrow cone from the apex above, along the patch's plane: the patch's edge
        // lies in it, so no bound may dismiss it.
        assert!(!Cone::new(&above, &u, 5f64.to_radians()).misses(root));
    }
}
