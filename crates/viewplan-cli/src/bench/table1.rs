//! `viewplan bench table1`: the paper's Table I (design §9) — every manifest object × BC, WS,
//! BO and the global method (and WS with many configurations, BO with a partial cover, the
//! frontier) × seeds, in parallel, each run through the same pipeline as `viewplan plan` —
//! and each object's coverage ceiling in the default cell. The runs of one object share its
//! scene, and those of one object and seed the check of its candidates.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use rayon::prelude::*;
use viewplan::cell::Cell;
use viewplan::cover::{CoverOptions, CoverStatus};
use viewplan::optim::BoOptions;
use viewplan::pipeline::{
    check_candidates_in, run_checked, CheckedCandidates, Plan, PlanOptions, Progress, Quiet, StageTimes,
};
use viewplan::refine::{ws, Method, RefineOptions};
use viewplan::scene::Scene;
use viewplan::sensor::Sensor;
use viewplan::surface::Surface;
use viewplan::visibility::Coverage;

use super::longest_first::run_longest_first;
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
/// share a frontier run must reach), on the check of its object's candidates for `seed`
/// (see [`check_for_seed`]).
pub fn table_plan(
    checked: &CheckedCandidates,
    method: TableMethod,
    opts: &TableOptions,
    frontier_target: Option<f64>,
) -> Result<Plan> {
    let options = plan_options(checked.ipcs, method, checked.seed, opts, frontier_target);
    Ok(run_checked(checked.clone(), &options, &Quiet)?)
}

/// The scene of one object in the table's cell and sensor, and the seconds it took to build.
pub fn table_scene(surface: &Surface) -> Result<(Arc<Scene>, f64)> {
    let t = Instant::now();
    let scene = Scene::new(surface.clone(), Sensor::default(), Cell::default_stage())?;
    Ok((Arc::new(scene), t.elapsed().as_secs_f64()))
}

/// The candidates of `seed` checked in `scene`: what every method's run of that seed starts
/// from (the methods differ only after this check). Its `setup` time is the scene's
/// `setup_seconds`, so every run's times add up to what the run would take alone.
pub fn check_for_seed(
    scene: &Arc<Scene>,
    setup_seconds: f64,
    ipcs: usize,
    seed: u64,
    opts: &TableOptions,
) -> Result<CheckedCandidates> {
    let mut checked = check_candidates_in(
        scene.clone(),
        &plan_options(ipcs, TableMethod::Bc, seed, opts, None),
    )?;
    checked.times.setup = setup_seconds;
    Ok(checked)
}

/// A rough cost of one run, to order them: by method (the global method's and the many-pose
/// pools' covers are the table's longest runs, then BO's refinement), then by faces × IPCs.
/// Only the order matters, never the result.
fn run_cost(method: TableMethod, faces: usize, ipcs: usize) -> f64 {
    let class = match method {
        TableMethod::Global => 3.0,
        TableMethod::WsMany(_) | TableMethod::Frontier(_) => 2.0,
        TableMethod::Bo | TableMethod::BoTarget(_) => 1.0,
        TableMethod::Bc | TableMethod::Ws => 0.0,
    };
    // Below 1e12 faces × IPCs the class decides first.
    class * 1e12 + (faces * ipcs) as f64
}

/// A rough cost of one object's ceiling of `samples` configurations, on the scale of
/// [`run_cost`]: with the BO runs, before BC's and WS's (the rabbit's, 2 000 samples, takes
/// some 8 s on 2 cores; its BO runs 4-5 s, its WS-1000 runs 14-30 s).
fn ceiling_cost(faces: usize, samples: usize) -> f64 {
    1e12 + (faces * samples / 20) as f64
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
pub fn coverage_ceiling(scene: &Scene, samples: usize, seed: u64) -> Coverage {
    let opts = RefineOptions {
        method: Method::Ws,
        ws_count: Some(samples),
        seed,
        ..Default::default()
    };
    ws::refine(scene, samples, &opts).coverage(&scene.inspectable)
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
    // The runs of one object share its scene (whose clear cones, once one run has proved
    // them, spare the others their proofs), and the runs of one object and seed (one per
    // method) share the check of its candidates: the same candidates, `Φ` and `Υ` for every
    // method, as in the paper's table. The answers are the same as from a scene and a check
    // of each run's own; with the queue below, the four columns took 140 s against 169 s on
    // 2 cores (docs/BENCHMARKS.md, Table I).
    let scenes: Vec<(Arc<Scene>, f64)> = objects
        .par_iter()
        .map(|(_, surface)| table_scene(surface))
        .collect::<Result<_>>()?;
    let seeds = opts.runs as u64;
    let check_keys: Vec<(usize, u64)> = (0..objects.len())
        .flat_map(|o| (0..seeds).map(move |seed| (o, seed)))
        .collect();
    let checks: Vec<CheckedCandidates> = check_keys
        .par_iter()
        .map(|&(o, seed)| {
            let (scene, setup) = &scenes[o];
            check_for_seed(scene, *setup, objects[o].0.ipcs, seed, opts)
        })
        .collect::<Result<_>>()?;
    let one_run = |&(o, method, seed): &(usize, TableMethod, u64), target: Option<f64>| {
        let obj = &objects[o].0;
        let plan = table_plan(&checks[o * opts.runs + seed as usize], method, opts, target)?;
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
    // The runs and the ceilings from one queue, the costliest first, so that no thread is
    // left with a row of long ones at the end (the rabbit's ceiling alone took the last 10 s
    // when the ceilings ran after the runs).
    enum Job {
        Run((usize, TableMethod, u64)),
        Ceiling(usize),
    }
    enum Done {
        Run(Result<TableRun>),
        Ceiling(usize, Coverage),
    }
    let queue: Vec<Job> = jobs
        .iter()
        .map(|&j| Job::Run(j))
        .chain((0..ceiling_jobs).map(Job::Ceiling))
        .collect();
    let cost = |job: &Job| match *job {
        Job::Run((o, method, _)) => run_cost(method, objects[o].1.face_count(), objects[o].0.ipcs),
        Job::Ceiling(o) => ceiling_cost(objects[o].1.face_count(), opts.ceiling_samples),
    };
    let done = run_longest_first(&queue, cost, |job| match *job {
        Job::Run(j) => Done::Run(one_run(&j, None)),
        Job::Ceiling(o) => {
            let c = coverage_ceiling(&scenes[o].0, opts.ceiling_samples, 0);
            progress.step();
            Done::Ceiling(o, c)
        }
    });
    let mut runs: Vec<TableRun> = Vec::with_capacity(jobs.len());
    let mut ceilings: Vec<(String, Option<Coverage>)> =
        objects.iter().map(|(o, _)| (o.name.clone(), None)).collect();
    for d in done {
        match d {
            Done::Run(r) => runs.push(r?),
            Done::Ceiling(o, c) => ceilings[o].1 = Some(c),
        }
    }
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
