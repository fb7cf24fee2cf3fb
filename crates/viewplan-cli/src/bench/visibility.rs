//! `viewplan bench visibility`: the visibility matrix's throughput (face-pose pairs per
//! second) on the benchmark mesh, at several pose and thread counts. It reports, never
//! asserts, timings.

use std::time::Instant;

use serde::Serialize;
use viewplan::geometry::sphere_poses;
use viewplan::sensor::Sensor;
use viewplan::surface::Surface;
use viewplan::visibility::Visibility;

use super::data::peak_memory_bytes;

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

/// Prints the benchmark as a table.
pub fn print(r: &VisibilityBench) {
    println!(
        "visibility matrix: {} ({} faces), BVH built in {:.3} s",
        r.mesh, r.faces, r.bvh_build_seconds
    );
    println!(
        "{:>6} {:>8} {:>10} {:>16} {:>14}",
        "poses", "threads", "seconds", "pairs/s", "visible pairs"
    );
    for row in &r.rows {
        println!(
            "{:>6} {:>8} {:>10.4} {:>16.3e} {:>14}",
            row.poses, row.threads, row.seconds, row.face_pose_pairs_per_second, row.visible_pairs
        );
    }
    if let Some(m) = r.peak_memory_bytes {
        println!("peak memory: {:.1} MiB", m as f64 / (1024.0 * 1024.0));
    }
}
