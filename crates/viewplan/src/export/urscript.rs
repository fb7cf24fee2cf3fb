//! `urscript`: a UR program. One `movej` per via-point and pose, joint values in radians,
//! with the acceleration `a` and speed `v` of the leading joint of the synchronised
//! trapezoid (design §8b) — UR's `movej` moves all joints along the same straight
//! joint-space line with that leading-axis profile, so the program takes the planned path
//! in the planned time. Blend radius 0: the robot stops at every point, as planned. At each
//! pose it waits the settle time and runs the capture statement, or sleeps the whole dwell.
//! The definition is followed by its call (a bare `def` does nothing on a controller).

use std::fmt::Write;

use super::plan_file::PlanFile;
use super::timeline::{timeline, PointKind};
use super::ExportOptions;
use crate::motion::Trapezoid;

/// The program's function.
pub const FUNCTION: &str = "viewplan_inspection";

fn list(q: &[f64]) -> String {
    q.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", ")
}

pub fn write(plan: &PlanFile, options: &ExportOptions) -> String {
    let c = &plan.inputs.cell;
    let n = plan.poses.len();
    let mut s = String::new();
    let _ = writeln!(s, "def {FUNCTION}():");
    let _ = writeln!(
        s,
        "  # viewplan: {n} poses of {}, cell `{}`",
        plan.path.display(),
        c.name
    );
    let _ = writeln!(
        s,
        "  # joints [{}] in radians; a, v of the leading joint",
        c.joints.join(", ")
    );
    let points = timeline(plan);
    let mut prev = points[0].q.clone();
    let _ = writeln!(s, "  # start at home");
    let _ = writeln!(s, "  movej([{}], a={:.6}, v={:.6}, r=0)", list(&prev), 0.5, 0.25);
    for p in &points[1..] {
        match p.kind {
            PointKind::Depart(_) => continue,
            PointKind::Arrive(k) => {
                let _ = writeln!(s, "  # step {k} of {n}");
            }
            PointKind::Home => {
                let _ = writeln!(s, "  # back home");
            }
            PointKind::Via => {}
        }
        let lead = prev
            .iter()
            .zip(&p.q)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, f64::max);
        if lead > 0.0 {
            let t = Trapezoid::between(&prev, &p.q, &c.velocities, &c.accelerations);
            let _ = writeln!(
                s,
                "  movej([{}], a={:.6}, v={:.6}, r=0)",
                list(&p.q),
                t.accel * lead,
                t.peak_rate * lead
            );
        }
        if let PointKind::Arrive(k) = p.kind {
            let dwell = plan.poses[k - 1].dwell;
            match &options.capture {
                Some(call) => {
                    let _ = writeln!(s, "  sleep({:.6})", c.settle_time.min(dwell));
                    let _ = writeln!(s, "  {call}");
                }
                None => {
                    let _ = writeln!(s, "  sleep({dwell:.6})");
                }
            }
        }
        prev = p.q.clone();
    }
    let _ = writeln!(s, "end\n\n{FUNCTION}()");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_plans::{check_program_structure, two_pose_plan};

    #[test]
    fn two_pose_program_matches_the_hand_written_one() {
        let (mut plan, _) = two_pose_plan();
        plan.path = "two_pose/plan.json".into();
        let got = write(&plan, &ExportOptions::default());
        assert_eq!(got, include_str!("testdata/two_pose.script"));
        check_program_structure(&got, &plan, "def ", "end", 1.0);
        assert!(got.trim_end().ends_with("viewplan_inspection()"));
        let with_capture = write(
            &plan,
            &ExportOptions {
                capture: Some("zivid_capture()".into()),
            },
        );
        assert_eq!(with_capture.matches("zivid_capture()").count(), 2);
        assert!(!with_capture.contains("sleep(0.700000)"));
    }
}
