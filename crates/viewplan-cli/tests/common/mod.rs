//! Helpers shared by the end-to-end tests of the `viewplan` binary. Each test file is its own
//! crate and uses some of them, hence `dead_code` allowed.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn viewplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_viewplan"))
        .args(args)
        .output()
        .expect("run viewplan")
}

pub fn small_plan(dir: &Path, example: &str, seed: &str) -> PathBuf {
    let out = dir.join(format!("{example}-plan"));
    let o = viewplan(&[
        "plan",
        "--example",
        example,
        "--ipcs",
        "14",
        "--seed",
        seed,
        "--bo-iterations",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "plan failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}
