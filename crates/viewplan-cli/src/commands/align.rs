//! `viewplan align`: a plan's scans aligned and merged (design §8b) — FK pre-alignment,
//! silhouette masking, robust point-to-plane ICP against the model, the merged cloud and its
//! measured coverage.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, ValueEnum};
use viewplan::acquisition::{read_scans, scene_of_plan};
use viewplan::alignment::{
    align_scans, alignment_report, check_scans_match_plan, AlignOptions, Correction,
    DEFAULT_POSITIONING_ERROR,
};
use viewplan::export::PlanFile;
use viewplan::output::atomic::write_dir_atomically;

use crate::args::parse_length;
use crate::commands::scan::joint_error;
use crate::progress::Bars;

#[derive(Args)]
pub struct AlignArgs {
    /// Folder with scans.json and its clouds (from `viewplan scan`, or a real sensor's:
    /// docs/acquisition.md).
    scans: PathBuf,
    /// plan.json the scans were taken for.
    #[arg(long)]
    plan: PathBuf,
    /// Output folder: merged.ply (object frame, metres), alignment.json and report.html (the
    /// merged cloud before and after ICP).
    #[arg(long)]
    out: PathBuf,
    /// What ICP corrects: the joint values the stage reached (a MAP estimate with the
    /// positioning error of --joint-sigma as prior), or a free rigid correction of the camera
    /// pose (for errors outside the joints, such as the hand-eye calibration's).
    #[arg(long, value_enum, default_value_t = CorrectionArg::Joints)]
    correct: CorrectionArg,
    /// The stage's positioning error per joint (standard deviations, prismatic and revolute),
    /// e.g. 0.5mm,0.2deg [default: the simulation's in scans.json, else 0.5mm,0.2deg].
    #[arg(long)]
    joint_sigma: Option<String>,
    /// Widening of the part's silhouette for the pose error before masking, e.g. 3mm.
    #[arg(long, default_value = "3mm", value_parser = parse_length)]
    margin: f64,
    /// Voxel size of the merged cloud.
    #[arg(long, default_value = "0.5mm", value_parser = parse_length)]
    voxel: f64,
    /// A face counts as measured with an aligned point within this distance.
    #[arg(long, default_value = "0.5mm", value_parser = parse_length)]
    tolerance: f64,
    /// Leave each scan where ICP against the model alone put it: no multi-view step (the
    /// scans refined together against the model and one another).
    #[arg(long)]
    no_multi_view: bool,
    /// The part's mesh, when the path plan.json records has moved.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// The cell file the plan was made in, when the path plan.json records has moved.
    #[arg(long)]
    cell: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum CorrectionArg {
    Joints,
    Rigid,
}

pub fn run(args: &AlignArgs) -> Result<()> {
    if args.voxel <= 0.0 {
        anyhow::bail!("--voxel 0: give a size above zero, e.g. 0.5mm");
    }
    let plan = PlanFile::read(&args.plan)?;
    let scene = scene_of_plan(&plan, args.mesh.as_deref(), args.cell.as_deref())?;
    let (scans, clouds) = read_scans(&args.scans)?;
    check_scans_match_plan(&scans, &plan, &scene)?;
    let correction = match args.correct {
        CorrectionArg::Rigid => Correction::Rigid,
        CorrectionArg::Joints => Correction::Joints(match (&args.joint_sigma, &scans.simulated) {
            (Some(text), _) => joint_error(text)?,
            (None, Some(simulation)) => simulation.joint_error,
            (None, None) => DEFAULT_POSITIONING_ERROR,
        }),
    };
    if let Correction::Joints(e) = &correction {
        e.validate()
            .map_err(|problem| anyhow::anyhow!("--joint-sigma (or scans.json's simulation): {problem}"))?;
    }
    let options = AlignOptions {
        correction,
        margin: args.margin,
        voxel: args.voxel,
        tolerance: args.tolerance,
        ..AlignOptions::default()
    };
    let options = AlignOptions {
        multi_view: options.multi_view.filter(|_| !args.no_multi_view),
        ..options
    };
    let start = Instant::now();
    let aligned = align_scans(&scene, &scans, &clouds, &options, &Bars::on_terminal());
    let seconds = start.elapsed().as_secs_f64();

    println!(
        "step   points     kept  RMS before → after (µm)   FK error → aligned (mm, °)   predicted ±(mm, °)"
    );
    for s in &aligned.scans {
        let errors = match (s.error_fk, s.error_aligned) {
            (Some(a), Some(b)) => format!(
                "{:.3} {:.3} → {:.4} {:.4}",
                a.translation_m * 1e3,
                a.rotation_deg,
                b.translation_m * 1e3,
                b.rotation_deg
            ),
            _ => "(no true pose)".into(),
        };
        println!(
            "{:>4} {:>8} {:>8}  {:>9.1} → {:>7.1}   {errors}   ±{:.4} {:.4}",
            s.step,
            s.points,
            s.kept,
            s.rms_before * 1e6,
            s.rms_after * 1e6,
            s.predicted_error.translation_m * 1e3,
            s.predicted_error.rotation_deg
        );
        if s.inliers < 100 {
            eprintln!(
                "warning: scan of step {} has {} points on the part after masking: its pose stays where FK put it",
                s.step, s.inliers
            );
        }
    }
    if let Some(m) = &aligned.multi_view {
        println!("multi-view: {}", m.describe());
    }
    let pct = |n: usize| 100.0 * n as f64 / aligned.inspectable.max(1) as f64;
    println!(
        "aligned {} scans in {seconds:.2} s; merged cloud {} points at {:.2} mm voxels",
        aligned.scans.len(),
        aligned.merged.len(),
        args.voxel * 1e3
    );
    println!(
        "measured coverage: {} of {} inspectable faces ({:.2} %) have a point within {:.2} mm; the plan predicts {} ({:.2} %)",
        aligned.faces_measured,
        aligned.inspectable,
        pct(aligned.faces_measured),
        args.tolerance * 1e3,
        aligned.faces_predicted,
        pct(aligned.faces_predicted)
    );
    let report = serde_json::json!({
        "schema": "viewplan-alignment/1",
        "scans_folder": args.scans.display().to_string(),
        "plan": args.plan.display().to_string(),
        "options": {
            "correction": match options.correction {
                Correction::Joints(e) => serde_json::json!({ "joints": { "linear_m": e.linear, "angular_rad": e.angular } }),
                Correction::Rigid => serde_json::json!("rigid"),
            },
            "margin_m": options.margin, "voxel_m": options.voxel, "tolerance_m": options.tolerance,
            "sample_spacing_m": options.sample_spacing,
            "multi_view": options.multi_view.is_some(),
        },
        "multi_view": aligned.multi_view,
        "scans": aligned.scans,
        "merged": { "file": "merged.ply", "points": aligned.merged.len(), "frame": "object", "units": "m" },
        "coverage": {
            "inspectable": aligned.inspectable,
            "faces_measured": aligned.faces_measured,
            "faces_predicted": aligned.faces_predicted,
            "measured": aligned.faces_measured as f64 / aligned.inspectable.max(1) as f64,
            "predicted": aligned.faces_predicted as f64 / aligned.inspectable.max(1) as f64,
        },
        "seconds": seconds,
    });
    let title = match &plan.inputs.mesh {
        Some(m) => format!("{} (plan {})", m.path, args.plan.display()),
        None => format!("plan {}", args.plan.display()),
    };
    let files = [
        (
            "merged.ply",
            aligned
                .merged
                .to_binary_ply("viewplan align: merged cloud, object frame, metres"),
        ),
        ("alignment.json", serde_json::to_vec_pretty(&report)?),
        (
            "report.html",
            alignment_report(&scene, &aligned, &options, &title).into_bytes(),
        ),
    ];
    write_dir_atomically(&args.out, &files)?;
    println!(
        "wrote {}/{{merged.ply, alignment.json, report.html}}",
        args.out.display()
    );
    Ok(())
}
