//! `viewplan scan` and `viewplan align` end to end on a small plan of the parallelepiped:
//! noise-free scans at the commanded poses align to themselves, scans with positioning error
//! come back towards the truth, and bad folders get clear errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn viewplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_viewplan"))
        .args(args)
        .output()
        .expect("run viewplan")
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails(o: Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit 1: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn plan(dir: &Path) -> PathBuf {
    let out = dir.join("plan");
    ok(viewplan(&[
        "plan",
        "--example",
        "parallelepiped",
        "--ipcs",
        "6",
        "--method",
        "bc",
        "--no-reachable",
        "--out",
        out.to_str().unwrap(),
    ]));
    out.join("plan.json")
}

fn scan(plan: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "scan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--subsample",
        "4",
    ];
    args.extend_from_slice(extra);
    ok(viewplan(&args))
}

fn align(scans: &Path, plan: &Path, out: &Path) -> Output {
    align_with(scans, plan, out, &[])
}

fn align_with(scans: &Path, plan: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "align",
        scans.to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    viewplan(&args)
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn scans_without_error_align_to_themselves_and_with_error_towards_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let plan = plan(dir.path());
    let exact = dir.path().join("exact");
    scan(&plan, &exact, &[]);
    let scans = json(&exact.join("scans.json"));
    let entries = scans["scans"].as_array().unwrap();
    assert!(entries.len() >= 2);
    for e in entries {
        assert_eq!(e["q_commanded"], e["q_true"], "no positioning error");
        assert!(exact.join(e["file"].as_str().unwrap()).is_file());
    }
    let out = dir.path().join("exact-aligned");
    ok(align(&exact, &plan, &out));
    let report = json(&out.join("alignment.json"));
    for s in report["scans"].as_array().unwrap() {
        for k in 0..3 {
            assert!(
                s["correction_translation"][k].as_f64().unwrap().abs() < 1e-9,
                "{s}"
            );
            assert!(s["correction_rotation"][k].as_f64().unwrap().abs() < 1e-9, "{s}");
        }
        assert!(s["rms_after"].as_f64().unwrap() < 1e-9, "{s}");
    }
    assert!(out.join("merged.ply").is_file());
    // The report shows the merged cloud from four angles, before and after ICP.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        html.matches("<img").count(),
        8,
        "four views, each before and after"
    );
    assert!(html.contains("after ICP") && html.contains("forward kinematics alone"));

    let noisy = dir.path().join("noisy");
    scan(
        &plan,
        &noisy,
        &[
            "--joint-sigma",
            "0.5mm,0.2deg",
            "--depth-noise",
            "0.1mm@0.5m",
            "--seed",
            "3",
        ],
    );
    let out = dir.path().join("noisy-aligned");
    ok(align(&noisy, &plan, &out));
    let report = json(&out.join("alignment.json"));
    let mut fk = 0.0f64;
    let mut aligned = 0.0f64;
    for s in report["scans"].as_array().unwrap() {
        fk = fk.max(s["error_fk"]["translation_m"].as_f64().unwrap());
        aligned = aligned.max(s["error_aligned"]["translation_m"].as_f64().unwrap());
        // After ICP the residuals are the noise's: σ(0.5 m) = 0.1 mm, a little more farther.
        let rms = s["rms_after"].as_f64().unwrap();
        assert!(rms > 5e-5 && rms < 1.5e-4, "{s}");
        assert!(s["rms_before"].as_f64().unwrap() > rms, "{s}");
        // The joints are estimated as well as the scan's shape and noise allow: the error is
        // of the size the Cramér–Rao bound predicts (within 4 of its standard deviations).
        for what in ["translation_m", "rotation_deg"] {
            let error = s["error_aligned"][what].as_f64().unwrap();
            let bound = s["predicted_error"][what].as_f64().unwrap();
            assert!(bound > 0.0 && error < 4.0 * bound, "{what}: {s}");
        }
        assert_eq!(s["q_estimated"].as_array().unwrap().len(), 3, "{s}");
    }
    assert!(
        aligned < 0.25 * fk,
        "ICP brings the scans towards the truth: {aligned} vs {fk}"
    );
    let measured = report["coverage"]["measured"].as_f64().unwrap();
    let predicted = report["coverage"]["predicted"].as_f64().unwrap();
    assert!((measured - predicted).abs() < 0.03, "{measured} vs {predicted}");

    // A free rigid correction instead of the joints: also towards the truth, and no joints.
    let out = dir.path().join("rigid-aligned");
    ok(align_with(&noisy, &plan, &out, &["--correct", "rigid"]));
    let report = json(&out.join("alignment.json"));
    assert_eq!(report["options"]["correction"], "rigid");
    for s in report["scans"].as_array().unwrap() {
        assert!(s.get("q_estimated").is_none(), "{s}");
        let rms = s["rms_after"].as_f64().unwrap();
        assert!(rms > 5e-5 && rms < 1.5e-4, "{s}");
    }
}

