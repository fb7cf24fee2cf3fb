//! `viewplan bench table1`: the paper's Table I (design §9) — every manifest object × BC, WS,
//! BO (and WS with many configurations, BO with a partial cover) × seeds, in parallel, each
//! run through the same pipeline as `viewplan plan` — and each object's coverage ceiling in
//! the default cell.

use std::time::Instant;

use anyhow::Result;
use rayon::prelude::*;
use viewplan::cell::Cell;
use viewplan::cover::{CoverOptions, CoverStatus};
use viewplan::optim::BoOptions;
use viewplan::pipeline::{run, Plan, PlanInputs, PlanOptions, Progress, Quiet, StageTimes};
use viewplan::refine::{ws, Method, RefineOptions};
use viewplan::scene::Scene;
use viewplan::sensor::Sensor;
use viewplan::surface::Surface;
use viewplan::visibility::Coverage;

use super::manifest::ManifestObject;

/// The methods of the table: the paper's three, and WS with many candidates (Sec. IV-A).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TableMethod {
    Bc,
    Ws,
    Bo,
    /// WS with this many configurations.
    WsMany(usize),
    /// BO with the partial cover: the fewest poses reaching this coverage (‰).
    BoTarget(u32),
}

impl std::fmt::Display for TableMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TableMethod::Bc => f.write_str("BC"),
            TableMethod::Ws => f.write_str("WS"),
            TableMethod::Bo => f.write_str("BO"),
            TableMethod::WsMany(n) => write!(f, "WS-{n}"),
            TableMethod::BoTarget(p) => write!(f, "BO-{}%", *p as f64 / 10.0),
        }
    }
}

/// One plan of the table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TableRun {
    pub object: String,
    pub method: TableMethod,
    pub seed: u64,
    pub ipcs: usize,
    pub unfeasible: usize,
    pub ofips: usize,
    pub coverage_count: f64,
    pub coverage_area: f64,
    pub ilp_status: CoverStatus,
    pub ilp_gap: f64,
    pub tour_time: f64,
    pub times: StageTimes,
}

/// Options of the Table I harness.
#[derive(Clone, Copy, Debug)]
pub struct TableOptions {
    pub runs: usize,
    /// Random collision-free configurations for the cell's coverage ceiling (0: skip).
    pub ceiling_samples: usize,
    /// WS with this many configurations as an extra column (0: skip).
    pub ws_many: usize,
    pub bo_iterations: usize,
    pub cover_time_limit: f64,
    /// An extra BO column with the partial cover at this target share (e.g. 0.995).
    pub coverage_target: Option<f64>,
    /// BO probes the best bounded IK fit after the BC point (false: the paper's start only).
    pub probe_bounded_fit: bool,
}

/// The same plan `viewplan plan` makes with these settings.
pub fn table_plan(
    surface: &Surface,
    ipcs: usize,
    method: TableMethod,
    seed: u64,
    opts: &TableOptions,
) -> Result<Plan> {
    let (m, ws_count) = match method {
        TableMethod::Bc => (Method::Bc, None),
        TableMethod::Ws => (Method::Ws, None),
        TableMethod::Bo => (Method::Bo, None),
        TableMethod::WsMany(n) => (Method::Ws, Some(n)),
        TableMethod::BoTarget(_) => (Method::Bo, None),
    };
    let inputs = PlanInputs {
        surface: surface.clone(),
        sensor: Sensor::default(),
        cell: Cell::default_stage(),
    };
    let options = PlanOptions {
        ipcs,
        seed,
        standoff: None,
        refine: RefineOptions {
            method: m,
            ws_count,
            seed,
            probe_bounded_fit: opts.probe_bounded_fit,
            bo: BoOptions {
                iterations: opts.bo_iterations,
                ..Default::default()
            },
            ..Default::default()
        },
        cover: CoverOptions {
            time_limit: opts.cover_time_limit,
            exact: true,
            coverage_target: match method {
                TableMethod::BoTarget(permille) => Some(permille as f64 / 1000.0),
                _ => None,
            },
        },
        // The table has its own ceiling column.
        reachable: None,
    };
    Ok(run(inputs, &options, &Quiet)?)
}

