//! End-to-end checks of `bench table1` and `ceiling`: the table's runs are the plans `plan`
//! makes, its manifest errors are clear, plans state coverage against the cell's ceiling.

mod common;

use std::path::Path;

use viewplan::mesh::MeshOptions;
use viewplan::surface::{MeshInput, Surface};

use common::{small_plan, viewplan};

/// `plan --example EXAMPLE --ipcs IPCS --seed 0 --cover-time-limit 30 EXTRA --out DIR`, and
/// its plan.json.
fn example_plan(dir: &Path, example: &str, ipcs: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["plan", "--example", example, "--ipcs", ipcs, "--seed", "0"];
    args.extend_from_slice(&["--cover-time-limit", "30"]);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let o = viewplan(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap()
}

/// `toml` as the manifest `m.toml` in `dir`.
fn write_manifest(dir: &Path, toml: &str) -> std::path::PathBuf {
    let manifest = dir.join("m.toml");
    std::fs::write(&manifest, toml).unwrap();
    manifest
}

#[test]
fn table1_runs_the_columns_asked_for_with_the_bo_options_given() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = write_manifest(
        dir.path(),
        "[[object]]\nname = \"hirth\"\nexample = \"hirth\"\nipcs = 10\n",
    );
    let table_of = |extra: &[&str]| {
        let out = dir.path().join("t1");
        let mut args = vec!["bench", "table1", "--objects", manifest.to_str().unwrap()];
        args.extend_from_slice(&["--runs", "2", "--ceiling-samples", "0", "--ws-many", "0"]);
        args.extend_from_slice(&["--bo-iterations", "20"]);
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let o = viewplan(&args);
        (o, out)
    };
    let (o, out) = table_of(&["--methods", "bo", "--bo-refit-every", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("table1.json")).unwrap()).unwrap();
    let runs = table["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "BO alone, seeds 0 and 1: {runs:?}");
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(
        md.contains("| object | #IPCs | cell ceiling | BO | paper BC |"),
        "{md}"
    );
    for run in runs {
        assert_eq!(run["method"], "Bo");
        let seed = run["seed"].to_string();
        let plan_dir = dir.path().join(format!("bo-{seed}"));
        let mut args = vec!["plan", "--example", "hirth", "--ipcs", "10", "--seed", &seed];
        args.extend_from_slice(&["--cover-time-limit", "30", "--method", "bo"]);
        args.extend_from_slice(&["--bo-iterations", "20", "--bo-refit-every", "1"]);
        args.extend_from_slice(&["--out", plan_dir.to_str().unwrap()]);
        let o = viewplan(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(plan_dir.join("plan.json")).unwrap()).unwrap();
        assert_eq!(run["ofips"], doc["totals"]["ofips"], "seed {seed}");
        assert_eq!(
            run["coverage_count"], doc["totals"]["coverage"]["count"],
            "seed {seed}"
        );
    }
    // The frontier needs the global column's coverage.
    let (o, _) = table_of(&["--methods", "bo", "--frontier", "100"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("keep `global` in --methods"),
        "{err}"
    );
    let (o, _) = table_of(&["--methods", "bo", "--bo-refit-every", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--bo-refit-every (GP refit interval): must be at least 1"),
        "{err}"
    );
}

#[test]
fn table1_harness_equals_separate_plan_runs() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = write_manifest(
        dir.path(),
        "[[object]]\nname = \"gear\"\nexample = \"gear\"\nipcs = 10\n\n[[object]]\nname = \"box\"\nexample = \"parallelepiped\"\nipcs = 8\n",
    );
    let out = dir.path().join("t1");
    let o = viewplan(&[
        "bench",
        "table1",
        "--objects",
        manifest.to_str().unwrap(),
        "--runs",
        "1",
        "--ceiling-samples",
        "50",
        "--ws-many",
        "0",
        "--bo-iterations",
        "6",
        "--frontier",
        "300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("table1.json")).unwrap()).unwrap();
    assert!(std::fs::read_to_string(out.join("table1.md"))
        .unwrap()
        .contains("| gear | 10 |"));
    assert!(
        std::fs::read_to_string(out.join("table1.csv"))
            .unwrap()
            .lines()
            .count()
            >= 7
    );
    let runs = table["runs"].as_array().unwrap();
    for (name, example, ipcs) in [("gear", "gear", "10"), ("box", "parallelepiped", "8")] {
        for method in ["bc", "ws", "bo", "global"] {
            let plan_dir = dir.path().join(format!("{name}-{method}"));
            let doc = example_plan(
                &plan_dir,
                example,
                ipcs,
                &["--method", method, "--bo-iterations", "6"],
            );
            let run = runs
                .iter()
                .find(|r| {
                    r["object"] == name
                        && r["method"]
                            .as_str()
                            .is_some_and(|m| m.eq_ignore_ascii_case(method))
                })
                .unwrap_or_else(|| panic!("{name} {method} in the table"));
            assert_eq!(run["ofips"], doc["totals"]["ofips"], "{name} {method}");
            assert_eq!(
                run["coverage_count"], doc["totals"]["coverage"]["count"],
                "{name} {method}"
            );
            assert_eq!(run["unfeasible"], doc["totals"]["unfeasible"], "{name} {method}");
        }
        // The frontier column is the partial cover of 300 random configurations at the global
        // plan's coverage: the same as planning so directly.
        let global = runs
            .iter()
            .find(|r| r["object"] == name && r["method"] == "Global")
            .unwrap();
        let frontier = runs
            .iter()
            .find(|r| r["object"] == name && r["method"]["Frontier"] == 300)
            .unwrap_or_else(|| panic!("{name}: a frontier run in {runs:?}"));
        let target = global["coverage_count"].as_f64().unwrap().to_string();
        let plan_dir = dir.path().join(format!("{name}-frontier"));
        let doc = example_plan(
            &plan_dir,
            example,
            ipcs,
            &[
                "--method",
                "ws",
                "--ws-count",
                "300",
                "--coverage-target",
                &target,
            ],
        );
        assert_eq!(frontier["ofips"], doc["totals"]["ofips"], "{name} frontier");
        assert_eq!(frontier["coverage_count"], doc["totals"]["coverage"]["count"]);
        // It reaches the global plan's coverage, or all its configurations see if less.
        let reached = frontier["coverage_count"].as_f64().unwrap();
        let ceiling = doc["totals"]["coverage_of_refined_set"]["count"]
            .as_f64()
            .unwrap();
        assert!(
            reached >= global["coverage_count"].as_f64().unwrap() || reached == ceiling,
            "{name}: the frontier reaches the global plan's coverage or its own ceiling"
        );
    }
}

#[test]
fn table1_manifest_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let run = |text: &str| {
        let m = dir.path().join("m.toml");
        std::fs::write(&m, text).unwrap();
        let o = viewplan(&["bench", "table1", "--objects", m.to_str().unwrap(), "--runs", "1"]);
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let e = run("[[object]]\nname = \"a\"\nexample = \"gear\"\nipcs = 5\ncolour = 3\n");
    assert!(e.contains("colour") && e.contains("line 5"), "{e}");
    let e = run("[[object]]\nname = \"a\"\nfile = \"nope.stl\"\nipcs = 5\n");
    assert!(
        e.contains("object[0] `a`") && e.contains("nope.stl") && e.contains("cannot read"),
        "{e}"
    );
    let e = run("[[object]]\nname = \"a\"\nexample = \"gear\"\nunits = \"furlong\"\nipcs = 5\n");
    assert!(e.contains("furlong") && e.contains("line 4"), "{e}");
}

#[test]
fn ceiling_reports_the_reachable_surface_and_plans_state_coverage_against_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ceiling.json");
    let o = viewplan(&[
        "ceiling",
        "--example",
        "bracket",
        "--reach-round",
        "200",
        "--reach-max-samples",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let samples = doc["samples"].as_u64().unwrap();
    assert!(samples > 0 && samples <= 1000);
    let reached = doc["coverage_of_part"]["faces"].as_u64().unwrap();
    let growth = doc["growth"].as_array().unwrap();
    assert_eq!(growth.last().unwrap().as_u64().unwrap(), reached);
    // Every inspectable face outside the reachable surface has one reason.
    let surface = Surface::load(&MeshInput::Example("bracket".into()), &MeshOptions::default()).unwrap();
    let u = &doc["unreachable"];
    let blocked: u64 = u["blocked_by"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    let explained = blocked + u["beyond_incidence"].as_u64().unwrap() + u["not_seen"].as_u64().unwrap();
    assert_eq!(explained + reached, surface.inspectable_count() as u64);
    // A plan states its coverage of that surface too, never below its coverage of the part.
    let plan = small_plan(dir.path(), "parallelepiped", "1");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(plan.join("plan.json")).unwrap()).unwrap();
    let of_part = doc["totals"]["coverage"]["count"].as_f64().unwrap();
    let of_reachable = doc["totals"]["coverage_of_reachable"]["count"].as_f64().unwrap();
    assert!(
        of_reachable >= of_part && of_reachable <= 1.0,
        "{of_reachable} vs {of_part}"
    );
    assert!(doc["totals"]["reachable_surface"]["samples"].as_u64().unwrap() > 0);
}
