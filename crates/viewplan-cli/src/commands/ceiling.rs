//! `viewplan ceiling`: the cell's reachable surface — what any plan in this cell can see —
//! and why the rest of the part is not reached.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use viewplan::output::write_json_atomic;
use viewplan::reachable::estimate;
use viewplan::scene::Scene;

use crate::args::{MeshArgs, PlanningArgs, ReachArgs};

#[derive(Args)]
pub struct CeilingArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    #[command(flatten)]
    reach: ReachArgs,
    /// Write the estimate as JSON here (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &CeilingArgs) -> Result<()> {
    let opts = args.reach.options(args.planning.seed);
    opts.validate()?;
    let inputs = args.planning.inputs(&args.mesh)?;
    let scene = Scene::new(inputs.surface, inputs.sensor, inputs.cell)?;
    let r = estimate(&scene, &opts);
    let c = r.coverage_of_part;
    println!(
        "{}: {} faces ({} inspectable); cell `{}`",
        scene.surface.source.path,
        scene.surface.face_count(),
        scene.inspectable.count,
        scene.model.cell.name
    );
    println!(
        "reachable surface: {:.2} % of the part by count ({} faces), {:.2} % by area",
        100.0 * c.count,
        c.faces,
        100.0 * c.area
    );
    println!(
        "from {} collision-free configurations ({} drawn) in {:.2} s; {}",
        r.samples,
        r.draws,
        r.seconds,
        if r.converged {
            "the last round added almost nothing"
        } else {
            "still growing when the budget ran out (raise --reach-max-samples)"
        }
    );
    let u = &r.unreachable;
    println!("not reached: {} faces", scene.inspectable.count - c.faces);
    for (body, n) in &u.blocked_by {
        println!("    blocked by {body:<20} {n}");
    }
    println!("    beyond the incidence limit  {}", u.beyond_incidence);
    println!("    seen from no sampled pose   {}", u.not_seen);
    if let Some(out) = &args.out {
        write_json_atomic(out, &r)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
