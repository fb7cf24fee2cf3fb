//! `viewplan bench table1`: the paper's Table I (design §9) — every manifest object × BC, WS,
//! BO and the global method (and WS with many configurations, BO with a partial cover, the
//! frontier) × seeds, in parallel, each run through the same pipeline as `viewplan plan` —
//! and each object's coverage ceiling in the default cell.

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

/// The methods of the table: the paper's three, the global method, and WS with many
/// candidates (Sec. IV-A).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TableMethod {
    Bc,
    Ws,
    Bo,
    Global,
    /// The frontier: the exact partial cover over this many random collision-free
    /// configurations at the coverage the global plan of the same seed reached.
    Frontier(usize),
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
            TableMethod::Global => f.write_str("global"),
            TableMethod::Frontier(n) => write!(f, "frontier-{n}"),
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

/// Which of the four main columns (the paper's three methods and the global one) to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MainColumns {
    pub bc: bool,
    pub ws: bool,
    pub bo: bool,
    pub global: bool,
}

/// Options of the Table I harness.
#[derive(Clone, Copy, Debug)]
pub struct TableOptions {
    pub runs: usize,
    /// The main columns to run (the extra ones have their own options below).
    pub columns: MainColumns,
    /// Random collision-free configurations for the cell's coverage ceiling (0: skip).
    pub ceiling_samples: usize,
    /// WS with this many configurations as an extra column (0: skip).
    pub ws_many: usize,
    pub bo_iterations: usize,
    /// BO's GP refit interval (`BoOptions::refit_every`).
    pub bo_refit_every: usize,
    pub cover_time_limit: f64,
    /// An extra BO column with the partial cover at this target share (e.g. 0.995).
    pub coverage_target: Option<f64>,
    /// BO probes the best bounded IK fit after the BC point (false: the paper's start only).
    pub probe_bounded_fit: bool,
    /// The frontier column's number of configurations (0: skip).
    pub frontier: usize,
}

/// The same plan `viewplan plan` makes with these settings (`frontier_target`: the coverage
/// share a frontier run must reach).
pub fn table_plan(
    surface: &Surface,
    ipcs: usize,
    method: TableMethod,
    seed: u64,
    opts: &TableOptions,
    frontier_target: Option<f64>,
) -> Result<Plan> {
    let inputs = PlanInputs {
        surface: surface.clone(),
        sensor: Sensor::default(),
        cell: Cell::default_stage(),
    };
    let options = plan_options(ipcs, method, seed, opts, frontier_target);
    Ok(run(inputs, &options, &Quiet)?)
}

/// The options of one run of the table: `viewplan plan`'s, with these settings.
fn plan_options(
    ipcs: usize,
    method: TableMethod,
    seed: u64,
    opts: &TableOptions,
    frontier_target: Option<f64>,
) -> PlanOptions {
    let (m, ws_count) = match method {
        TableMethod::Bc => (Method::Bc, None),
        TableMethod::Ws => (Method::Ws, None),
        TableMethod::Bo => (Method::Bo, None),
        TableMethod::Global => (Method::Global, None),
        TableMethod::Frontier(n) => (Method::Ws, Some(n)),
        TableMethod::WsMany(n) => (Method::Ws, Some(n)),
        TableMethod::BoTarget(_) => (Method::Bo, None),
    };
    PlanOptions {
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
                refit_every: opts.bo_refit_every,
                ..Default::default()
            },
            ..Default::default()
        },
        cover: CoverOptions {
            time_limit: opts.cover_time_limit,
            exact: true,
            coverage_target: match method {
                TableMethod::BoTarget(permille) => Some(permille as f64 / 1000.0),
                TableMethod::Frontier(_) => frontier_target,
                _ => None,
            },
        },
        // The table has its own ceiling column.
        reachable: None,
        global: Default::default(),
        execution: Default::default(),
    }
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

