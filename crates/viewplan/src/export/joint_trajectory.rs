//! `joint-trajectory`: a ROS 2 `trajectory_msgs/msg/JointTrajectory` in YAML — the
//! `trajectory` of a `control_msgs/action/FollowJointTrajectory` goal. One point per
//! via-point, and two per pose (arrival, and departure after the dwell, so the controller
//! holds the robot still while the sensor captures); the robot is at rest at every point,
//! so all velocities are zero.

use std::fmt::Write;

use super::plan_file::PlanFile;
use super::timeline::{timeline, TimedPoint};

/// A float YAML 1.1 and 1.2 readers both take as a float: shortest round-trip digits, never
/// an exponent, always a decimal point.
pub(crate) fn yaml_float(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') {
        s
    } else {
        s + ".0"
    }
}

/// `time_from_start` as `(sec, nanosec)`, rounded to the nanosecond.
pub fn duration_parts(t: f64) -> (u64, u32) {
    let total = (t * 1e9).round() as u64;
    (total / 1_000_000_000, (total % 1_000_000_000) as u32)
}

/// The points the trajectory lists: every timeline point but those that repeat the previous
/// one at the same time (a zero-length move), since controllers want strictly increasing
/// times.
pub fn distinct_points(plan: &PlanFile) -> Vec<TimedPoint> {
    let mut out: Vec<TimedPoint> = Vec::new();
    for p in timeline(plan) {
        if out.last().is_some_and(|l| l.time == p.time && l.q == p.q) {
            continue;
        }
        out.push(p);
    }
    out
}

pub fn write(plan: &PlanFile) -> String {
    let c = &plan.inputs.cell;
    let list = |v: &[f64]| v.iter().map(|x| yaml_float(*x)).collect::<Vec<_>>().join(", ");
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# trajectory_msgs/msg/JointTrajectory written by viewplan from {}",
        plan.path.display()
    );
    let _ = writeln!(
        s,
        "# cell `{}`, {} poses; positions in radians (revolute) and metres (prismatic).",
        c.name,
        plan.poses.len()
    );
    let _ = writeln!(s, "header:\n  frame_id: \"\"");
    let names: Vec<String> = c.joints.iter().map(|n| format!("\"{n}\"")).collect();
    let _ = writeln!(s, "joint_names: [{}]", names.join(", "));
    let _ = writeln!(s, "points:");
    let zeros = vec![0.0; c.joints.len()];
    for p in distinct_points(plan) {
        let (sec, nanosec) = duration_parts(p.time);
        let _ = writeln!(s, "  - positions: [{}]", list(&p.q));
        let _ = writeln!(s, "    velocities: [{}]", list(&zeros));
        let _ = writeln!(s, "    time_from_start: {{sec: {sec}, nanosec: {nanosec}}}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_plans::two_pose_plan;
    use serde::Deserialize;

    #[derive(Deserialize)]
    struct Time {
        sec: u64,
        nanosec: u32,
    }
    #[derive(Deserialize)]
    struct Point {
        positions: Vec<f64>,
        velocities: Vec<f64>,
        time_from_start: Time,
    }
    #[derive(Deserialize)]
    struct Trajectory {
        joint_names: Vec<String>,
        points: Vec<Point>,
    }

    #[test]
    fn parses_back_to_the_same_joints_and_times() {
        let (plan, _) = two_pose_plan();
        let yaml = write(&plan);
        let t: Trajectory = serde_yaml::from_str(&yaml).unwrap();
        assert_eq!(t.joint_names, plan.inputs.cell.joints);
        let expected = distinct_points(&plan);
        // home, 2 × (arrive, depart) with a via-point before the second pose, home.
        assert_eq!(t.points.len(), 7);
        assert_eq!(t.points.len(), expected.len());
        for (p, e) in t.points.iter().zip(&expected) {
            let time = p.time_from_start.sec as f64 + 1e-9 * p.time_from_start.nanosec as f64;
            assert!((time - e.time).abs() <= 1e-9, "{time} vs {}", e.time);
            for (a, b) in p.positions.iter().zip(&e.q) {
                assert!((a - b).abs() <= 1e-9);
            }
            assert!(p.velocities.iter().all(|v| *v == 0.0));
        }
        // Times strictly increase.
        assert!(expected.windows(2).all(|w| w[1].time > w[0].time));
    }

    #[test]
    fn floats_always_read_as_floats() {
        assert_eq!(yaml_float(0.0), "0.0");
        assert_eq!(yaml_float(-2.0), "-2.0");
        assert_eq!(yaml_float(1e-7), "0.0000001");
        assert_eq!(duration_parts(2.9999999999), (3, 0));
        assert_eq!(duration_parts(1.25), (1, 250_000_000));
    }
}
