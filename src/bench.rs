//! Benchmarks runnable by one command (`viewplan bench …`): they report throughput on this
//! machine rather than assert timings, which tests must not do.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::sensor::Sensor;
use crate::surface::{MeshOptions, Surface, Units, UpAxis};
use crate::visibility::{sphere_poses, Visibility};

/// The shared rabbit, where `../shared` is beside the working directory or the source tree.
pub fn shared_path(relative: &str) -> Option<PathBuf> {
    let candidates = [
        PathBuf::from("../shared").join(relative),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared")
            .join(relative),
    ];
    candidates.into_iter().find(|p| p.exists())
}

/// Peak resident memory of this process so far (Linux `VmHWM`), bytes.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One row of the visibility benchmark.
#[derive(Debug, Serialize)]
pub struct VisibilityBenchRow {
    pub poses: usize,
    pub threads: usize,
    pub seconds: f64,
    pub face_pose_pairs_per_second: f64,
    pub visible_pairs: usize,
}

/// The visibility benchmark's result.
#[derive(Debug, Serialize)]
pub struct VisibilityBench {
    pub mesh: String,
    pub faces: usize,
    pub bvh_build_seconds: f64,
    pub rows: Vec<VisibilityBenchRow>,
    pub peak_memory_bytes: Option<u64>,
}

/// Times the visibility matrix of `surface` for each pose count, at each thread count, with
/// poses spread on a sphere at the sensor's standoff. Each timing is the best of `repeats`.
pub fn visibility(
    surface: &Surface,
    sensor: &Sensor,
    pose_counts: &[usize],
    threads: &[usize],
    repeats: usize,
) -> VisibilityBench {
    let t0 = Instant::now();
    let vis = Visibility::new(surface, sensor);
    let bvh_build_seconds = t0.elapsed().as_secs_f64();
    let mut rows = Vec::new();
    for &n in pose_counts {
        let poses = sphere_poses(surface.bbox_center(), sensor.standoff(), n);
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("thread pool");
            let mut best = f64::INFINITY;
            let mut visible = 0;
            for _ in 0..repeats.max(1) {
                let start = Instant::now();
                let m = pool.install(|| vis.matrix(&poses, &[]));
                best = best.min(start.elapsed().as_secs_f64());
                visible = m.columns().iter().map(|c| c.count()).sum();
            }
            rows.push(VisibilityBenchRow {
                poses: n,
                threads: t,
                seconds: best,
                face_pose_pairs_per_second: (surface.face_count() * n) as f64 / best,
                visible_pairs: visible,
            });
        }
    }
    VisibilityBench {
        mesh: surface.source.path.clone(),
        faces: surface.face_count(),
        bvh_build_seconds,
        rows,
        peak_memory_bytes: peak_memory_bytes(),
    }
}

/// The benchmark mesh: the shared Stanford rabbit (69k faces, metres, +y up), or the built-in
/// dense blob (82k faces) where `../shared` is absent.
pub fn rabbit_or_blob() -> Result<Surface, crate::surface::MeshError> {
    match shared_path("meshes/classic/stanford_bunny.obj") {
        Some(p) => Surface::load_file(
            &p,
            &MeshOptions {
                units: Units::M,
                up: UpAxis::PosY,
                scale: 1.0,
            },
        ),
        None => {
            let raw = crate::parts::dense_blob(6);
            Surface::from_raw(
                raw,
                &MeshOptions::default(),
                "builtin:dense-blob".into(),
                String::new(),
            )
        }
    }
}
