//! The planner's view of a robot (design §5): the actuated joints from the root to the tip
//! link that carries the object or the sensor, in root-to-tip order — the variables `q` —
//! with their limits and speeds, and `h(q)`, the tip's pose (eqs. 1–3).

use super::joint::JointType;
use super::robot::{Robot, RobotProblem};
use crate::geometry::Pose;
use crate::limit_box;

/// The planner's view of a robot: the actuated joints from the root to one tip link.
#[derive(Clone, Debug)]
pub struct Chain {
    pub robot: Robot,
    pub tip: usize,
    /// Indices into `robot.joints` of the actuated joints on the root→tip path.
    pub active: Vec<usize>,
    path: Vec<usize>,
}

impl Chain {
    /// The chain to the link named `tip`.
    pub fn new(robot: Robot, tip: &str) -> Result<Chain, RobotProblem> {
        let t = robot.link_index(tip).ok_or_else(|| RobotProblem::UnknownLink {
            tip: tip.to_string(),
            robot: robot.name.clone(),
        })?;
        let path = robot.path_to(t);
        let active: Vec<usize> = path
            .iter()
            .copied()
            .filter(|&j| robot.joints[j].kind != JointType::Fixed)
            .collect();
        Ok(Chain {
            robot,
            tip: t,
            active,
            path,
        })
    }

    /// Number of variables.
    pub fn dof(&self) -> usize {
        self.active.len()
    }

    pub fn joint_names(&self) -> Vec<String> {
        self.active
            .iter()
            .map(|&j| self.robot.joints[j].name.clone())
            .collect()
    }

