//! `bench scan-align`: the acquisition half of the method on a plan (design §8b) — its scans
//! simulated (positioning error and depth noise as given) and aligned back — timed stage by
//! stage, with how far the aligned poses are from the truth and their predicted error.

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use viewplan::acquisition::{scan_plan, scene_of_plan, PointCloud, Simulation, DEFAULT_SUBSAMPLE};
use viewplan::alignment::{align_scans, AlignOptions, Correction};
use viewplan::export::PlanFile;
use viewplan::pipeline::Quiet;

use crate::commands::scan::{depth_noise, joint_error};

pub fn run(plan: &Path, joint_sigma: &str, noise: &str, warp: f64, threads: &[usize]) -> Result<()> {
    let plan_file = PlanFile::read(plan)?;
    let scene = scene_of_plan(&plan_file, None, None)?;
    let simulation = Simulation {
        subsample: DEFAULT_SUBSAMPLE,
        depth_noise: depth_noise(noise)?,
        joint_error: joint_error(joint_sigma)?,
        background: true,
        seed: 0,
        warp,
    };
    println!(
        "{} poses of {}; --joint-sigma {joint_sigma}, --depth-noise {noise}, --warp {} mm, subsample {}",
        plan_file.poses.len(),
        plan.display(),
        warp * 1e3,
        DEFAULT_SUBSAMPLE
    );
    println!("| threads | scan s | points | points/s | align s (joints) | max error mm, ° | max predicted mm, ° | deviation µm; disagreement µm before → after multi-view | align s (rigid) | max error mm, ° |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &t in threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
        let start = Instant::now();
        let scans = pool.install(|| scan_plan(&scene, &plan_file, &simulation, &Quiet))?;
        let scan_secs = start.elapsed().as_secs_f64();
        let clouds: Vec<PointCloud> = scans.scans.iter().map(|s| s.cloud.clone()).collect();
        let points: usize = clouds.iter().map(|c| c.len()).sum();
        let mut cells = Vec::new();
        for correction in [Correction::Joints(simulation.joint_error), Correction::Rigid] {
            let options = AlignOptions {
                correction,
                ..AlignOptions::default()
            };
            let start = Instant::now();
            let aligned = pool.install(|| align_scans(&scene, &scans.file, &clouds, &options, &Quiet));
            let secs = start.elapsed().as_secs_f64();
            let max = |f: &dyn Fn(&viewplan::alignment::ScanAlignment) -> (f64, f64)| {
                aligned
                    .scans
                    .iter()
                    .map(f)
                    .fold((0.0f64, 0.0f64), |(a, b), (x, y)| (a.max(x), b.max(y)))
            };
            let error = max(&|s| {
                s.error_aligned
                    .map_or((f64::NAN, f64::NAN), |e| (e.translation_m * 1e3, e.rotation_deg))
            });
            let predicted = max(&|s| {
                (
                    s.predicted_error.translation_m * 1e3,
                    s.predicted_error.rotation_deg,
                )
            });
            let multi_view = aligned.multi_view.map_or("off".to_string(), |m| {
                format!(
                    "{:.1}; {:.1} → {:.1}",
                    m.deviation * 1e6,
                    m.disagreement_before * 1e6,
                    m.disagreement_after * 1e6
                )
            });
            cells.push((secs, error, predicted, multi_view));
        }
        let (js, je, jp, jm) = &cells[0];
        let (rs, re, _, _) = &cells[1];
        println!(
            "| {t} | {scan_secs:.2} | {points} | {:.0} | {js:.1} | {:.4}, {:.4} | {:.4}, {:.4} | {jm} | {rs:.1} | {:.4}, {:.4} |",
            points as f64 / scan_secs,
            je.0,
            je.1,
            jp.0,
            jp.1,
            re.0,
            re.1
        );
    }
    Ok(())
}