#[test]
fn bad_scan_folders_and_options_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let plan = plan(dir.path());
    let scans = dir.path().join("scans");
    scan(&plan, &scans, &[]);
    let out = dir.path().join("aligned");

    // A scans.json naming a step the plan does not have.
    let mut file = json(&scans.join("scans.json"));
    let good = file.clone();
    file["scans"][0]["step"] = Value::from(99);
    std::fs::write(scans.join("scans.json"), serde_json::to_vec(&file).unwrap()).unwrap();
    let e = fails(align(&scans, &plan, &out));
    assert!(e.contains("step 99") && e.contains("does not have"), "{e}");
    // Joint values far from the plan's.
    let mut file = good.clone();
    file["scans"][0]["q_commanded"][1] = Value::from(2.5);
    std::fs::write(scans.join("scans.json"), serde_json::to_vec(&file).unwrap()).unwrap();
    let e = fails(align(&scans, &plan, &out));
    assert!(e.contains("not the plan's scans"), "{e}");
    // A path instead of a file name.
    let mut file = good.clone();
    file["scans"][0]["file"] = Value::from("../elsewhere.ply");
    std::fs::write(scans.join("scans.json"), serde_json::to_vec(&file).unwrap()).unwrap();
    let e = fails(align(&scans, &plan, &out));
    assert!(e.contains("not a path"), "{e}");
    std::fs::write(scans.join("scans.json"), serde_json::to_vec(&good).unwrap()).unwrap();
    // A negative positioning error for the joints' prior.
    let e = fails(align_with(&scans, &plan, &out, &["--joint-sigma", "0.5mm,-1deg"]));
    assert!(e.contains("--joint-sigma") && e.contains("≥ 0"), "{e}");

    // A cloud with a NaN: the file and the vertex are named.
    let first = scans.join(good["scans"][0]["file"].as_str().unwrap());
    let original = std::fs::read(&first).unwrap();
    let header_end = original.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let mut broken = original.clone();
    broken[header_end + 40 + 8..header_end + 40 + 16].copy_from_slice(&f64::NAN.to_le_bytes());
    std::fs::write(&first, &broken).unwrap();
    let e = fails(align(&scans, &plan, &out));
    assert!(
        e.contains("scan-") && e.contains("vertex 1") && e.contains("NaN"),
        "{e}"
    );
    // A truncated cloud.
    std::fs::write(&first, &original[..original.len() / 2]).unwrap();
    let e = fails(align(&scans, &plan, &out));
    assert!(e.contains("scan-"), "{e}");
    assert!(!out.exists(), "a failed alignment writes nothing");

    // An empty cloud and a cloud without normals (a real sensor's): aligned, with a warning
    // for the empty one.
    std::fs::write(&first, b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n").unwrap();
    let o = align(&scans, &plan, &out);
    let warning = String::from_utf8_lossy(&o.stderr).into_owned();
    ok(o);
    assert!(
        warning.contains("warning") && warning.contains("stays where FK put it"),
        "{warning}"
    );
    std::fs::write(&first, &original).unwrap();

    // Options.
    for (flag, value, says) in [
        ("--joint-sigma", "0.5,0.2deg", "with its unit"),
        ("--joint-sigma", "0.5mm", "a length and an angle"),
        ("--depth-noise", "1mm", "e.g. 0.1mm@0.5m"),
        ("--subsample", "0", "--subsample 0"),
    ] {
        let o = viewplan(&[
            "scan",
            plan.to_str().unwrap(),
            "--out",
            dir.path().join("x").to_str().unwrap(),
            flag,
            value,
        ]);
        let e = fails(o);
        assert!(e.contains(says), "{flag} {value}: {e}");
    }
}

/// The multi-view step on a part that is not its model: the built-in gear's plan, scanned
/// with the part dished by 0.3 mm at its rim, aligned against the flat model. ICP against
/// the model alone tilts and shifts each scan towards the model, each differently, so the
/// scans disagree; the multi-view step measures the deviation, makes the scans agree, and
/// brings their poses back towards the truth. Without the warp (the other test, and the
/// unit tests of `multi_view_icp`) it leaves every scan where the model put it.
#[test]
fn scans_of_a_warped_part_are_made_to_agree_with_one_another() {
    let dir = tempfile::tempdir().unwrap();
    let gear = dir.path().join("gear");
    ok(viewplan(&[
        "plan",
        "--example",
        "gear",
        "--out",
        gear.to_str().unwrap(),
    ]));
    let plan = gear.join("plan.json");
    let scans = dir.path().join("warped");
    ok(viewplan(&[
        "scan",
        plan.to_str().unwrap(),
        "--out",
        scans.to_str().unwrap(),
        "--joint-sigma",
        "0.5mm,0.2deg",
        "--depth-noise",
        "0.1mm@0.5m",
        "--warp",
        "0.3mm",
    ]));
    assert_eq!(json(&scans.join("scans.json"))["simulated"]["warp"], 3e-4);
    let out = dir.path().join("aligned");
    let printed = ok(align(&scans, &plan, &out));
    assert!(
        printed.contains("the part deviates from its model by"),
        "{printed}"
    );
    let report = json(&out.join("alignment.json"));
    let mv = &report["multi_view"];
    assert_eq!(mv["moved"], true, "{mv}");
    assert!(mv["pairs"].as_u64().unwrap() > 20, "{mv}");
    // A dish of 0.3 mm that a rigid fit cannot take out: tens of micrometres remain.
    let deviation = mv["deviation"].as_f64().unwrap();
    assert!(deviation > 1e-5 && deviation < 3e-4, "{mv}");
    let (before, after) = (
        mv["disagreement_before"].as_f64().unwrap(),
        mv["disagreement_after"].as_f64().unwrap(),
    );
    assert!(before > 1e-5 && after < 0.5 * before, "{mv}");
    let max = |what: &str| {
        report["scans"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s[what]["translation_m"].as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    let (model_only, aligned) = (max("error_model_only"), max("error_aligned"));
    assert!(
        model_only > 5e-5 && aligned < 0.3 * model_only,
        "the scans' positions come back towards the truth: {aligned} vs {model_only}"
    );
}