/// The cell's coverage ceiling: union coverage of `samples` random collision-free
/// configurations of the default cell (seeded).
pub fn coverage_ceiling(surface: &Surface, samples: usize, seed: u64) -> Result<Coverage> {
    let scene = Scene::new(surface.clone(), Sensor::default(), Cell::default_stage())?;
    let opts = RefineOptions {
        method: Method::Ws,
        ws_count: Some(samples),
        seed,
        ..Default::default()
    };
    Ok(ws::refine(&scene, samples, &opts).coverage(&scene.inspectable))
}

/// The table's columns: the paper's three methods, then WS with `ws_many` configurations (if
/// not 0) and BO with the partial cover at `coverage_target` (if given).
pub fn table_methods(ws_many: usize, coverage_target: Option<f64>) -> Vec<TableMethod> {
    let mut methods = vec![TableMethod::Bc, TableMethod::Ws, TableMethod::Bo];
    if ws_many > 0 {
        methods.push(TableMethod::WsMany(ws_many));
    }
    if let Some(t) = coverage_target {
        methods.push(TableMethod::BoTarget((t * 1000.0).round() as u32));
    }
    methods
}

/// Table I: every run and the per-object ceilings.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Table1 {
    pub runs: Vec<TableRun>,
    pub ceilings: Vec<(String, Option<Coverage>)>,
    pub objects: Vec<(String, usize)>,
    pub options_runs: usize,
    pub ceiling_samples: usize,
    pub ws_many: usize,
    pub coverage_target: Option<f64>,
    pub seconds: f64,
}

/// Runs the table: every object × method × seed `0..runs` (in parallel), and the ceilings.
pub fn table1(
    objects: &[(ManifestObject, Surface)],
    opts: &TableOptions,
    progress: &dyn Progress,
) -> Result<Table1> {
    let t0 = Instant::now();
    let methods = table_methods(opts.ws_many, opts.coverage_target);
    let mut jobs: Vec<(usize, TableMethod, u64)> = Vec::new();
    for o in 0..objects.len() {
        for &m in &methods {
            for seed in 0..opts.runs as u64 {
                jobs.push((o, m, seed));
            }
        }
    }
    let ceiling_jobs = if opts.ceiling_samples > 0 {
        objects.len()
    } else {
        0
    };
    progress.start("table I runs", (jobs.len() + ceiling_jobs) as u64);
    let runs: Vec<TableRun> = jobs
        .par_iter()
        .map(|&(o, method, seed)| {
            let (obj, surface) = &objects[o];
            let plan = table_plan(surface, obj.ipcs, method, seed, opts)?;
            let cov = plan.coverage();
            progress.step();
            Ok(TableRun {
                object: obj.name.clone(),
                method,
                seed,
                ipcs: obj.ipcs,
                unfeasible: plan.candidates.set.unfeasible.len(),
                ofips: plan.visiting_order.len(),
                coverage_count: cov.count,
                coverage_area: cov.area,
                ilp_status: plan.cover.status,
                ilp_gap: plan.cover.gap,
                tour_time: plan.tour.time,
                times: plan.times.clone(),
            })
        })
        .collect::<Result<_>>()?;
    let ceilings = objects
        .par_iter()
        .map(|(obj, surface)| {
            let c = if opts.ceiling_samples > 0 {
                let c = coverage_ceiling(surface, opts.ceiling_samples, 0)?;
                progress.step();
                Some(c)
            } else {
                None
            };
            Ok((obj.name.clone(), c))
        })
        .collect::<Result<_>>()?;
    progress.finish();
    Ok(Table1 {
        runs,
        ceilings,
        objects: objects.iter().map(|(o, _)| (o.name.clone(), o.ipcs)).collect(),
        options_runs: opts.runs,
        ceiling_samples: opts.ceiling_samples,
        ws_many: opts.ws_many,
        coverage_target: opts.coverage_target,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