/// The table's columns: those of the paper's three methods and the global one that `columns`
/// asks for, then WS with `ws_many` configurations (if not 0), BO with the partial cover at
/// `coverage_target` (if given) and the frontier over `frontier` configurations (if not 0).
pub fn table_methods(
    columns: MainColumns,
    ws_many: usize,
    coverage_target: Option<f64>,
    frontier: usize,
) -> Vec<TableMethod> {
    let main = [
        (columns.bc, TableMethod::Bc),
        (columns.ws, TableMethod::Ws),
        (columns.bo, TableMethod::Bo),
        (columns.global, TableMethod::Global),
    ];
    let mut methods: Vec<TableMethod> = main.iter().filter(|(on, _)| *on).map(|(_, m)| *m).collect();
    if ws_many > 0 {
        methods.push(TableMethod::WsMany(ws_many));
    }
    if let Some(t) = coverage_target {
        methods.push(TableMethod::BoTarget((t * 1000.0).round() as u32));
    }
    if frontier > 0 {
        methods.push(TableMethod::Frontier(frontier));
    }
    methods
}

/// Table I: every run and the per-object ceilings.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Table1 {
    pub runs: Vec<TableRun>,
    pub ceilings: Vec<(String, Option<Coverage>)>,
    pub objects: Vec<(String, usize)>,
    /// The columns, in the table's order.
    pub methods: Vec<TableMethod>,
    pub options_runs: usize,
    pub ceiling_samples: usize,
    pub ws_many: usize,
    pub coverage_target: Option<f64>,
    pub frontier: usize,
    pub seconds: f64,
}

/// Runs the table: every object × method × seed `0..runs` (in parallel), and the ceilings.
pub fn table1(
    objects: &[(ManifestObject, Surface)],
    opts: &TableOptions,
    progress: &dyn Progress,
) -> Result<Table1> {
    let t0 = Instant::now();
    if opts.frontier > 0 && !opts.columns.global {
        anyhow::bail!(
            "the frontier column reaches the coverage of the global column's plans: keep `global` in --methods, or leave out --frontier"
        );
    }
    let methods = table_methods(opts.columns, opts.ws_many, opts.coverage_target, opts.frontier);
    // Every run's options checked before any run starts, as `plan` checks its own.
    for (obj, _) in objects {
        for &m in &methods {
            plan_options(obj.ipcs, m, 0, opts, None).validate(&Sensor::default())?;
        }
    }
    let job_list = |frontier: bool| {
        let mut jobs: Vec<(usize, TableMethod, u64)> = Vec::new();
        for o in 0..objects.len() {
            for &m in &methods {
                if matches!(m, TableMethod::Frontier(_)) == frontier {
                    for seed in 0..opts.runs as u64 {
                        jobs.push((o, m, seed));
                    }
                }
            }
        }
        jobs
    };
    let (jobs, frontier_jobs) = (job_list(false), job_list(true));
    let ceiling_jobs = if opts.ceiling_samples > 0 {
        objects.len()
    } else {
        0
    };
    progress.start(
        "table I runs",
        (jobs.len() + frontier_jobs.len() + ceiling_jobs) as u64,
    );
    let one_run = |&(o, method, seed): &(usize, TableMethod, u64), target: Option<f64>| {
        let (obj, surface) = &objects[o];
        let plan = table_plan(surface, obj.ipcs, method, seed, opts, target)?;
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
    };
    let mut runs: Vec<TableRun> = jobs
        .par_iter()
        .map(|job| one_run(job, None))
        .collect::<Result<_>>()?;
    // The frontier reaches what the global plan of the same object and seed reached.
    let frontier: Vec<TableRun> = frontier_jobs
        .par_iter()
        .map(|job| {
            let global = runs
                .iter()
                .find(|r| {
                    r.object == objects[job.0].0.name && r.method == TableMethod::Global && r.seed == job.2
                })
                .map(|r| r.coverage_count);
            one_run(job, global)
        })
        .collect::<Result<_>>()?;
    runs.extend(frontier);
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
        methods,
        options_runs: opts.runs,
        ceiling_samples: opts.ceiling_samples,
        ws_many: opts.ws_many,
        coverage_target: opts.coverage_target,
        frontier: opts.frontier,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
