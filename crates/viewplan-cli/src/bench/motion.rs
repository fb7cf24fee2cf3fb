//! `bench motion`: the move stage of a plan on its own — the tour's moves checked, planned
//! around obstacles and timed (design §8b) — for the poses of a plan.json, with the part
//! and cell given as for `plan`. Prints what the stage did and how long it took.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use viewplan::cell::CellModel;
use viewplan::motion::{plan_executable_tour, ExecutionOptions, MoveKind};

use crate::args::MeshArgs;

pub fn run(mesh: &MeshArgs, cell: &Option<std::path::PathBuf>, plan: &Path, threads: &[usize]) -> Result<()> {
    let surface = mesh.load()?;
    let cell = match cell {
        Some(p) => viewplan::cell::Cell::from_toml_file(p)?,
        None => viewplan::cell::Cell::default_stage(),
    };
    let model = CellModel::new(cell, &surface)?;
    let text = std::fs::read_to_string(plan).with_context(|| format!("{}", plan.display()))?;
    let doc: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}", plan.display()))?;
    let configs: Vec<Vec<f64>> = doc["poses"]
        .as_array()
        .context("plan.json has no poses")?
        .iter()
        .map(|p| serde_json::from_value(p["q"].clone()))
        .collect::<Result<_, _>>()?;
    println!(
        "{} poses of {}, cell `{}`",
        configs.len(),
        plan.display(),
        model.cell.name
    );
    println!("| threads | seconds | configurations checked | pairs | rounds | straight | planned | blocked | tour s |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for &t in threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
        let start = Instant::now();
        let (tour, moves) =
            pool.install(|| plan_executable_tour(&model, &configs, &ExecutionOptions::default()));
        let secs = start.elapsed().as_secs_f64();
        let (s, p, b) = moves.counts();
        println!(
            "| {t} | {secs:.2} | {} | {} | {} | {s} | {p} | {b} | {:.1} |",
            moves.configurations_checked, moves.pairs_checked, moves.rounds, tour.time
        );
        for m in moves.moves.iter().filter(|m| m.kind != MoveKind::Straight) {
            println!(
                "    {:?}: {} via-points, {:.2} s; the straight move hits {:?}",
                m.kind,
                m.via_points().len(),
                m.duration(),
                m.straight_collision
            );
        }
    }
    Ok(())
}
