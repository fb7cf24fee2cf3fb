//! `viewplan scan`: a simulated acquisition of a plan (design §8b) — one point cloud per
//! pose, recorded at the joint values the stage really reaches, and scans.json.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use viewplan::acquisition::{
    scan_plan, scene_of_plan, DepthNoise, PositioningError, Simulation, DEFAULT_SUBSAMPLE,
};
use viewplan::export::PlanFile;
use viewplan::output::atomic::write_dir_atomically;

use crate::args::{parse_angle, parse_length, parse_seed};
use crate::progress::Bars;

#[derive(Args)]
pub struct ScanArgs {
    /// plan.json written by `viewplan plan`.
    plan: PathBuf,
    /// Output folder: scan-NNN.ply per pose (camera frame, metres, with normals) and
    /// scans.json (replaced as a whole when every scan is written).
    #[arg(long)]
    out: PathBuf,
    /// Keep every K-th pixel row and column (1: all 1920 × 1200 pixels of the default sensor).
    #[arg(long, default_value_t = DEFAULT_SUBSAMPLE)]
    subsample: u32,
    /// Positioning error of the stage: standard deviations of each prismatic and each
    /// revolute joint's offset, drawn per pose, e.g. 0.5mm,0.2deg.
    #[arg(long, default_value = "0mm,0deg")]
    joint_sigma: String,
    /// Depth noise: its standard deviation at a depth, growing with the square of the
    /// depth (triangulation), e.g. 0.1mm@0.5m; 0 for none.
    #[arg(long, default_value = "0")]
    depth_noise: String,
    /// Scan the part as built warped by this much at its rim (a dished part, e.g. 0.3mm),
    /// to see how alignment and the merged cloud handle a part that is not its model.
    #[arg(long, default_value = "0mm", value_parser = parse_length)]
    warp: f64,
    /// Leave out the points on the fixture and stage bodies.
    #[arg(long)]
    no_background: bool,
    /// Seed of the positioning errors and the noise.
    #[arg(long, default_value = "0", value_parser = parse_seed)]
    seed: u64,
    /// The part's mesh, when the path plan.json records has moved.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// The cell file the plan was made in, when the path plan.json records has moved.
    #[arg(long)]
    cell: Option<PathBuf>,
}

pub(crate) fn joint_error(text: &str) -> Result<PositioningError> {
    let Some((linear, angular)) = text.split_once(',') else {
        bail!("--joint-sigma `{text}`: give a length and an angle, e.g. 0.5mm,0.2deg");
    };
    let err = |e: String| anyhow::anyhow!("--joint-sigma {e}");
    Ok(PositioningError {
        linear: parse_length(linear).map_err(err)?,
        angular: parse_angle(angular).map_err(err)?,
    })
}

pub(crate) fn depth_noise(text: &str) -> Result<DepthNoise> {
    if text.trim() == "0" {
        return Ok(DepthNoise::NONE);
    }
    let Some((sigma, depth)) = text.split_once('@') else {
        bail!("--depth-noise `{text}`: give a standard deviation at a depth, e.g. 0.1mm@0.5m, or 0");
    };
    let err = |e: String| anyhow::anyhow!("--depth-noise {e}");
    let noise = DepthNoise {
        sigma: parse_length(sigma).map_err(err)?,
        at_depth: parse_length(depth).map_err(err)?,
    };
    noise
        .validate()
        .map_err(|e| anyhow::anyhow!("--depth-noise `{text}`: {e}"))?;
    Ok(noise)
}

pub fn run(args: &ScanArgs) -> Result<()> {
    if args.subsample == 0 {
        bail!("--subsample 0: give 1 (every pixel) or more");
    }
    let simulation = Simulation {
        subsample: args.subsample,
        depth_noise: depth_noise(&args.depth_noise)?,
        joint_error: joint_error(&args.joint_sigma)?,
        background: !args.no_background,
        seed: args.seed,
        warp: args.warp,
    };
    let plan = PlanFile::read(&args.plan)?;
    let scene = scene_of_plan(&plan, args.mesh.as_deref(), args.cell.as_deref())?;
    let start = Instant::now();
    let scans = scan_plan(&scene, &plan, &simulation, &Bars::on_terminal())?;
    let seconds = start.elapsed().as_secs_f64();
    let mut files: Vec<(String, Vec<u8>)> = scans
        .scans
        .iter()
        .map(|s| {
            let comment = format!(
                "viewplan scan: step {} of {}, camera frame, metres",
                s.entry.step,
                plan.path.display()
            );
            (s.entry.file.clone(), s.cloud.to_binary_ply(&comment))
        })
        .collect();
    files.push(("scans.json".into(), serde_json::to_vec_pretty(&scans.file)?));
    write_dir_atomically(&args.out, &files)?;
    let points: usize = scans.scans.iter().map(|s| s.cloud.len()).sum();
    let part: usize = scans.scans.iter().map(|s| s.cloud.part_points()).sum();
    let pct = |n: usize| 100.0 * n as f64 / scans.inspectable.max(1) as f64;
    println!(
        "scanned {} poses in {seconds:.2} s: {points} points ({part} on the part, {} background), {:.0} points/s",
        scans.scans.len(),
        points - part,
        points as f64 / seconds.max(1e-9)
    );
    println!(
        "faces with a point: {} of {} inspectable ({:.2} %); the plan's predicate sees {} ({:.2} %) from the commanded poses",
        scans.faces_with_points,
        scans.inspectable,
        pct(scans.faces_with_points),
        scans.faces_predicted,
        pct(scans.faces_predicted)
    );
    println!("wrote {}/{{scans.json, scan-NNN.ply}}", args.out.display());
    Ok(())
}
