//! The built-in default cell (design §5), used whenever no cell file is given: the paper's
//! stage — a linear axis (PI LS-180), a rotary table (PI PRS-200) and a goniometer
//! (PI WT-120) carrying the object on a post — in front of a fixed sensor. The exact PI
//! geometry is not public: the values are the design's.

use nalgebra::{Point3, Vector3};

use super::{Attach, Cell, CellBody, Setup};
use crate::geometry::{look_at, Pose};
use crate::kinematics::{default_acceleration, Chain, Joint, JointType, Link, Robot};
use crate::shape::Shape;

/// The acquisition time assumed at each pose, seconds: an assumed figure for one
/// structured-light capture (not a datasheet's); set `exposure_time` in the cell file.
pub const DEFAULT_EXPOSURE_TIME: f64 = 0.2;

impl Cell {
    /// The built-in default cell of design §5: linear_y (±0.10 m, 0.05 m/s) → rotary_yaw
    /// (±180°, 60°/s) → goniometer_pitch (±60° about x through (0, 0, 0.10), 10°/s) carrying
    /// the post and the object; the sensor fixed at (0, −0.525, 0.15) looking along +y.
    pub fn default_stage() -> Cell {
        let link = |name: &str| Link {
            name: name.into(),
            collision: Vec::new(),
        };
        let links = vec![
            link("base"),
            link("linear_carriage"),
            link("rotary_table"),
            link("goniometer"),
        ];
        let joints = vec![
            Joint {
                name: "linear_y".into(),
                kind: JointType::Prismatic,
                parent: 0,
                child: 1,
                origin: Pose::identity(),
                axis: Vector3::y_axis(),
                limits: [-0.10, 0.10],
                velocity: 0.05,
                acceleration: default_acceleration(0.05),
            },
            Joint {
                name: "rotary_yaw".into(),
                kind: JointType::Revolute,
                parent: 1,
                child: 2,
                origin: Pose::identity(),
                axis: Vector3::z_axis(),
                limits: [-std::f64::consts::PI, std::f64::consts::PI],
                velocity: 60f64.to_radians(),
                acceleration: default_acceleration(60f64.to_radians()),
            },
            Joint {
                name: "goniometer_pitch".into(),
                kind: JointType::Revolute,
                parent: 2,
                child: 3,
                origin: Pose::translation(0.0, 0.0, 0.10),
                axis: Vector3::x_axis(),
                limits: [-60f64.to_radians(), 60f64.to_radians()],
                velocity: 10f64.to_radians(),
                acceleration: default_acceleration(10f64.to_radians()),
            },
        ];
        let robot =
            Robot::new("default-stage (LS-180 + PRS-200 + WT-120)", links, joints).expect("valid stage");
        let chain = Chain::new(robot, "goniometer").expect("goniometer link");
        let body = |name: &str, attach, origin: Pose, shape, occluder| CellBody {
            name: name.into(),
            attach,
            origin,
            shape,
            occluder,
        };
        let bodies = vec![
            body(
                "rotary_table",
                Attach::Link(1),
                Pose::translation(0.0, 0.0, -0.025),
                Shape::Cylinder {
                    radius: 0.10,
                    length: 0.05,
                },
                true,
            ),
            body(
                "goniometer_body",
                Attach::Link(2),
                Pose::translation(0.0, 0.0, 0.02),
                Shape::Box {
                    size: [0.12, 0.12, 0.04],
                },
                true,
            ),
            body(
                "mounting_post",
                Attach::Link(3),
                Pose::translation(0.0, 0.0, -0.02),
                Shape::Cylinder {
                    radius: 0.01,
                    length: 0.04,
                },
                true,
            ),
            // Not an occluder: both optical centres lie on its front face.
            body(
                "sensor_housing",
                Attach::World,
                Pose::translation(-0.0685, -0.61, 0.15),
                Shape::Box {
                    size: [0.23, 0.17, 0.09],
                },
                false,
            ),
        ];
        let fixed = look_at(
            Point3::new(0.0, -0.525, 0.15),
            Point3::new(0.0, 0.0, 0.15),
            Vector3::z(),
        )
        .expect("sensor");
        Cell {
            name: "default".into(),
            source: "built-in default stage".into(),
            setup: Setup::MovingObject,
            chain,
            base_in_world: Pose::identity(),
            mount: Pose::identity(),
            fixed,
            bodies,
            non_occluding_links: Vec::new(),
            allowed: vec![
                ("object".into(), "mounting_post".into()),
                ("mounting_post".into(), "goniometer_body".into()),
            ],
            clearance: 0.001,
            settle_time: 0.5,
            exposure_time: DEFAULT_EXPOSURE_TIME,
            home: vec![0.0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::assert_pose;

    #[test]
    fn default_stage_fk_by_hand() {
        let cell = Cell::default_stage();
        let chain = &cell.chain;
        assert_eq!(
            chain.joint_names(),
            ["linear_y", "rotary_yaw", "goniometer_pitch"]
        );
        // q = 0: the goniometer frame sits 0.10 m up the rotary axis.
        assert_pose(
            &chain.tip_pose(&[0.0, 0.0, 0.0]),
            &Pose::translation(0.0, 0.0, 0.10),
            1e-15,
        );
        // Linear 0.05 m: everything moves along +y.
        assert_pose(
            &chain.tip_pose(&[0.05, 0.0, 0.0]),
            &Pose::translation(0.0, 0.05, 0.10),
            1e-15,
        );
        // Yaw 90°: the pitch axis (x) turns to +y; the frame's x → y, y → −x.
        let h = chain.tip_pose(&[0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        let expect = nalgebra::Matrix4::new(
            0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
        // Pitch 30° about x at (0, 0, 0.1) with linear 0.02: y → (0, c, s), z → (0, −s, c).
        let (s, c) = (0.5, 3f64.sqrt() / 2.0);
        let h = chain.tip_pose(&[0.02, 0.0, 30f64.to_radians()]);
        let expect = nalgebra::Matrix4::new(
            1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.02, 0.0, s, c, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
        // Yaw 90° then pitch 30°: pitch axis is world +y; z → (s, 0, c) ... x = (0,1,0),
        // y = Rz(90)·(0, c, s) = (−c, 0, s), z = Rz(90)·(0, −s, c) = (s, 0, c).
        let h = chain.tip_pose(&[0.0, std::f64::consts::FRAC_PI_2, 30f64.to_radians()]);
        let expect = nalgebra::Matrix4::new(
            0.0, -c, s, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, s, c, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
    }
}
