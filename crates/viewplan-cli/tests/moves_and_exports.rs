//! End-to-end checks of a plan's moves and exports: every sample of every move is free at the
//! plan's resolution, rebuilt from plan.json and the part alone, and each export round-trips.

mod common;

use std::path::Path;

use viewplan::mesh::MeshOptions;
use viewplan::surface::{MeshInput, Surface};

use common::viewplan;

/// The built-in gear's plan as the README makes it: every sample of every move is free, at
/// the resolution the plan states, rebuilt from plan.json and the part alone; then each
/// export parses back to the plan's joint values and times, and bad exports fail cleanly.
#[test]
fn gear_plan_moves_are_collision_free_and_export_round_trips() {
    use viewplan::cell::{Cell, CellModel};
    use viewplan::export::{timeline, PlanFile};
    use viewplan::motion::MoveChecker;

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gear-plan");
    let o = viewplan(&["plan", "--example", "gear", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan_path = out.join("plan.json");
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&plan_path).unwrap()).unwrap();
    let surface = Surface::load(&MeshInput::Example("gear".into()), &MeshOptions::default()).unwrap();
    let model = CellModel::new(Cell::default_stage(), &surface).unwrap();
    let checker = MoveChecker::new(&model);
    assert_eq!(
        doc["totals"]["motion"]["resolution"].as_f64().unwrap(),
        checker.resolution
    );
    let plan = PlanFile::read(&plan_path).unwrap();
    assert!(plan.blocked_moves().is_empty());
    let points = timeline(&plan);
    let mut samples = 0;
    for w in points.windows(2) {
        for q in checker.samples(&w[0].q, &w[1].q) {
            assert_eq!(model.collision(&q), None, "move sample {q:?}");
            assert!(model.chain().within_limits(&q));
            samples += 1;
        }
    }
    assert!(samples > 1000, "{samples} samples");
    // The tour time is the sum of the moves' durations and the dwells.
    let moves = doc["moves"].as_array().unwrap();
    let total: f64 = moves.iter().map(|m| m["duration"].as_f64().unwrap()).sum::<f64>()
        + doc["poses"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["dwell"].as_f64().unwrap())
            .sum::<f64>();
    assert!((total - doc["totals"]["tour_time"].as_f64().unwrap()).abs() < 1e-9);
    assert!((points.last().unwrap().time - total).abs() < 1e-9);

    // CSV parses back: one row per distinct point, joints in degrees and metres.
    let csv_path = dir.path().join("gear.csv");
    let o = viewplan(&[
        "export",
        plan_path.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        csv_path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[3..6],
        ["linear_y_m", "rotary_yaw_deg", "goniometer_pitch_deg"]
    );
    assert_eq!(rows.len(), points.len());
    for (r, p) in rows.iter().zip(&points) {
        assert!((r[0].parse::<f64>().unwrap() - p.time).abs() <= 1e-9);
        assert!((r[3].parse::<f64>().unwrap() - p.q[0]).abs() <= 1e-9);
        assert!((r[4].parse::<f64>().unwrap().to_radians() - p.q[1]).abs() <= 1e-9);
        assert!((r[5].parse::<f64>().unwrap().to_radians() - p.q[2]).abs() <= 1e-9);
    }
    // The joint trajectory names the joints and has a point per row.
    let yaml_path = dir.path().join("gear.yaml");
    let o = viewplan(&[
        "export",
        plan_path.to_str().unwrap(),
        "--format",
        "joint-trajectory",
        "--out",
        yaml_path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let yaml = std::fs::read_to_string(&yaml_path).unwrap();
    assert!(yaml.contains("joint_names: [\"linear_y\", \"rotary_yaw\", \"goniometer_pitch\"]"));
    assert_eq!(yaml.matches("time_from_start").count(), points.len());

    // A 3-joint stage is no UR arm: a clear error, and no file.
    let script = dir.path().join("gear.script");
    let o = viewplan(&[
        "export",
        plan_path.to_str().unwrap(),
        "--format",
        "urscript",
        "--out",
        script.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("6-joint UR arm") && err.contains("3 joint"),
        "{err}"
    );
    assert!(!script.exists());
    // Another schema version: a clear error.
    let mut old = doc.clone();
    old["schema"] = "viewplan-plan/1".into();
    let old_path = dir.path().join("old.json");
    std::fs::write(&old_path, serde_json::to_vec(&old).unwrap()).unwrap();
    let o = viewplan(&[
        "export",
        old_path.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        csv_path.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("viewplan-plan/1") && err.contains("plan again"),
        "{err}"
    );
    // A plan whose cell file is gone: a clear error that says what to pass.
    let mut gone = doc.clone();
    gone["inputs"]["cell"]["source"] = "cells/moved_away.toml".into();
    let gone_path = dir.path().join("gone.json");
    std::fs::write(&gone_path, serde_json::to_vec(&gone).unwrap()).unwrap();
    let fresh = dir.path().join("fresh.csv");
    let o = viewplan(&[
        "export",
        gone_path.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        fresh.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("moved_away.toml") && err.contains("--cell"),
        "{err}"
    );
    assert!(!fresh.exists());
}

/// The Table I bracket planned with the sensor on a UR5 (`cells/ur5_moving_sensor.toml`):
/// every sample of every move, at the plan's resolution, is collision-free by the plain pose
/// check, and inside the limits; the URScript export is a program for it.
#[test]
#[ignore = "reads ../shared: run with `cargo test -- --ignored` beside ../shared"]
fn ur5_bracket_plan_moves_are_collision_free() {
    use viewplan::cell::{Cell, CellModel};
    use viewplan::export::{timeline, PlanFile};
    use viewplan::motion::MoveChecker;

    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mesh = root.join("../shared/meshes/parts/nist_ctc_03_asme1_rc.stl");
    let cell_file = root.join("cells/ur5_moving_sensor.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ur5-plan");
    let o = viewplan(&[
        "plan",
        mesh.to_str().unwrap(),
        "--units",
        "mm",
        "--scale",
        "0.4",
        "--ipcs",
        "100",
        "--cell",
        cell_file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = PlanFile::read(&out.join("plan.json")).unwrap();
    assert!(plan.blocked_moves().is_empty(), "{:?}", plan.blocked_moves());
    let surface = Surface::load(
        &MeshInput::File(mesh.clone()),
        &MeshOptions {
            scale: 0.4,
            ..Default::default()
        },
    )
    .unwrap();
    let model = CellModel::new(Cell::from_toml_file(&cell_file).unwrap(), &surface).unwrap();
    let checker = MoveChecker::new(&model);
    for w in timeline(&plan).windows(2) {
        for q in checker.samples(&w[0].q, &w[1].q) {
            assert_eq!(model.collision(&q), None, "move sample {q:?}");
            assert!(model.chain().within_limits(&q));
        }
    }
    let script = dir.path().join("inspect.script");
    let o = viewplan(&[
        "export",
        out.join("plan.json").to_str().unwrap(),
        "--format",
        "urscript",
        "--out",
        script.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(
        text.starts_with("def viewplan_inspection():") && text.trim_end().ends_with("viewplan_inspection()")
    );
    assert_eq!(text.matches("sleep(").count(), plan.poses.len());
}