    /// `[q_lo, q_hi]` per variable.
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.active.iter().map(|&j| self.robot.joints[j].limits).collect()
    }

    pub fn velocities(&self) -> Vec<f64> {
        self.active
            .iter()
            .map(|&j| self.robot.joints[j].velocity)
            .collect()
    }

    /// Maximum accelerations, m/s² or rad/s².
    pub fn accelerations(&self) -> Vec<f64> {
        self.active
            .iter()
            .map(|&j| self.robot.joints[j].acceleration)
            .collect()
    }

    /// True when every value lies inside its limits (to 1e-9).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        limit_box::contains(&self.limits(), q, 1e-9)
    }

    /// The box projection `clamp(q, q_lo, q_hi)`.
    pub fn clamp(&self, q: &[f64]) -> Vec<f64> {
        limit_box::clamp_into(&self.limits(), q)
    }

    /// The configuration with the same link poses as `q` nearest to `reference`: each
    /// revolute value shifted by whole turns (`h(q)` is 2π-periodic in it) as close to the
    /// reference's as the limits allow. IK on an arm with ±2π joints lands on any of these
    /// equivalents; the nearest one makes the moves of a tour short, not whole turns.
    pub fn nearest_equivalent(&self, q: &[f64], reference: &[f64]) -> Vec<f64> {
        let turn = 2.0 * std::f64::consts::PI;
        self.active
            .iter()
            .zip(q.iter().zip(reference))
            .map(|(&j, (&v, &r))| {
                let joint = &self.robot.joints[j];
                if joint.kind != JointType::Revolute {
                    return v;
                }
                let [lo, hi] = joint.limits;
                let k = ((r - v) / turn).round();
                // The nearest shift, or the next one towards the original if that leaves the
                // limits; the original value when no shift fits.
                [k, k - k.signum(), 0.0]
                    .into_iter()
                    .map(|k| v + k * turn)
                    .find(|x| *x >= lo - 1e-9 && *x <= hi + 1e-9 && (x - r).abs() < (v - r).abs() - 1e-12)
                    .unwrap_or(v)
            })
            .collect()
    }

    /// A value for every robot joint: `q` on the active joints, zero elsewhere.
    pub fn full_values(&self, q: &[f64]) -> Vec<f64> {
        let mut all = vec![0.0; self.robot.joints.len()];
        for (k, &j) in self.active.iter().enumerate() {
            all[j] = q[k];
        }
        all
    }

    /// `h(q)`: the tip link in the robot's root frame (eqs. 1–3).
    pub fn tip_pose(&self, q: &[f64]) -> Pose {
        let mut k = 0;
        let mut h = Pose::identity();
        for &j in &self.path {
            let joint = &self.robot.joints[j];
            let v = if joint.kind == JointType::Fixed {
                0.0
            } else {
                k += 1;
                q[k - 1]
            };
            h *= joint.transform(v);
        }
        h
    }

    /// Every link frame in the root frame.
    pub fn link_poses(&self, q: &[f64]) -> Vec<Pose> {
        self.robot.link_poses(&self.full_values(q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::shared_path;
    use nalgebra::Vector3;

    #[test]
    #[ignore = "reads ../shared/robots: run with `cargo test -- --ignored` beside ../shared"]
    fn ur5_tool0_at_zero_matches_reference() {
        let p = shared_path("robots/ur5/ur5.urdf");
        let robot = Robot::from_urdf_file(&p).unwrap();
        let chain = Chain::new(robot, "tool0").unwrap();
        assert_eq!(chain.dof(), 6);
        let h = chain.tip_pose(&[0.0; 6]);
        let t = h.translation.vector;
        assert!((t - Vector3::new(0.817, 0.191, -0.006)).norm() < 1e-3, "{t:?}");
        // The base → tool0 chain of link poses agrees with the tip pose.
        let all = chain.link_poses(&[0.1, -0.5, 0.7, 0.2, 0.3, -0.4]);
        let tip = chain.tip_pose(&[0.1, -0.5, 0.7, 0.2, 0.3, -0.4]);
        assert!(
            (all[chain.tip].to_homogeneous() - tip.to_homogeneous())
                .abs()
                .max()
                < 1e-12
        );
    }

    #[test]
    #[ignore = "reads ../shared/robots: run with `cargo test -- --ignored` beside ../shared"]
    fn nearest_equivalent_keeps_the_pose_and_shortens_the_move() {
        let robot = Robot::from_urdf_file(&shared_path("robots/ur5/ur5.urdf")).unwrap();
        let chain = Chain::new(robot, "tool0").unwrap();
        let home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
        let q = [-4.42, 5.69, 2.09, -1.03, 4.28, -3.56];
        let e = chain.nearest_equivalent(&q, &home);
        let turn = 2.0 * std::f64::consts::PI;
        // By hand: −4.42 + 2π, 5.69 − 2π, 2.09 stays, −1.03 stays, 4.28 − 2π, −3.56 + 2π.
        let want = [-4.42 + turn, 5.69 - turn, 2.09, -1.03, 4.28 - turn, -3.56 + turn];
        for (a, b) in e.iter().zip(&want) {
            assert!((a - b).abs() < 1e-12, "{e:?}");
        }
        let (h1, h2) = (chain.tip_pose(&q), chain.tip_pose(&e));
        assert!((h1.to_homogeneous() - h2.to_homogeneous()).abs().max() < 1e-12);
        assert!(chain.within_limits(&e));
    }

    #[test]
    #[ignore = "reads ../shared/robots: run with `cargo test -- --ignored` beside ../shared"]
    fn xbc_stage_from_urdf() {
        let p = shared_path("robots/synthetic_stage/xbc_stage.urdf");
        let robot = Robot::from_urdf_file(&p).unwrap();
        let chain = Chain::new(robot, "part_mount").unwrap();
        assert_eq!(chain.joint_names(), ["x_axis", "tilt_b", "rot_c"]);
        // part_mount is 0.40 m above the floor at q = 0, on the tilt axis: tilting moves
        // nothing, the linear axis moves it along x.
        let h = chain.tip_pose(&[0.0, 0.0, 0.0]);
        assert!((h.translation.vector - Vector3::new(0.0, 0.0, 0.4)).norm() < 1e-12);
        let h = chain.tip_pose(&[0.2, 0.5, 1.0]);
        assert!((h.translation.vector - Vector3::new(0.2, 0.0, 0.4)).norm() < 1e-12);
        // Tilt b about y then c about the tilted z: the mount's z axis is (sin b, 0, cos b).
        let z = h.rotation * Vector3::z();
        assert!((z - Vector3::new(0.5f64.sin(), 0.0, 0.5f64.cos())).norm() < 1e-12);
        // The file states ±0.785398 rad (±45°).
        let [lo, hi] = chain.limits()[1];
        assert!((lo + 45f64.to_radians()).abs() < 1e-6 && (hi - 45f64.to_radians()).abs() < 1e-6);
    }
}
