//! `viewplan export`: a plan as a program or trajectory a cell runs (design §8b).

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};
use viewplan::export::{cell_of, export, ExportFormat, ExportOptions, PlanFile};
use viewplan::output::write_atomic;

#[derive(Clone, Copy, ValueEnum)]
pub enum FormatArg {
    /// ROS 2 trajectory_msgs/msg/JointTrajectory (YAML), for a FollowJointTrajectory goal.
    JointTrajectory,
    /// One row per point: time, step, joint values (degrees, metres), camera pose.
    Csv,
    /// A UR program (6-joint arm): movej per point, capture or sleep at each pose.
    Urscript,
    /// An ABB RAPID module (6-axis arm): MoveAbsJ per point, WaitTime at each pose.
    Rapid,
}

#[derive(Args)]
pub struct ExportArgs {
    /// plan.json written by `viewplan plan`.
    plan: PathBuf,
    #[arg(long, value_enum)]
    format: FormatArg,
    /// Output file (written atomically: a failed export leaves no partial file).
    #[arg(long)]
    out: PathBuf,
    /// The cell file the plan was made in, when the path plan.json records has moved.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// URScript: statement that triggers the sensor at each pose after the settle time
    /// (e.g. 'zivid_capture()'); without it the program sleeps the whole dwell.
    #[arg(long)]
    capture: Option<String>,
}

pub fn run(args: &ExportArgs) -> Result<()> {
    let plan = PlanFile::read(&args.plan)?;
    let cell = cell_of(&plan, args.cell.as_deref())?;
    let format = match args.format {
        FormatArg::JointTrajectory => ExportFormat::JointTrajectory,
        FormatArg::Csv => ExportFormat::Csv,
        FormatArg::Urscript => ExportFormat::Urscript,
        FormatArg::Rapid => ExportFormat::Rapid,
    };
    let text = export(
        &plan,
        &cell,
        format,
        &ExportOptions {
            capture: args.capture.clone(),
        },
    )?;
    write_atomic(&args.out, text.as_bytes())?;
    println!(
        "wrote {} ({}, {} poses, {} moves)",
        args.out.display(),
        format.name(),
        plan.poses.len(),
        plan.moves.len()
    );
    Ok(())
}
