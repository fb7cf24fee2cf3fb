//! Frames and transforms shared by every stage (DESIGN.md §2).
//!
//! A [`Pose`] `H_A_B` is the rigid transform of frame B expressed in frame A: it maps
//! B-coordinates to A-coordinates, and poses compose left to right
//! (`H_W_O = H_W_B * H_B_E * H_E_O`). Units are metres and radians throughout.

use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform `H_A_B` (frame B in frame A).
pub type Pose = Isometry3<f64>;

/// A 4×4 homogeneous matrix, row-major, as written to JSON files.
pub type RowMajor4 = [[f64; 4]; 4];

/// The pose as a row-major 4×4 matrix.
pub fn pose_to_rows(pose: &Pose) -> RowMajor4 {
    let m: Matrix4<f64> = pose.to_homogeneous();
    let mut rows = [[0.0; 4]; 4];
    for (r, row) in rows.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = m[(r, c)];
        }
    }
    rows
}

/// Reads a row-major 4×4 rigid transform, checking that it is one: finite, a last row of
/// `[0, 0, 0, 1]`, and an orthonormal right-handed rotation (to 1e-6).
pub fn pose_from_rows(rows: &RowMajor4) -> Result<Pose, String> {
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err("the matrix holds a NaN or infinite value".into());
    }
    let last = rows[3];
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
        return Err(format!("the last row must be [0, 0, 0, 1], found {last:?}"));
    }
    let r = Matrix3::new(
        rows[0][0], rows[0][1], rows[0][2], rows[1][0], rows[1][1], rows[1][2], rows[2][0], rows[2][1],
        rows[2][2],
    );
    let err = (r.transpose() * r - Matrix3::identity()).abs().max();
    if err > 1e-6 || r.determinant() < 0.0 {
        return Err("the upper-left 3×3 block is not a rotation (orthonormal, determinant +1)".into());
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Pose::from_parts(
        Translation3::new(rows[0][3], rows[1][3], rows[2][3]),
        rot,
    ))
}

/// The rotation part as a 3×3 row-major matrix.
pub fn rotation_rows(pose: &Pose) -> [[f64; 3]; 3] {
    let m = pose.rotation.to_rotation_matrix();
    let m = m.matrix();
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Unit quaternion `[w, x, y, z]`, scalar first (DESIGN.md §2), with `w ≥ 0`.
pub fn quaternion_wxyz(pose: &Pose) -> [f64; 4] {
    let q = pose.rotation.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

/// The viewpoint frame of DESIGN.md §4.3 for a camera at `origin` looking along `heading`:
/// `z = heading`, `y` = the object's +z made orthogonal to `z` (the object's +y where the two
/// are within 1° of parallel), `x = y × z`. The result is right-handed (`x × y = z`).
pub fn viewing_frame(origin: Point3<f64>, heading: Vector3<f64>) -> Pose {
    let z = heading.normalize();
    let up = if z.z.abs() > 1f64.to_radians().cos() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let y = (up - z * up.dot(&z)).normalize();
    let x = y.cross(&z);
    let r = Matrix3::from_columns(&[x, y, z]);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Pose::from_parts(Translation3::from(origin.coords), rot)
}

/// A right-handed frame from its x, y, z axes (columns), which must be orthonormal.
pub fn frame_from_axes(origin: Point3<f64>, x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Pose {
    let r = Matrix3::from_columns(&[x, y, z]);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Pose::from_parts(Translation3::from(origin.coords), rot)
}

/// Angle between two vectors in radians, robust near 0 and π.
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let p = Pose::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, 0.2, -0.7));
        let back = pose_from_rows(&pose_to_rows(&p)).unwrap();
        assert!((back.to_homogeneous() - p.to_homogeneous()).abs().max() < 1e-12);
    }

    #[test]
    fn rejects_non_rigid_matrices() {
        let mut rows = pose_to_rows(&Pose::identity());
        rows[0][0] = 2.0;
        assert!(pose_from_rows(&rows).is_err());
        let mut rows = pose_to_rows(&Pose::identity());
        rows[3][0] = 1.0;
        assert!(pose_from_rows(&rows).is_err());
        let mut rows = pose_to_rows(&Pose::identity());
        rows[1][3] = f64::NAN;
        assert!(pose_from_rows(&rows).is_err());
        // A reflection is orthonormal but not a rotation.
        let mut rows = pose_to_rows(&Pose::identity());
        rows[2][2] = -1.0;
        assert!(pose_from_rows(&rows).is_err());
    }

    #[test]
    fn viewing_frame_follows_design_rule() {
        let f = viewing_frame(Point3::origin(), Vector3::new(1.0, 0.0, 0.0));
        let m = f.rotation.to_rotation_matrix();
        // z along heading, y = object +z, x = y × z = z × x... = (0,0,1)×(1,0,0) = (0,1,0)
        assert!((m * Vector3::z() - Vector3::x()).norm() < 1e-12);
        assert!((m * Vector3::y() - Vector3::z()).norm() < 1e-12);
        assert!((m * Vector3::x() - Vector3::y()).norm() < 1e-12);
        // Looking straight down: y falls back to the object's +y.
        let f = viewing_frame(Point3::origin(), Vector3::new(0.0, 0.0, -1.0));
        let m = f.rotation.to_rotation_matrix();
        assert!((m * Vector3::y() - Vector3::y()).norm() < 1e-12);
        assert!((m * Vector3::x() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
    }
}
