//! `csv`: one row per point of the timeline — time, the pose's step (empty for home and
//! via-points), what the point is, the joint values (revolute in degrees, prismatic in
//! metres; the column names say which) and the camera pose in the part's frame `H_O_C`
//! (position in metres, quaternion `w x y z`).

use std::fmt::Write;

use super::joint_trajectory::distinct_points;
use super::plan_file::PlanFile;
use super::timeline::PointKind;
use super::{CameraPoses, ExportError};
use crate::geometry::quaternion_wxyz;
use crate::kinematics::JointType;

pub fn write(plan: &PlanFile, cameras: &CameraPoses) -> Result<String, ExportError> {
    let kinds: Vec<JointType> = cameras
        .cell
        .chain
        .active
        .iter()
        .map(|&j| cameras.cell.chain.robot.joints[j].kind)
        .collect();
    let mut s = String::new();
    let mut header = vec!["time_s".to_string(), "step".into(), "point".into()];
    for (n, k) in plan.inputs.cell.joints.iter().zip(&kinds) {
        header.push(format!(
            "{n}_{}",
            if *k == JointType::Revolute { "deg" } else { "m" }
        ));
    }
    for c in [
        "camera_x_m",
        "camera_y_m",
        "camera_z_m",
        "camera_qw",
        "camera_qx",
        "camera_qy",
        "camera_qz",
    ] {
        header.push(c.into());
    }
    if header.iter().any(|h| h.contains(',') || h.contains('"')) {
        return Err(ExportError::Unsupported(
            "csv: a joint name holds a comma or a quote".into(),
        ));
    }
    let _ = writeln!(s, "{}", header.join(","));
    for p in distinct_points(plan) {
        let (step, what) = match p.kind {
            PointKind::Home => (String::new(), "home"),
            PointKind::Via => (String::new(), "via"),
            PointKind::Arrive(k) => (k.to_string(), "arrive"),
            PointKind::Depart(k) => (k.to_string(), "depart"),
        };
        let mut row = vec![format!("{}", p.time), step, what.to_string()];
        for (v, k) in p.q.iter().zip(&kinds) {
            row.push(format!(
                "{}",
                if *k == JointType::Revolute {
                    v.to_degrees()
                } else {
                    *v
                }
            ));
        }
        let cam = cameras.camera_in_object(&p.q);
        let t = cam.translation.vector;
        row.extend(
            [t.x, t.y, t.z]
                .iter()
                .chain(&quaternion_wxyz(&cam))
                .map(|v| format!("{v}")),
        );
        let _ = writeln!(s, "{}", row.join(","));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_plans::two_pose_plan;

    #[test]
    fn parses_back_to_the_same_joints_and_times() {
        let (plan, cell) = two_pose_plan();
        let text = write(&plan, &CameraPoses::new(&plan, &cell).unwrap()).unwrap();
        let mut reader = ::csv::Reader::from_reader(text.as_bytes());
        let header = reader.headers().unwrap().clone();
        assert_eq!(&header[3], "shoulder_pan_joint_deg");
        let expected = distinct_points(&plan);
        let rows: Vec<::csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), expected.len());
        for (r, e) in rows.iter().zip(&expected) {
            let time: f64 = r[0].parse().unwrap();
            assert!((time - e.time).abs() <= 1e-9);
            for (l, q) in e.q.iter().enumerate() {
                let deg: f64 = r[3 + l].parse().unwrap();
                assert!((deg.to_radians() - q).abs() <= 1e-9);
            }
            let step = &r[1];
            match e.kind {
                PointKind::Arrive(k) | PointKind::Depart(k) => assert_eq!(step, k.to_string()),
                _ => assert_eq!(step, ""),
            }
        }
        // The camera pose of a pose's row is the plan's own camera pose at that pose.
        let arrive = rows.iter().position(|r| &r[2] == "arrive").unwrap();
        let cam = CameraPoses::new(&plan, &cell)
            .unwrap()
            .camera_in_object(&expected[arrive].q);
        let x: f64 = rows[arrive][9].parse().unwrap();
        assert!((x - cam.translation.vector.x).abs() < 1e-12);
    }
}
