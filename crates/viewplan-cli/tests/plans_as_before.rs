//! Plans that must not change: `viewplan plan … --seed 0 --method bo` on the built-in gear and
//! on the Table I manifest objects, recorded in `tests/fixtures/plans_before_split.json`, must
//! give bit-identical joint values, pose order and coverage.
//!
//! First recorded before the code was split into the workspace (e92447c); re-recorded once
//! since, when the shadow-segment test became exact (the f32 BVH had called a handful of
//! clear segments blocked — 2 face-pose pairs in 4 050 gear configurations — which moved one
//! BO pose of the gear), and again when the GP's hyperparameters came to be refitted at every
//! fifth step (`--bo-refit-every 1` keeps the plans of before, see
//! `gear-example-refit-every-step`), and again when the ILP stopped getting greedy's cover as
//! its start (HiGHS had returned that start as "optimal": the hirth's plan had 12 poses for
//! an optimum of 11 and the rabbit's 18 for 17, each at the same coverage), and again when
//! the full cover's ILP came to be solved by row generation (the bracket's and the
//! parallelepiped's plans chose other optimal covers: 16 and 4 poses as before, at the same
//! coverage). To re-record after a change that is meant to alter plans, run
//! `VIEWPLAN_RECORD_PLANS=1 cargo test --release --test plans_as_before -- --include-ignored`
//! and say why in the commit.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const FIXTURE: &str = "tests/fixtures/plans_before_split.json";

fn fixture(name: &str) -> Value {
    let text = include_str!("fixtures/plans_before_split.json");
    let all: Value = serde_json::from_str(text).unwrap();
    all["plans"][name].clone()
}

/// With `VIEWPLAN_RECORD_PLANS=1`: writes `plan` as the record of `name` (in the source tree,
/// not the copy compiled into this test).
fn record(name: &str, plan: &Value) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(FIXTURE);
    let mut all: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let poses: Vec<Value> = plan["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| serde_json::json!({"pool_index": p["pool_index"], "q": p["q"]}))
        .collect();
    all["plans"][name] = serde_json::json!({
        "mesh_sha256": plan["inputs"]["mesh"]["sha256"],
        "ipcs": plan["totals"]["ipcs"],
        "ofips": plan["totals"]["ofips"],
        "coverage": plan["totals"]["coverage"],
        "poses": poses,
    });
    // One-space indents, as the first record was written.
    let mut text = Vec::new();
    let formatter = serde_json::ser::PrettyFormatter::with_indent(b" ");
    let mut ser = serde_json::Serializer::with_formatter(&mut text, formatter);
    serde::Serialize::serialize(&all, &mut ser).unwrap();
    text.push(b'\n');
    std::fs::write(&path, text).unwrap();
}

/// `relative` in `../shared` beside the repository; these tests are `#[ignore]`d without it.
fn shared(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|d| d.join("../shared").join(relative))
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("this test needs ../shared/{relative} beside the repository"))
}

/// Runs `viewplan plan ARGS --seed 0 --method bo` and compares its plan.json with the record.
fn assert_same_plan(name: &str, args: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan");
    let o = Command::new(env!("CARGO_BIN_EXE_viewplan"))
        .arg("plan")
        .args(args)
        .args(["--seed", "0", "--method", "bo", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc: Value = serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    if std::env::var_os("VIEWPLAN_RECORD_PLANS").is_some() {
        record(name, &doc);
        return;
    }
    let want = fixture(name);
    assert_eq!(
        doc["inputs"]["mesh"]["sha256"], want["mesh_sha256"],
        "{name}: the same mesh"
    );
    assert_eq!(doc["totals"]["ofips"], want["ofips"], "{name}: #OFIPs");
    let got: Vec<(Value, Value)> = doc["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["pool_index"].clone(), p["q"].clone()))
        .collect();
    let recorded: Vec<(Value, Value)> = want["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["pool_index"].clone(), p["q"].clone()))
        .collect();
    assert_eq!(got, recorded, "{name}: poses, joint values and order");
    assert_eq!(doc["totals"]["coverage"], want["coverage"], "{name}: coverage");
}

#[test]
fn the_built_in_gear_plans_as_before() {
    assert_same_plan("gear-example", &["--example", "gear"]);
}

/// With the GP refitted at every step, BO plans as it did before refits became periodic:
/// this record is the `gear-example` one of before that change, unchanged.
#[test]
fn the_built_in_gear_plans_as_before_with_a_refit_at_every_step() {
    assert_same_plan(
        "gear-example-refit-every-step",
        &["--example", "gear", "--bo-refit-every", "1"],
    );
}

#[test]
#[ignore = "reads ../shared/meshes: run with `cargo test -- --ignored` beside ../shared"]
fn the_table_i_objects_plan_as_before() {
    for (name, file, units, up, scale, ipcs) in [
        (
            "parallelepiped",
            "meshes/primitives/parallelepiped_100x60x40mm.stl",
            "mm",
            "+z",
            "1.0",
            "50",
        ),
        (
            "gear",
            "meshes/gear/bosl2_spur_gear_m3_z30.stl",
            "mm",
            "+z",
            "1.0",
            "50",
        ),
        (
            "hirth",
            "meshes/hirth/bosl2_hirth_36t_od100_id40.stl",
            "mm",
            "+z",
            "1.0",
            "50",
        ),
        (
            "rabbit",
            "meshes/classic/stanford_bunny.obj",
            "m",
            "+y",
            "1.0",
            "50",
        ),
        (
            "bracket",
            "meshes/parts/nist_ctc_03_asme1_rc.stl",
            "mm",
            "+z",
            "0.4",
            "100",
        ),
    ] {
        let path = shared(file);
        assert_same_plan(
            name,
            &[
                path.to_str().unwrap(),
                "--units",
                units,
                "--up",
                up,
                "--scale",
                scale,
                "--ipcs",
                ipcs,
            ],
        );
    }
}
