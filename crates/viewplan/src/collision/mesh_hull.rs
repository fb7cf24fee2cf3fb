//! A triangle-mesh body's extreme points, for lower bounds on its distances to convex
//! bodies from support points alone (design §5).

use parry3d::math::Vector as PVec;

use super::collider::to_f64;
use super::ordered;
use crate::geometry::Pose;

/// The extreme points of a triangle-mesh body (its convex hull's vertices, in the body's
/// frame): the mesh's support in any direction is theirs, so a separating direction gives a
/// lower bound on the distance to the mesh from a few hundred dot products instead of a
/// search of its triangles.
///
/// parry's distance query on its own hull is not used: on the built-in gear it put a mesh
/// vertex 7.4 mm from the hull although the hull holds it (their supports agree in every
/// direction tried), and a box 6.5 mm farther from the hull than from the mesh — a bound
/// above the distance it bounds. Only quickhull's points are used, through support points,
/// once verified in f64 (a closed surface with every hull vertex and every mesh vertex
/// behind every facet's plane); where that fails, the mesh's bounding-box corners (exact,
/// looser) stand in for them.
#[derive(Clone, Debug)]
pub(super) struct MeshHull {
    points: Vec<nalgebra::Vector3<f64>>,
}

impl MeshHull {
    pub(super) fn of(mesh: &parry3d::shape::TriMesh) -> MeshHull {
        let vertices = mesh.vertices();
        let verified = parry3d::transformation::try_convex_hull(vertices)
            .ok()
            .filter(|(hull, triangles)| holds_all(hull, triangles, vertices));
        let points = match verified {
            Some((hull, _)) => hull.iter().map(to_f64).collect(),
            None => {
                let b = mesh.local_aabb();
                let (lo, hi) = (to_f64(&b.mins), to_f64(&b.maxs));
                (0..8)
                    .map(|k| {
                        nalgebra::Vector3::from_fn(
                            |axis, _| if k >> axis & 1 == 0 { lo[axis] } else { hi[axis] },
                        )
                    })
                    .collect()
            }
        };
        MeshHull { points }
    }

    /// The point of the mesh farthest along `d` (object frame) with the body at `pose`.
    pub(super) fn support(&self, pose: &Pose, d: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
        let local = pose.rotation.inverse() * d;
        let best = self
            .points
            .iter()
            .max_by(|a, b| a.dot(&local).total_cmp(&b.dot(&local)))
            .expect("a hull has points");
        // A point: translated as well as turned.
        (pose * nalgebra::Point3::from(*best)).coords
    }
}

/// True when `triangles` over `vertices` form a closed surface with every one of `vertices`
/// and `points` behind (or on) the plane of every triangle, oriented away from the hull's
/// centroid — then the surface bounds a convex polyhedron holding all of `points`. In f64,
/// where the planes of f32 corners are exact to ~1e-16 of their size: a point may stand
/// out by at most 1e-12 of the hull's size.
fn holds_all(vertices: &[PVec], triangles: &[[u32; 3]], points: &[PVec]) -> bool {
    if vertices.len() < 4 || triangles.len() < 4 {
        return false;
    }
    let mut edges: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    for t in triangles {
        for k in 0..3 {
            *edges.entry(ordered(t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    if edges.values().any(|&n| n != 2) {
        return false;
    }
    let centroid = vertices.iter().map(to_f64).sum::<nalgebra::Vector3<f64>>() / vertices.len() as f64;
    let size = vertices
        .iter()
        .map(|v| (to_f64(v) - centroid).norm())
        .fold(0.0, f64::max);
    let tolerance = 1e-12 * size.max(1e-9);
    triangles.iter().all(|t| {
        let [a, b, c] = t.map(|i| to_f64(&vertices[i as usize]));
        let mut n = (b - a).cross(&(c - a));
        let len = n.norm();
        if len <= 0.0 {
            // A degenerate facet bounds nothing; its neighbours' planes do.
            return true;
        }
        n /= len;
        if n.dot(&(centroid - a)) > 0.0 {
            n = -n;
        }
        vertices
            .iter()
            .chain(points)
            .all(|p| n.dot(&(to_f64(p) - a)) <= tolerance)
    })
}
