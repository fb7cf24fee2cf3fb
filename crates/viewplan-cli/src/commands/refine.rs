//! `viewplan refine`: refines the unfeasible candidates; coverage before and after.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use viewplan::output::{write_json_atomic, RefineReport};
use viewplan::pipeline::check_candidates;
use viewplan::refine::{refine, Method};

use crate::args::{MeshArgs, PlanningArgs, RefineMethodArgs};

#[derive(Args)]
pub struct RefineArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    #[command(flatten)]
    refine: RefineMethodArgs,
    /// Write the refined configurations with their camera_in_object poses as JSON (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &RefineArgs) -> Result<()> {
    let opts = args.refine.options(args.planning.seed);
    opts.validate()?;
    let checked = check_candidates(args.planning.inputs(&args.mesh)?, &args.planning.options(opts))?;
    let scene = &checked.scene;
    let set = &checked.set;
    let before = checked.feasible_coverage();
    let r = refine(scene, set, &opts, &|| {});
    let after = r.coverage(&scene.inspectable);
    println!(
        "{}: {} faces ({} inspectable); method {}",
        scene.surface.source.path,
        scene.surface.face_count(),
        scene.inspectable.count,
        r.method
    );
    println!(
        "#IPCs {}, |Φ| {}, |Υ| {}",
        checked.candidates.len(),
        set.feasible.len(),
        set.unfeasible.len()
    );
    println!(
        "before: |Φ| = {:>4}, coverage {:.2} % by count, {:.2} % by area",
        set.feasible.len(),
        100.0 * before.count,
        100.0 * before.area
    );
    println!(
        "after:  |Φ| = {:>4}, coverage {:.2} % by count, {:.2} % by area",
        r.pool.len(),
        100.0 * after.count,
        100.0 * after.area
    );
    if r.dropped > 0 {
        let why = if r.method == Method::Bo {
            ", no collision-free point found"
        } else {
            " after clamping"
        };
        println!("dropped: {} (colliding{why})", r.dropped);
    }
    if r.method == Method::Ws {
        println!(
            "drawn: {} configurations for {} collision-free",
            r.ws_draws,
            r.pool.len()
        );
    }
    let n = r.refined.len().max(1) as f64;
    println!(
        "refinement: {:.2} s, {} objective evaluations ({:.2} s per refined pose)",
        r.seconds,
        r.objective_evaluations,
        r.seconds / n
    );
    if let Some(out) = &args.out {
        write_json_atomic(out, &RefineReport::new(&checked, &r))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
