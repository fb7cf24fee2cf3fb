//! `rapid`: an ABB RAPID module. One `jointtarget` per via-point and pose (robot axes in
//! degrees, external axes unused: `9E9`), one `MoveAbsJ` to each with `\T` set to the
//! planned segment time and zone `fine` (the robot stops at every point, as planned), and a
//! `WaitTime` of the dwell at each pose. Run `main` of module `ViewplanInspection`.

use std::fmt::Write;

use super::plan_file::PlanFile;
use super::timeline::{timeline, PointKind};

/// The module's name.
pub const MODULE: &str = "ViewplanInspection";

fn target(q: &[f64]) -> String {
    let deg: Vec<String> = q.iter().map(|v| format!("{:.6}", v.to_degrees())).collect();
    format!("[[{}],[9E9,9E9,9E9,9E9,9E9,9E9]]", deg.join(","))
}

pub fn write(plan: &PlanFile) -> String {
    let c = &plan.inputs.cell;
    let n = plan.poses.len();
    let points = timeline(plan);
    let mut s = String::new();
    let _ = writeln!(s, "MODULE {MODULE}");
    let _ = writeln!(
        s,
        "  ! viewplan: {n} poses of {}, cell {}",
        plan.path.display(),
        c.name
    );
    let _ = writeln!(
        s,
        "  ! joints {} in degrees; times in seconds",
        c.joints.join(", ")
    );
    let mut names = Vec::new();
    let mut via = 0;
    for p in &points {
        let name = match p.kind {
            PointKind::Home => "vp_home".to_string(),
            PointKind::Via => {
                via += 1;
                format!("vp_via{via}")
            }
            PointKind::Arrive(k) => format!("vp_step{k}"),
            PointKind::Depart(_) => {
                names.push(None);
                continue;
            }
        };
        if !names.iter().flatten().any(|n| n == &name) {
            let _ = writeln!(s, "  CONST jointtarget {name} := {};", target(&p.q));
        }
        names.push(Some(name));
    }
    let _ = writeln!(s, "\n  PROC main()");
    let _ = writeln!(s, "    ! start at home at a moderate speed");
    let _ = writeln!(s, "    MoveAbsJ vp_home\\NoEOffs, v200, fine, tool0;");
    for (p, name) in points.iter().zip(&names).skip(1) {
        let Some(name) = name else { continue };
        match p.kind {
            PointKind::Arrive(k) => {
                let _ = writeln!(s, "    ! step {k} of {n}");
            }
            PointKind::Home => {
                let _ = writeln!(s, "    ! back home");
            }
            _ => {}
        }
        if p.segment > 0.0 {
            let _ = writeln!(
                s,
                "    MoveAbsJ {name}\\NoEOffs, v1000\\T:={:.6}, fine, tool0;",
                p.segment
            );
        }
        if let PointKind::Arrive(k) = p.kind {
            let _ = writeln!(s, "    WaitTime {:.6};", plan.poses[k - 1].dwell);
        }
    }
    let _ = writeln!(s, "  ENDPROC\nENDMODULE");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_plans::{check_program_structure, two_pose_plan};

    #[test]
    fn two_pose_module_matches_the_hand_written_one() {
        let (mut plan, _) = two_pose_plan();
        plan.path = "two_pose/plan.json".into();
        let got = write(&plan);
        assert_eq!(got, include_str!("testdata/two_pose.mod"));
        check_program_structure(&got, &plan, "PROC ", "ENDPROC", 180.0 / std::f64::consts::PI);
        assert!(got.starts_with("MODULE ViewplanInspection\n"));
        assert_eq!(got.lines().filter(|l| l.trim() == "ENDMODULE").count(), 1);
    }
}
