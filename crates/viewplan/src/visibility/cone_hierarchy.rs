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
}

/// The cone `{x : ∠(x − apex, axis) ≤ α}` as the planes that bound it: every plane through
/// the apex whose normal is within `90° − α` of the axis has the whole cone on its front, so
/// a box behind one of them is outside the cone. Trigonometry once per change of `α`, none
/// per node.
pub(super) struct Cone<'a> {
    apex: &'a Point3<f64>,
    axis: &'a Vector3<f64>,
    /// `|axis|` component-wise, for a box's reach along it.
    abs_axis: Vector3<f64>,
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
            abs_axis: axis.abs(),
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

    /// True when no point of `node`'s box is in the cone: the box is behind the apex plane,
    /// or behind the bounding plane tilted away from it by the largest allowed tilt (a box is
    /// behind the plane of normal `m` when `(c − apex)·m + Σ e_k·|m_k| < 0`).
    #[inline]
    pub(super) fn misses(&self, node: &Node) -> bool {
        let v = node.centre - self.apex.coords;
        if v.dot(self.axis) + node.half.dot(&self.abs_axis) < -node.tolerance {
            return true;
        }
        self.tilted_normal(&v)
            .is_some_and(|m| v.dot(&m) + node.half.dot(&m.abs()) < -node.tolerance)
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
