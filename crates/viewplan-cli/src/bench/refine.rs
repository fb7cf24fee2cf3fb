//! `viewplan bench refine`: BO refinement on the benchmark mesh — per refined pose, per
//! objective evaluation, and the optimiser's own overhead.

use anyhow::Result;
use viewplan::cell::Cell;
use viewplan::optim::BoOptions;
use viewplan::pipeline::{check_candidates, PlanInputs, PlanOptions};
use viewplan::refine::{refine, Method, RefineOptions};
use viewplan::sensor::Sensor;

use super::data::rabbit_or_blob;

pub fn run(ipcs: usize, seed: u64, iterations: usize) -> Result<()> {
    let inputs = PlanInputs {
        surface: rabbit_or_blob()?,
        sensor: Sensor::default(),
        cell: Cell::default_stage(),
    };
    let opts = RefineOptions {
        method: Method::Bo,
        bo: BoOptions {
            iterations,
            ..Default::default()
        },
        seed,
        ..Default::default()
    };
    let options = PlanOptions {
        ipcs,
        seed,
        refine: opts,
        ..Default::default()
    };
    options.validate(&inputs.sensor)?;
    let checked = check_candidates(inputs, &options)?;
    let scene = &checked.scene;
    let r = refine(scene, &checked.set, &opts, &|| {});
    let n = r.refined.len().max(1) as f64;
    let evals = r.objective_evaluations.max(1) as f64;
    println!(
        "BO refinement: {} ({} faces), {} IPCs, |Υ| = {}, {} iterations per pose, {} threads",
        scene.surface.source.path,
        scene.surface.face_count(),
        ipcs,
        r.refined.len(),
        iterations,
        rayon::current_num_threads()
    );
    println!("total:                 {:.3} s", r.seconds);
    println!("per refined pose:      {:.3} s", r.seconds / n);
    println!(
        "per objective eval:    {:.2} ms ({} evaluations)",
        1e3 * r.objective_seconds / evals,
        r.objective_evaluations
    );
    println!(
        "optimiser overhead:    {:.3} s per pose (GP fits, EI search)",
        (r.seconds - r.objective_seconds) / n
    );
    let c = r.coverage(&scene.inspectable);
    println!(
        "coverage after BO:     {:.2} % by count, {:.2} % by area",
        100.0 * c.count,
        100.0 * c.area
    );
    Ok(())
}
