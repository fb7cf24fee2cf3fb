//! End-to-end checks of the `viewplan` binary: a plan's coverage can be re-checked from
//! plan.json alone, a failed run leaves no plan behind, bad input gets a clear error.

mod common;

use std::path::Path;
use std::process::Command;

use viewplan::geometry::{pose_from_rows, RowMajor4};
use viewplan::mesh::MeshOptions;
use viewplan::sensor::Sensor;
use viewplan::shape::PlacedShape;
use viewplan::surface::{MeshInput, Surface};
use viewplan::visibility::{InspectableSet, Occluder, OccluderShape, Visibility};

use common::{small_plan, viewplan};

#[test]
fn plan_coverage_rechecks_from_the_plan_file_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = small_plan(dir.path(), "hirth", "3");
    for f in ["plan.json", "coverage.ply", "coverage.glb", "report.html"] {
        assert!(out.join(f).exists(), "{f} written");
    }
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    // Rebuild the part and the visibility predicate from the recorded inputs.
    let surface = Surface::load(&MeshInput::Example("hirth".into()), &MeshOptions::default()).unwrap();
    assert_eq!(doc["inputs"]["mesh"]["sha256"], surface.source.sha256);
    let sensor = Sensor::default();
    let vis = Visibility::new(&surface, &sensor);
    let set = InspectableSet::of(&surface);
    let limits: Vec<[f64; 2]> = serde_json::from_value(doc["inputs"]["cell"]["limits"].clone()).unwrap();
    let names: Vec<String> = serde_json::from_value(doc["inputs"]["cell"]["joints"].clone()).unwrap();
    let mut seen = viewplan::bitset::BitSet::new(surface.face_count());
    let poses = doc["poses"].as_array().unwrap();
    assert_eq!(poses.len() as u64, doc["totals"]["ofips"].as_u64().unwrap());
    for p in poses {
        let rows: RowMajor4 = serde_json::from_value(p["camera_in_object"].clone()).unwrap();
        let pose = pose_from_rows(&rows).unwrap();
        let occluders: Vec<Occluder> = p["occluders"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| {
                let placed: PlacedShape = serde_json::from_value(o.clone()).unwrap();
                let shape = OccluderShape::of(&placed.shape, None).unwrap();
                Occluder::new(std::sync::Arc::new(shape), placed.pose().unwrap())
            })
            .collect();
        let col = vis.column(&pose, &occluders);
        assert_eq!(
            col.count_and(&set.mask) as u64,
            p["faces_covered"].as_u64().unwrap()
        );
        seen.union_with(&col);
        // Every joint value lies inside its limits.
        for (k, name) in names.iter().enumerate() {
            let v = p["joints"][name].as_f64().unwrap();
            assert!(
                v >= limits[k][0] - 1e-9 && v <= limits[k][1] + 1e-9,
                "{name} = {v} outside {:?}",
                limits[k]
            );
        }
    }
    let cov = set.coverage(&seen);
    let recorded = &doc["totals"]["coverage"];
    assert_eq!(cov.faces as u64, recorded["faces"].as_u64().unwrap());
    assert!((cov.count - recorded["count"].as_f64().unwrap()).abs() < 1e-12);
    assert!((cov.area - recorded["area"].as_f64().unwrap()).abs() < 1e-12);
    // The ILP's status, bound and gap are reported.
    let ilp = &doc["totals"]["ilp"];
    assert_eq!(ilp["status"], "optimal");
    assert!(ilp["lp_bound"].as_f64().unwrap() <= poses.len() as f64 + 1e-9);
}

#[test]
fn same_seed_same_plan() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_plan(&dir.path().join("a"), "parallelepiped", "5");
    let b = small_plan(&dir.path().join("b"), "parallelepiped", "5");
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(p.join("plan.json")).unwrap()).unwrap()
    };
    let (da, db) = (read(&a), read(&b));
    assert_eq!(da["poses"], db["poses"]);
    assert_eq!(da["totals"]["coverage"], db["totals"]["coverage"]);
}

