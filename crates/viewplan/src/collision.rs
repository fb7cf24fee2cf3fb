//! Collision checking (design §5): the object against the sensor housing, the stage links
//! and the cell bodies, and the robot against itself, with allowed pairs. Two bodies collide
//! when they come closer than the clearance (touching is a collision).
//!
//! Narrow phase is parry3d's `closest_points` with the clearance as margin. Primitive shapes
//! stay primitives; link meshes are replaced by their convex hulls (conservative, and the
//! shape class parry handles against everything); the part itself is a triangle mesh.

use std::collections::HashSet;

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose as PPose, Rot3, Vector as PVec};
use parry3d::query::{closest_points, ClosestPoints};
use parry3d::shape::SharedShape;

use crate::geometry::Pose;
use crate::mesh::MeshError;
use crate::shape::{Shape, ShapeMesh};

/// Converts a pose to parry's (f32) type.
pub fn to_parry(p: &Pose) -> PPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PPose::from_parts(
        PVec::new(t.x as f32, t.y as f32, t.z as f32),
        Rot3::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

/// A shape parry cannot use.
#[derive(Debug, thiserror::Error)]
pub enum ColliderError {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error("{0}: cannot build a convex hull of this mesh (flat or degenerate)")]
    NoHull(String),
}

/// parry's cylinders run along y; ours (and URDF's) along z.
fn z_to_y() -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    )
}

/// The parry collider of a shape and the extra pose it needs in the shape's frame. Primitive
/// shapes stay primitives; a mesh becomes its convex hull (conservative). `mesh` holds a mesh
/// shape's triangles when the caller has loaded them already.
pub fn collider(shape: &Shape, mesh: Option<&ShapeMesh>) -> Result<(SharedShape, Pose), ColliderError> {
    let f = |v: f64| v as f32;
    Ok(match shape {
        Shape::Box { size } => (
            SharedShape::cuboid(0.5 * f(size[0]), 0.5 * f(size[1]), 0.5 * f(size[2])),
            Pose::identity(),
        ),
        Shape::Cylinder { radius, length } => (SharedShape::cylinder(0.5 * f(*length), f(*radius)), z_to_y()),
        Shape::Sphere { radius } => (SharedShape::ball(f(*radius)), Pose::identity()),
        Shape::Mesh { path, scale } => {
            let m = ShapeMesh::or_load(mesh, path, scale)?;
            let points: Vec<PVec> = m
                .vertices
                .iter()
                .map(|p| PVec::new(f(p.x), f(p.y), f(p.z)))
                .collect();
            let hull = SharedShape::convex_hull(&points)
                .ok_or_else(|| ColliderError::NoHull(path.display().to_string()))?;
            (hull, Pose::identity())
        }
    })
}

/// A solid in the collision model.
#[derive(Clone)]
pub struct CollisionBody {
    pub name: String,
    /// Which group (link) the body moves with; bodies of the same group never collide.
    pub group: usize,
    pub shape: SharedShape,
}

impl std::fmt::Debug for CollisionBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CollisionBody({}, group {})", self.name, self.group)
    }
}

/// A set of bodies with the pairs of groups that may touch.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub bodies: Vec<CollisionBody>,
    allowed_groups: HashSet<(usize, usize)>,
    allowed_bodies: HashSet<(usize, usize)>,
    /// Minimum distance between checked bodies, metres.
    pub clearance: f64,
    /// Per body, the convex hull of a triangle-mesh body (the part): a distance to it is a
    /// lower bound of the distance to the mesh, at the cost of one GJK instead of a BVH
    /// search over triangles.
    hulls: Vec<Option<SharedShape>>,
}

/// Distance between two balls' surfaces (negative when they overlap).
fn sphere_gap(a: &(nalgebra::Point3<f64>, f64), b: &(nalgebra::Point3<f64>, f64)) -> f64 {
    (a.0 - b.0).norm() - a.1 - b.1
}

