//! The parry collider of a cell's shape (design §5), and the conversions between viewplan's
//! f64 poses and vectors and parry's f32 ones.

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose as PPose, Rot3, Vector as PVec};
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

/// A parry (f32) vector in f64.
pub(super) fn to_f64(v: &PVec) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}
