//! `viewplan candidates`: the candidate poses and which the robot reaches.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use viewplan::feasibility::Reason;
use viewplan::output::{write_json_atomic, CandidatesReport};
use viewplan::pipeline::check_candidates;
use viewplan::refine::RefineOptions;

use crate::args::{MeshArgs, PlanningArgs};

#[derive(Args)]
pub struct CandidatesArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    /// Write candidates, IK solutions and feasibility as JSON here (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &CandidatesArgs) -> Result<()> {
    let options = args.planning.options(RefineOptions::default());
    let checked = check_candidates(args.planning.inputs(&args.mesh)?, &options)?;
    let set = &checked.set;
    let scene = &checked.scene;
    println!(
        "{}: {} faces ({} inspectable); cell `{}` ({:?}); seed {}",
        scene.surface.source.path,
        scene.surface.face_count(),
        scene.inspectable.count,
        scene.model.cell.name,
        scene.model.cell.setup,
        checked.seed
    );
    println!("#IPCs: {}", checked.candidates.len());
    println!("|Φ| feasible:   {}", set.feasible.len());
    println!("|Υ| unfeasible: {}", set.unfeasible.len());
    for r in Reason::ALL {
        println!("    {:<20} {}", r.name(), set.count(r));
    }
    let cov = checked.feasible_coverage();
    println!(
        "coverage of Φ alone: {:.2} % by count ({} of {} faces), {:.2} % by area",
        100.0 * cov.count,
        cov.faces,
        scene.inspectable.count,
        100.0 * cov.area
    );
    let t = &checked.times;
    println!(
        "time: setup {:.2} s, candidates {:.2} s, feasibility {:.2} s",
        t.setup, t.candidates, t.feasibility
    );
    if let Some(out) = &args.out {
        write_json_atomic(out, &CandidatesReport::new(&checked))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
