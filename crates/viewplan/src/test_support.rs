//! Fixtures shared by the unit tests: built-in parts as surfaces, an analytic cube, the gear's
//! checked candidates, a one-versus-two-thread harness, the closed-mesh check, and the path
//! of the shared test data (`../shared` beside the repository).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::cell::Cell;
use crate::feasibility::FeasibleSet;
use crate::geometry::Pose;
use crate::mesh::{cross, dot, sub, MeshOptions, RawMesh, Units, UpAxis};
use crate::pipeline::{check_candidates, CheckedCandidates, PlanInputs, PlanOptions};
use crate::scene::Scene;
use crate::sensor::Sensor;
use crate::surface::{MeshInput, Surface};

/// `relative` inside the shared test data, `../shared` beside the repository (found from the
/// crate's folder upwards). Tests that need it are `#[ignore]`d with the reason, and CI runs
/// them with `--ignored`; called without the data it panics, saying what is missing.
pub fn shared_path(relative: &str) -> PathBuf {
    let mut dir: Option<&Path> = Some(Path::new(env!("CARGO_MANIFEST_DIR")));
    while let Some(d) = dir {
        let p = d.join("../shared").join(relative);
        if p.exists() {
            return p;
        }
        dir = d.parent();
    }
    panic!("this test needs ../shared/{relative} beside the repository (the project's shared test data)");
}

/// A built-in example part as a surface (millimetres, +z up).
pub fn example_surface(name: &str) -> Surface {
    Surface::load(&MeshInput::Example(name.into()), &MeshOptions::default()).unwrap()
}

/// A closed cube of side 0.1 m centred at the origin (2 triangles per side), in metres.
pub fn cube() -> Surface {
    let h = 0.05;
    let v = |x: f64, y: f64, z: f64| [x * h, y * h, z * h];
    let vertices = vec![
        v(-1., -1., -1.),
        v(1., -1., -1.),
        v(1., 1., -1.),
        v(-1., 1., -1.),
        v(-1., -1., 1.),
        v(1., -1., 1.),
        v(1., 1., 1.),
        v(-1., 1., 1.),
    ];
    let quads = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [1, 2, 6, 5],
        [0, 4, 7, 3],
    ];
    let mut triangles = Vec::new();
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    let raw = RawMesh {
        vertices,
        triangles,
        ..Default::default()
    };
    let options = MeshOptions {
        units: Units::M,
        up: UpAxis::PosZ,
        scale: 1.0,
        ..MeshOptions::default()
    };
    Surface::from_raw(raw, &options, "cube".into(), String::new()).unwrap()
}

/// `surface` in the default cell with `ipcs` candidates checked (seed `seed`).
pub fn checked_candidates(surface: Surface, ipcs: usize, seed: u64) -> CheckedCandidates {
    let inputs = PlanInputs {
        surface,
        sensor: Sensor::default(),
        cell: Cell::default_stage(),
    };
    let options = PlanOptions {
        ipcs,
        seed,
        ..Default::default()
    };
    check_candidates(inputs, &options).unwrap()
}

/// The built-in gear in the default cell with `ipcs` candidates checked (seed `seed`).
pub fn gear_candidates(seed: u64, ipcs: usize) -> (Arc<Scene>, FeasibleSet) {
    let checked = checked_candidates(example_surface("gear"), ipcs, seed);
    (checked.scene, checked.set)
}

/// `f` run in a one-thread and in a two-thread pool, for determinism checks.
pub fn at_one_and_two_threads<T: Send>(f: impl Fn() -> T + Sync) -> (T, T) {
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(&f)
    };
    (run(1), run(2))
}

/// Closed and consistently oriented: every directed edge appears once and its reverse once;
/// the enclosed volume (divergence theorem) is positive, so normals point out; no triangle is
/// degenerate. Returns the volume.
pub fn assert_closed_oriented(name: &str, m: &RawMesh) -> f64 {
    let mut edges: HashMap<(i64, i64), usize> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(
            n, 1,
            "{name}: directed edge {a}->{b} used {n} times (inconsistent winding)"
        );
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{name}: edge {a}->{b} has no twin (hole)"
        );
    }
    let vol: f64 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            dot(a, cross(b, c)) / 6.0
        })
        .sum();
    assert!(
        vol > 0.0,
        "{name}: volume {vol} must be positive (outward normals)"
    );
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.vertices[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        assert!(dot(n, n).sqrt() > 1e-9, "{name}: degenerate triangle");
    }
    vol
}

/// Two poses agree to `tol` in every entry of their 4×4 matrices.
pub fn assert_pose(a: &Pose, b: &Pose, tol: f64) {
    let d = (a.to_homogeneous() - b.to_homogeneous()).abs().max();
    assert!(d < tol, "poses differ by {d}:\n{a}\n{b}");
}