fn ordered(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

impl CollisionModel {
    pub fn new(bodies: Vec<CollisionBody>, clearance: f64) -> Self {
        let hulls = bodies
            .iter()
            .map(|b| {
                b.shape
                    .as_trimesh()
                    .and_then(|m| SharedShape::convex_hull(m.vertices()))
            })
            .collect();
        CollisionModel {
            hulls,
            bodies,
            allowed_groups: HashSet::new(),
            allowed_bodies: HashSet::new(),
            clearance,
        }
    }

    /// Groups `a` and `b` may touch (e.g. links joined by a joint).
    pub fn allow_groups(&mut self, a: usize, b: usize) {
        self.allowed_groups.insert(ordered(a, b));
    }

    /// Bodies `a` and `b` may touch.
    pub fn allow_bodies(&mut self, a: usize, b: usize) {
        self.allowed_bodies.insert(ordered(a, b));
    }

    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Is the pair checked at all?
    pub fn checked(&self, a: usize, b: usize) -> bool {
        let (ga, gb) = (self.bodies[a].group, self.bodies[b].group);
        ga != gb
            && !self.allowed_groups.contains(&ordered(ga, gb))
            && !self.allowed_bodies.contains(&ordered(a, b))
    }

    /// The checked pairs that could come closer than the clearance during a move, given each
    /// body's pose at its start and how far each can travel during it (`travel`, metres):
    /// those whose bounding spheres are not kept apart by more than the clearance plus the
    /// travel of both (design §8b). The others need no check anywhere on the move.
    pub fn pairs_within_reach(&self, poses: &[Pose], travel: &[f64]) -> Vec<(usize, usize)> {
        let spheres = self.spheres(poses);
        let mut pairs = Vec::new();
        for a in 0..self.bodies.len() {
            for b in a + 1..self.bodies.len() {
                if self.checked(a, b)
                    && sphere_gap(&spheres[a], &spheres[b]) <= self.clearance + travel[a] + travel[b]
                {
                    pairs.push((a, b));
                }
            }
        }
        pairs
    }

    /// Each body's bounding sphere (centre, radius) at `poses`.
    fn spheres(&self, poses: &[Pose]) -> Vec<(nalgebra::Point3<f64>, f64)> {
        poses
            .iter()
            .zip(&self.bodies)
            .map(|(p, b)| {
                let s = b.shape.compute_local_bounding_sphere();
                let c = s.center();
                (
                    p * nalgebra::Point3::new(c.x as f64, c.y as f64, c.z as f64),
                    s.radius() as f64,
                )
            })
            .collect()
    }

    /// Design §8b, conservative advancement over `pairs`: given each body's pose and how far
    /// each can travel per unit of a move's progress (`travel`, metres), the largest
    /// progress step over which no pair can come closer than the clearance —
    /// `min over pairs of (d − clearance) / (travel_a + travel_b)` — or the first pair that
    /// is already closer. Steps are refined only between `min_step` (the caller steps at
    /// least that far anyway) and `max_step` (what is left of the move). Bounding spheres
    /// give a lower bound on `d` first; the exact distance is computed only where that bound
    /// does not already settle it.
    pub fn safe_advance(
        &self,
        poses: &[Pose],
        pairs: &[(usize, usize)],
        travel: &[f64],
        min_step: f64,
        max_step: f64,
    ) -> Result<f64, (usize, usize)> {
        let spheres = self.spheres(poses);
        let c = self.clearance;
        let mut best = f64::INFINITY;
        for &(a, b) in pairs {
            let rate = travel[a] + travel[b];
            // A lower bound `d` on the distance settles the pair when it is beyond the
            // clearance and its step reaches as far as matters.
            let settled = |d: f64, best: f64| {
                d > c && (rate == 0.0 || (d - c) / rate >= best.min(max_step) || best <= min_step)
            };
            let step = |d: f64| if rate > 0.0 { (d - c) / rate } else { f64::INFINITY };
            // The spheres alone may prove this pair free for as far as it matters.
            let lower = sphere_gap(&spheres[a], &spheres[b]);
            if settled(lower, best) {
                best = best.min(step(lower));
                continue;
            }
            let (pa, pb) = (to_parry(&poses[a]), to_parry(&poses[b]));
            if self.hulls[a].is_some() || self.hulls[b].is_some() {
                let hull = |k: usize| self.hulls[k].as_ref().unwrap_or(&self.bodies[k].shape);
                if let Ok(d) = parry3d::query::distance(&pa, &*hull(a).0, &pb, &*hull(b).0) {
                    // Less a micrometre: GJK's distance may exceed the true one in its last digits.
                    let d = d.distance as f64 - 1e-6;
                    if settled(d, best) {
                        best = best.min(step(d));
                        continue;
                    }
                }
            }
            let d = parry3d::query::distance(&pa, &*self.bodies[a].shape.0, &pb, &*self.bodies[b].shape.0);
            match d {
                // Near the clearance the verdict is the pose check's own (GJK distances and
                // closest points can disagree in the last digits): a sample passes here
                // exactly when it passes `first_collision`.
                Ok(d) if d.distance as f64 <= 2.0 * c.max(1e-4) => {
                    if self.pair_collides(&pa, a, &pb, b) {
                        return Err((a, b));
                    }
                    best = best.min(step((d.distance as f64).max(c)));
                }
                Ok(d) => best = best.min(step(d.distance as f64)),
                // A pair parry cannot measure: a collision (never silently pass it).
                Err(_) => return Err((a, b)),
            }
        }
        Ok(best)
    }

    /// The first checked pair closer than the clearance, given each body's pose in a common
    /// frame; `None` when the configuration is collision-free.
    pub fn first_collision(&self, poses: &[Pose]) -> Option<(usize, usize)> {
        let pp: Vec<PPose> = poses.iter().map(to_parry).collect();
        for a in 0..self.bodies.len() {
            for b in a + 1..self.bodies.len() {
                if self.checked(a, b) && self.pair_collides(&pp[a], a, &pp[b], b) {
                    return Some((a, b));
                }
            }
        }
        None
    }

    /// Are bodies `a` and `b` at these poses closer than the clearance? The one verdict of
    /// both the pose check and the move check.
    fn pair_collides(&self, pa: &PPose, a: usize, pb: &PPose, b: usize) -> bool {
        let margin = self.clearance as f32;
        let (sa, sb) = (&*self.bodies[a].shape.0, &*self.bodies[b].shape.0);
        match closest_points(pa, sa, pb, sb, margin) {
            Ok(ClosestPoints::Disjoint) => false,
            Ok(_) => true,
            // parry has no query for this pair of shape classes: fall back to the distance
            // query, and failing that, report a collision (never silently pass an unchecked
            // pair).
            Err(_) => !matches!(parry3d::query::distance(pa, sa, pb, sb), Ok(d) if d.distance > margin),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_collider_runs_along_z() {
        // A cylinder 0.2 m long about z: a ball 0.15 m up the z axis is clear of its side,
        // one 0.09 m up is inside it.
        let (cyl, extra) = collider(
            &Shape::Cylinder {
                radius: 0.01,
                length: 0.2,
            },
            None,
        )
        .unwrap();
        let ball = SharedShape::ball(0.001);
        let bodies = vec![
            CollisionBody {
                name: "cylinder".into(),
                group: 0,
                shape: cyl,
            },
            CollisionBody {
                name: "ball".into(),
                group: 1,
                shape: ball,
            },
        ];
        let m = CollisionModel::new(bodies, 0.0);
        let at = |z: f64| vec![extra, Pose::translation(0.0, 0.0, z)];
        assert!(m.first_collision(&at(0.09)).is_some());
        assert!(m.first_collision(&at(0.15)).is_none());
        let flat = ShapeMesh {
            vertices: vec![nalgebra::Point3::origin(); 4],
            triangles: vec![[0, 1, 2]],
        };
        let e = collider(
            &Shape::Mesh {
                path: "flat.stl".into(),
                scale: [1.0; 3],
            },
            Some(&flat),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("flat.stl") && e.to_string().contains("convex hull"),
            "{e}"
        );
    }

    #[test]
    fn clearance_counts_as_collision() {
        let cube = SharedShape::cuboid(0.05, 0.05, 0.05);
        let bodies = vec![
            CollisionBody {
                name: "a".into(),
                group: 0,
                shape: cube.clone(),
            },
            CollisionBody {
                name: "b".into(),
                group: 1,
                shape: cube,
            },
        ];
        let m = CollisionModel::new(bodies, 0.001);
        let at = |x: f64| vec![Pose::identity(), Pose::translation(x, 0.0, 0.0)];
        assert!(m.first_collision(&at(0.0995)).is_some(), "overlapping");
        assert!(
            m.first_collision(&at(0.1005)).is_some(),
            "0.5 mm apart: inside the clearance"
        );
        assert!(m.first_collision(&at(0.1015)).is_none(), "1.5 mm apart: free");
        let mut m2 = m.clone();
        m2.allow_groups(0, 1);
        assert!(m2.first_collision(&at(0.0)).is_none(), "allowed pair");
    }
}
