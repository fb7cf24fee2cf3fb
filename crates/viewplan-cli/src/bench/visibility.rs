//! `viewplan bench visibility`: the visibility matrix's throughput (face-pose pairs per
//! second) on the benchmark mesh, at several pose and thread counts. It reports, never
//! asserts, timings.

use std::time::Instant;

use serde::Serialize;
use viewplan::geometry::sphere_poses;
use viewplan::sensor::Sensor;
use viewplan::surface::Surface;
use viewplan::visibility::Visibility;

use viewplan::mesh::{MeshError, MeshOptions};
use viewplan::parts::dense_blob;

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
/// poses spread on a sphere at the sensor's standoff. Each timing is the best of `repeats`,
/// each on a freshly built predicate (build time reported apart).
pub fn visibility(
    surface: &Surface,
    sensor: &Sensor,
    pose_counts: &[usize],
    threads: &[usize],
    repeats: usize,
) -> VisibilityBench {
    let t0 = Instant::now();
    drop(Visibility::new(surface, sensor));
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
                // A fresh predicate each time: the faces' clear cones are proved during the
                // first columns that need them, and that belongs in the time.
                let vis = Visibility::new(surface, sensor);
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

/// One row of the scale benchmark: the dense body at one size × a fixed pose count.
#[derive(Debug, Serialize)]
pub struct ScaleRow {
    pub faces: usize,
    pub poses: usize,
    pub build_seconds: f64,
    pub seconds: f64,
    /// Matrix time per face-pose pair, ns: flat when cost grows linearly in faces × poses.
    pub nanoseconds_per_pair: f64,
    pub visible_pairs: usize,
    /// Peak resident memory of the process after this row (it only grows, and rows grow).
    pub peak_memory_bytes: Option<u64>,
}

/// Times `V` for the built-in dense body subdivided `levels` times (20·4^level faces) ×
/// `poses` poses on a sphere at the standoff, on all threads, one run each.
pub fn scale(sensor: &Sensor, levels: &[u32], poses: usize) -> Result<Vec<ScaleRow>, MeshError> {
    let mut rows = Vec::new();
    for &level in levels {
        let surface = Surface::from_raw(
            dense_blob(level),
            &MeshOptions::default(),
            format!("builtin:dense-blob-{level}"),
            String::new(),
        )?;
        let t0 = Instant::now();
        let vis = Visibility::new(&surface, sensor);
        let build_seconds = t0.elapsed().as_secs_f64();
        let list = sphere_poses(surface.bbox_center(), sensor.standoff(), poses);
        let start = Instant::now();
        let m = vis.matrix(&list, &[]);
        let seconds = start.elapsed().as_secs_f64();
        rows.push(ScaleRow {
            faces: surface.face_count(),
            poses,
            build_seconds,
            seconds,
            nanoseconds_per_pair: seconds * 1e9 / (surface.face_count() * poses) as f64,
            visible_pairs: m.columns().iter().map(|c| c.count()).sum(),
            peak_memory_bytes: peak_memory_bytes(),
        });
    }
    Ok(rows)
}

/// Prints the scale rows as a table.
pub fn print_scale(rows: &[ScaleRow]) {
    println!("\nscale: the built-in dense body, all threads");
    println!(
        "{:>9} {:>6} {:>9} {:>10} {:>12} {:>14} {:>11}",
        "faces", "poses", "build s", "matrix s", "ns per pair", "visible pairs", "peak MiB"
    );
    for r in rows {
        println!(
            "{:>9} {:>6} {:>9.3} {:>10.2} {:>12.2} {:>14} {:>11}",
            r.faces,
            r.poses,
            r.build_seconds,
            r.seconds,
            r.nanoseconds_per_pair,
            r.visible_pairs,
            r.peak_memory_bytes
                .map_or("?".into(), |b| format!("{:.0}", b as f64 / (1024.0 * 1024.0)))
        );
    }
    if let (Some(a), Some(b)) = (rows.first(), rows.last()) {
        println!(
            "from {} to {} faces: {:.1}× the pairs, {:.1}× the time",
            a.faces,
            b.faces,
            (b.faces * b.poses) as f64 / (a.faces * a.poses) as f64,
            b.seconds / a.seconds
        );
    }
}