#[test]
fn a_run_that_fails_half_way_leaves_no_plan() {
    let dir = tempfile::tempdir().unwrap();
    // The cell file parses, but its fixture mesh is a truncated STL: found only when the
    // collision model is built, after the part has been loaded.
    let mut stl = vec![0u8; 90];
    stl[80] = 5; // announces 5 triangles (334 bytes) but holds 90
    std::fs::write(dir.path().join("fixture.stl"), stl).unwrap();
    let cell = dir.path().join("cell.toml");
    std::fs::write(&cell, "[[body]]\nname = \"fixture\"\nmesh = \"fixture.stl\"\n").unwrap();
    let out = dir.path().join("plan-out");
    let failing_plan = [
        "plan",
        "--example",
        "gear",
        "--cell",
        cell.to_str().unwrap(),
        "--ipcs",
        "8",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = viewplan(&failing_plan);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("fixture.stl") && err.contains("truncated"), "{err}");
    assert!(!out.join("plan.json").exists());
    assert!(!out.exists());
    // An earlier plan in the same folder survives a failed run untouched.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("plan.json"), b"{\"earlier\": true}").unwrap();
    let o = viewplan(&failing_plan);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read(out.join("plan.json")).unwrap(),
        b"{\"earlier\": true}"
    );
}

