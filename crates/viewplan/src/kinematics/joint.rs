//! Joints and links with URDF semantics (design §5): a joint's child frame is
//! `H_parent_child(q) = origin · motion(q)`, revolute about or prismatic along its axis.

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::geometry::Pose;
use crate::shape::Shape;

/// The motion a joint allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    Fixed,
    Revolute,
    Prismatic,
}

/// One joint: `H_parent_child(q) = origin · motion(q)` (URDF semantics).
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    pub parent: usize,
    pub child: usize,
    /// The child frame at q = 0, in the parent link frame.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// `[lower, upper]`, metres or radians.
    pub limits: [f64; 2],
    /// Maximum speed, m/s or rad/s.
    pub velocity: f64,
    /// Maximum acceleration, m/s² or rad/s² (URDF has none: see [`default_acceleration`]).
    pub acceleration: f64,
}

/// The acceleration assumed where neither the URDF nor the cell file gives one: full speed
/// in half a second, a moderate figure for stages and arms alike (UR's own `movej` default
/// is 1.4 rad/s² at 1.05 rad/s, i.e. 0.75 s). Set `acceleration` in the cell file for yours.
pub fn default_acceleration(velocity: f64) -> f64 {
    2.0 * velocity
}

impl Joint {
    /// `H_parent_child` at joint value `q`.
    pub fn transform(&self, q: f64) -> Pose {
        match self.kind {
            JointType::Fixed => self.origin,
            JointType::Revolute => self.origin * UnitQuaternion::from_axis_angle(&self.axis, q),
            JointType::Prismatic => self.origin * Translation3::from(self.axis.into_inner() * q),
        }
    }
}

/// A piece of a link's collision geometry.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub shape: Shape,
    /// Shape frame in the link frame.
    pub origin: Pose,
}

#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    pub collision: Vec<LinkShape>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_transforms_by_hand() {
        let origin = Pose::translation(0.0, 0.0, 0.1);
        let mut j = Joint {
            name: "j".into(),
            kind: JointType::Revolute,
            parent: 0,
            child: 1,
            origin,
            axis: Vector3::x_axis(),
            limits: [-1.0, 1.0],
            velocity: 1.0,
            acceleration: 2.0,
        };
        // Revolute 90° about x after lifting 0.1 m: y → z, the origin stays at (0, 0, 0.1).
        let h = j.transform(std::f64::consts::FRAC_PI_2);
        assert!((h.rotation * Vector3::y() - Vector3::z()).norm() < 1e-15);
        assert!((h.translation.vector - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-15);
        j.kind = JointType::Prismatic;
        let h = j.transform(0.25);
        assert!((h.translation.vector - Vector3::new(0.25, 0.0, 0.1)).norm() < 1e-15);
        j.kind = JointType::Fixed;
        assert_eq!(j.transform(0.7), origin);
    }
}
