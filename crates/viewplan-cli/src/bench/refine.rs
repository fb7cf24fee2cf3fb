//! `viewplan bench refine`: BO refinement on the benchmark mesh — per refined pose, per
//! objective evaluation, and the optimiser's own overhead.

use anyhow::Result;
use viewplan::cell::Cell;
use viewplan::optim::BoOptions;
use viewplan::pipeline::{check_candidates, CheckedCandidates, PlanInputs, PlanOptions};
use viewplan::refine::{refine, Method, RefineOptions};
use viewplan::sensor::Sensor;

use super::data::rabbit_or_blob;

/// Refines the rabbit's unreachable candidates once per GP refit interval of `refit_every`,
/// one after the other on the same candidates, and prints each run's figures.
pub fn run(ipcs: usize, seed: u64, iterations: usize, refit_every: &[usize]) -> Result<()> {
    let surface = rabbit_or_blob()?;
    let inputs = || PlanInputs {
        surface: surface.clone(),
        sensor: Sensor::default(),
        cell: Cell::default_stage(),
    };
    let options_with = |refit_every: usize| {
        let refine = RefineOptions {
            method: Method::Bo,
            bo: BoOptions {
                iterations,
                refit_every,
                ..Default::default()
            },
            seed,
            ..Default::default()
        };
        PlanOptions {
            ipcs,
            seed,
            refine,
            ..Default::default()
        }
    };
    for &k in refit_every {
        options_with(k).validate(&Sensor::default())?;
    }
    for (i, &k) in refit_every.iter().enumerate() {
        if i > 0 {
            println!();
        }
        // A scene of its own for each run: the clear cones one run proves would otherwise
        // spare the next its proofs.
        let checked = check_candidates(inputs(), &options_with(k))?;
        report(&checked, &options_with(k).refine);
    }
    Ok(())
}

/// One refinement of `checked`'s unreachable candidates with `opts`, and its figures.
fn report(checked: &CheckedCandidates, opts: &RefineOptions) {
    let scene = &checked.scene;
    let r = refine(scene, &checked.set, opts, &|| {});
    let n = r.refined.len().max(1) as f64;
    let evals = r.objective_evaluations.max(1) as f64;
    println!(
        "BO refinement: {} ({} faces), {} IPCs, |Υ| = {}, {} iterations per pose, GP refit every {} step(s), {} threads",
        scene.surface.source.path,
        scene.surface.face_count(),
        checked.candidates.len(),
        r.refined.len(),
        opts.bo.iterations,
        opts.bo.refit_every,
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
}