#[test]
fn bad_input_is_a_clear_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let o = viewplan(&["coverage", bad.to_str().unwrap(), "--sphere", "4"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.obj") && err.contains("vertex 3"), "{err}");
    assert!(!err.contains("panicked"));
    let o = viewplan(&["coverage", "--example", "teapot", "--sphere", "4"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("built-in examples are"));
    let sensor = dir.path().join("s.toml");
    std::fs::write(&sensor, "[camera]\nfov = [30, 20]\n").unwrap();
    let o = viewplan(&[
        "coverage",
        "--example",
        "gear",
        "--sphere",
        "4",
        "--sensor",
        sensor.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("fov") && err.contains("line 2"),
        "{err}"
    );
    let o = viewplan(&["cell", "check", "/nonexistent/cell.toml"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("cannot read the cell file"));
}

/// Each bad value of a file or flag: an error naming the file or flag, the value as the user
/// wrote it and the allowed range; exit status 1; no plan written.
#[test]
fn bad_values_name_the_file_or_flag_the_value_and_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let sensor_dof = file("dof.toml", b"[depth_of_field]\nnear = 0.8\nfar = 0.5\n");
    let sensor_fov = file("fov.toml", b"[camera]\nfov_deg = [180, 30]\n");
    let sensor_far = file("far.toml", b"[depth_of_field]\nnear = 0.8\nfar = 1.2\n");
    let cell_deg = file(
        "deg.toml",
        b"[joints.goniometer_pitch]\nlower_deg = 50\nupper_deg = -50\n",
    );
    let cell_speed = file("speed.toml", b"[joints.rotary_yaw]\nvelocity_deg = -30\n");
    let far_stl = {
        let raw = viewplan::mesh::RawMesh {
            vertices: vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 3e17]],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        file("far.stl", &viewplan::mesh::write::to_binary_stl(&raw))
    };
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--example", "gear", "--standoff", "5"],
            vec!["--standoff", "5 m", "[0.35, 0.7] m"],
        ),
        (
            vec!["--example", "gear", "--sensor", &sensor_dof],
            vec!["dof.toml", "near = 0.8", "far = 0.5", "0 < near < far"],
        ),
        (
            vec!["--example", "gear", "--sensor", &sensor_fov],
            vec!["fov.toml", "camera.fov_deg", "[180, 30]", "between 0 and 180"],
        ),
        // The standoff is checked against the sensor given, not the default one.
        (
            vec!["--example", "gear", "--sensor", &sensor_far, "--standoff", "0.5"],
            vec!["--standoff", "0.5 m", "[0.8, 1.2] m"],
        ),
        (
            vec!["--example", "gear", "--cell", &cell_deg],
            vec!["deg.toml", "joints.goniometer_pitch", "50°", "-50°"],
        ),
        (
            vec!["--example", "gear", "--cell", &cell_speed],
            vec!["speed.toml", "velocity_deg", "-30"],
        ),
        (
            vec![&far_stl],
            vec!["far.stl", "face 0", "z = 3.000e17 mm", "±100 m"],
        ),
        (
            vec!["--example", "gear", "--seed", "18446744073709551616"],
            vec!["--seed", "18446744073709551616", "0 to 18446744073709551615"],
        ),
        (
            vec!["--example", "gear", "--ipcs", "0"],
            vec!["--ipcs", "at least 1, got 0"],
        ),
        (
            vec!["--example", "gear", "--method", "bo", "--bo-refit-every", "0"],
            vec!["--bo-refit-every", "at least 1", "got 0"],
        ),
    ];
    for (args, expected) in cases {
        let out = dir.path().join("plan");
        let mut all = vec!["plan"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let o = viewplan(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_ne!(o.status.code(), Some(0), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for e in expected {
            assert!(err.contains(e), "{args:?}: `{e}` missing from: {err}");
        }
        assert!(!out.exists(), "{args:?} wrote a plan");
    }
    // The poses file of `coverage`: a matrix that is not rigid.
    let poses = file(
        "poses.json",
        b"[[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.5], [0, 0, 0, 1]]]",
    );
    let o = viewplan(&["coverage", "--example", "gear", "--poses", &poses]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("poses.json") && err.contains("det R = 2"),
        "{err}"
    );
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::io::Read;
    // `viewplan coverage … | true`: the reader is gone before the first line is printed.
    let mut child = Command::new(env!("CARGO_BIN_EXE_viewplan"))
        .args(["coverage", "--example", "bracket", "--sphere", "20"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn coverage_writes_json_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cov.json");
    let o = viewplan(&[
        "coverage",
        "--example",
        "bracket",
        "--sphere",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(doc["poses"].as_array().unwrap().len(), 20);
    assert_eq!(
        doc["face_hits"].as_array().unwrap().len() as u64,
        doc["mesh"]["faces"].as_u64().unwrap()
    );
    // Feeding the written poses back gives the same coverage.
    let again = viewplan(&[
        "coverage",
        "--example",
        "bracket",
        "--poses",
        out.to_str().unwrap(),
    ]);
    let first = String::from_utf8_lossy(&o.stdout);
    let second = String::from_utf8_lossy(&again.stdout);
    let line = |s: &str| {
        s.lines()
            .find(|l| l.starts_with("coverage by count"))
            .map(str::to_string)
    };
    assert_eq!(line(&first), line(&second));
}

/// `sensor show NAME --toml` is a sensor file that plans exactly as the preset (and the
/// preset named as the default does): the same poses, joint values bit for bit.
#[test]
fn a_presets_toml_plans_as_the_preset() {
    let dir = tempfile::tempdir().unwrap();
    let o = viewplan(&["sensor", "show", "zivid-one-plus-s", "--toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = dir.path().join("zivid.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let plan = |sensor: Option<&str>| {
        let out = dir.path().join(format!(
            "plan-{}",
            sensor.map_or("default", |s| if s.ends_with(".toml") { "file" } else { "name" })
        ));
        let mut args = vec![
            "plan",
            "--example",
            "hirth",
            "--method",
            "bc",
            "--no-reachable",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(s) = sensor {
            args.extend(["--sensor", s]);
        }
        let o = viewplan(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
        (json["poses"].clone(), json["inputs"]["sensor"].clone())
    };
    let by_file = plan(Some(file.to_str().unwrap()));
    assert!(by_file.0.as_array().is_some_and(|p| !p.is_empty()));
    assert_eq!(by_file, plan(Some("zivid-one-plus-s")));
    assert_eq!(by_file, plan(None));
    let o = viewplan(&[
        "coverage",
        "--example",
        "gear",
        "--sphere",
        "2",
        "--sensor",
        "zivid-2-plus",
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("no built-in sensor of that name") && e.contains("zivid-one-plus-s"),
        "{e}"
    );
}
