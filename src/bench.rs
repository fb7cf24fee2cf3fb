//! Benchmarks runnable by one command (`viewplan bench …`): they report throughput on this
//! machine rather than assert timings, which tests must not do.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::sensor::Sensor;
use crate::surface::{MeshOptions, Surface, Units, UpAxis};
use crate::visibility::{sphere_poses, Visibility};

/// The shared rabbit, where `../shared` is beside the working directory or the source tree.
pub fn shared_path(relative: &str) -> Option<PathBuf> {
    let candidates = [
        PathBuf::from("../shared").join(relative),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared")
            .join(relative),
    ];
    candidates.into_iter().find(|p| p.exists())
}

/// Peak resident memory of this process so far (Linux `VmHWM`), bytes.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One row of the visibility benchmark.
#[derive(Debug, Serialize)]
pub struct VisibilityBenchRow {
    pub poses: usize,
    pub threads: usize,
    pub seconds: f64,
    pub face_pose_pairs_per_second: f64,
    pub visible_pairs: usize,
}

/// The visibility benchmark's result.
#[derive(Debug, Serialize)]
pub struct VisibilityBench {
    pub mesh: String,
    pub faces: usize,
    pub bvh_build_seconds: f64,
    pub rows: Vec<VisibilityBenchRow>,
    pub peak_memory_bytes: Option<u64>,
}

/// Times the visibility matrix of `surface` for each pose count, at each thread count, with
/// poses spread on a sphere at the sensor's standoff. Each timing is the best of `repeats`.
pub fn visibility(
    surface: &Surface,
    sensor: &Sensor,
    pose_counts: &[usize],
    threads: &[usize],
    repeats: usize,
) -> VisibilityBench {
    let t0 = Instant::now();
    let vis = Visibility::new(surface, sensor);
    let bvh_build_seconds = t0.elapsed().as_secs_f64();
    let mut rows = Vec::new();
    for &n in pose_counts {
        let poses = sphere_poses(surface.bbox_center(), sensor.standoff(), n);
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("thread pool");
            let mut best = f64::INFINITY;
            let mut visible = 0;
            for _ in 0..repeats.max(1) {
                let start = Instant::now();
                let m = pool.install(|| vis.matrix(&poses, &[]));
                best = best.min(start.elapsed().as_secs_f64());
                visible = m.columns().iter().map(|c| c.count()).sum();
            }
            rows.push(VisibilityBenchRow {
                poses: n,
                threads: t,
                seconds: best,
                face_pose_pairs_per_second: (surface.face_count() * n) as f64 / best,
                visible_pairs: visible,
            });
        }
    }
    VisibilityBench {
        mesh: surface.source.path.clone(),
        faces: surface.face_count(),
        bvh_build_seconds,
        rows,
        peak_memory_bytes: peak_memory_bytes(),
    }
}

/// The benchmark mesh: the shared Stanford rabbit (69k faces, metres, +y up), or the built-in
/// dense blob (82k faces) where `../shared` is absent.
pub fn rabbit_or_blob() -> Result<Surface, crate::surface::MeshError> {
    match shared_path("meshes/classic/stanford_bunny.obj") {
        Some(p) => Surface::load_file(
            &p,
            &MeshOptions {
                units: Units::M,
                up: UpAxis::PosY,
                scale: 1.0,
            },
        ),
        None => {
            let raw = crate::parts::dense_blob(6);
            Surface::from_raw(
                raw,
                &MeshOptions::default(),
                "builtin:dense-blob".into(),
                String::new(),
            )
        }
    }
}

/// One object of a Table I manifest (`../shared/meshes/table1.toml`).
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestObject {
    pub name: String,
    /// Mesh file, relative to the manifest.
    pub file: Option<PathBuf>,
    /// Or a built-in example part.
    pub example: Option<String>,
    #[serde(default)]
    pub units: crate::surface::Units,
    #[serde(default = "default_up")]
    pub up: String,
    #[serde(default = "default_scale")]
    pub scale: f64,
    pub ipcs: usize,
}

fn default_up() -> String {
    "+z".into()
}
fn default_scale() -> f64 {
    1.0
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    object: Vec<ManifestObject>,
}

/// Reads a manifest; meshes are loaded (and so checked) here, each error naming the object.
pub fn read_manifest(path: &Path) -> anyhow::Result<Vec<(ManifestObject, Surface)>> {
    use anyhow::{anyhow, bail, Context};
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the manifest", path.display()))?;
    let m: Manifest =
        toml::from_str(&text).map_err(|e| anyhow!("{}: invalid manifest: {e}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for (k, o) in m.object.into_iter().enumerate() {
        let place = format!("{}: object[{k}] `{}`", path.display(), o.name);
        let up: UpAxis = o.up.parse().map_err(|e| anyhow!("{place}: up: {e}"))?;
        if o.ipcs == 0 {
            bail!("{place}: ipcs must be at least 1");
        }
        let input = match (&o.file, &o.example) {
            (Some(f), None) => crate::surface::MeshInput::File(dir.join(f)),
            (None, Some(e)) => crate::surface::MeshInput::Example(e.clone()),
            _ => bail!("{place}: give exactly one of `file` (relative to the manifest) or `example`"),
        };
        let s = Surface::load(
            &input,
            &MeshOptions {
                units: o.units,
                up,
                scale: o.scale,
            },
        )
        .map_err(|e| anyhow!("{place}: {e}"))?;
        out.push((o, s));
    }
    if out.is_empty() {
        bail!("{}: the manifest lists no [[object]]", path.display());
    }
    Ok(out)
}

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
    pub ilp_status: crate::cover::CoverStatus,
    pub ilp_gap: f64,
    pub tour_time: f64,
    pub times: crate::plan::PlanTimes,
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
) -> anyhow::Result<crate::plan::Plan> {
    use crate::refine::Method;
    let (m, ws_count) = match method {
        TableMethod::Bc => (Method::Bc, None),
        TableMethod::Ws => (Method::Ws, None),
        TableMethod::Bo => (Method::Bo, None),
        TableMethod::WsMany(n) => (Method::Ws, Some(n)),
        TableMethod::BoTarget(_) => (Method::Bo, None),
    };
    let inputs = crate::plan::PlanInputs {
        surface: surface.clone(),
        sensor: Sensor::default(),
        cell: crate::cell::Cell::default_stage(),
        ipcs,
        seed,
        standoff: None,
    };
    let options = crate::plan::PlanOptions {
        refine: crate::refine::RefineOptions {
            method: m,
            ws_count,
            seed,
            probe_bounded_fit: opts.probe_bounded_fit,
            bo: crate::bayesopt::BoOptions {
                iterations: opts.bo_iterations,
                ..Default::default()
            },
            ..Default::default()
        },
        cover: crate::cover::CoverOptions {
            time_limit: opts.cover_time_limit,
            exact: true,
            coverage_target: match method {
                TableMethod::BoTarget(permille) => Some(permille as f64 / 1000.0),
                _ => None,
            },
        },
    };
    crate::plan::run(inputs, &options, &crate::plan::Quiet)
}

/// The cell's coverage ceiling: union coverage of `samples` random collision-free
/// configurations of the default cell (seeded).
pub fn coverage_ceiling(
    surface: &Surface,
    samples: usize,
    seed: u64,
) -> anyhow::Result<crate::visibility::Coverage> {
    let inputs = crate::plan::PlanInputs {
        surface: surface.clone(),
        sensor: Sensor::default(),
        cell: crate::cell::Cell::default_stage(),
        ipcs: 1,
        seed,
        standoff: None,
    };
    let stage = crate::plan::candidates_and_feasibility(inputs)?;
    let opts = crate::refine::RefineOptions {
        method: crate::refine::Method::Ws,
        ws_count: Some(samples),
        seed,
        ..Default::default()
    };
    let r = crate::refine::refine(&stage, &opts);
    Ok(r.coverage(&stage.workspace.inspectable))
}

/// The paper's Table I (DESIGN.md §9): (#OFIPs, coverage %) for BC, WS, BO.
pub fn paper_row(object: &str) -> Option<[(f64, f64); 3]> {
    Some(match object {
        "parallelepiped" => [(10.0, 98.70), (8.0, 99.77), (6.0, 100.0)],
        "rabbit" => [(19.0, 60.75), (17.0, 95.02), (20.0, 99.52)],
        "bracket" => [(36.0, 55.92), (29.0, 97.55), (28.0, 99.60)],
        "gear" => [(18.0, 68.11), (20.0, 97.11), (21.0, 99.80)],
        "hirth" => [(9.0, 72.82), (8.0, 98.55), (7.0, 99.77)],
        _ => return None,
    })
}

/// Table I: every run and the per-object ceilings.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Table1 {
    pub runs: Vec<TableRun>,
    pub ceilings: Vec<(String, Option<crate::visibility::Coverage>)>,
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
    progress: &dyn crate::plan::Progress,
) -> anyhow::Result<Table1> {
    use rayon::prelude::*;
    let t0 = Instant::now();
    let mut methods = vec![TableMethod::Bc, TableMethod::Ws, TableMethod::Bo];
    if opts.ws_many > 0 {
        methods.push(TableMethod::WsMany(opts.ws_many));
    }
    if let Some(t) = opts.coverage_target {
        methods.push(TableMethod::BoTarget((t * 1000.0).round() as u32));
    }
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
                unfeasible: plan.stage.set.unfeasible.len(),
                ofips: plan.visiting_order.len(),
                coverage_count: cov.count,
                coverage_area: cov.area,
                ilp_status: plan.cover.status,
                ilp_gap: plan.cover.gap,
                tour_time: plan.tour.time,
                times: plan.times.clone(),
            })
        })
        .collect::<anyhow::Result<_>>()?;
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
        .collect::<anyhow::Result<_>>()?;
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

/// Mean of the runs of one object and method: (#OFIPs, coverage count %, area %, |Υ|,
/// tour s, total s, ILP statuses).
pub fn mean_of(
    t: &Table1,
    object: &str,
    method: TableMethod,
) -> Option<(f64, f64, f64, f64, f64, f64, String)> {
    let rs: Vec<&TableRun> = t
        .runs
        .iter()
        .filter(|r| r.object == object && r.method == method)
        .collect();
    if rs.is_empty() {
        return None;
    }
    let n = rs.len() as f64;
    let mean = |f: &dyn Fn(&TableRun) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / n;
    let mut statuses: Vec<String> = rs
        .iter()
        .map(|r| format!("{:?}", r.ilp_status).to_lowercase())
        .collect();
    statuses.sort();
    statuses.dedup();
    Some((
        mean(&|r| r.ofips as f64),
        mean(&|r| 100.0 * r.coverage_count),
        mean(&|r| 100.0 * r.coverage_area),
        mean(&|r| r.unfeasible as f64),
        mean(&|r| r.tour_time),
        mean(&|r| r.times.total),
        statuses.join("/"),
    ))
}

impl Table1 {
    fn methods(&self) -> Vec<TableMethod> {
        let mut m = vec![TableMethod::Bc, TableMethod::Ws, TableMethod::Bo];
        if self.ws_many > 0 {
            m.push(TableMethod::WsMany(self.ws_many));
        }
        if let Some(t) = self.coverage_target {
            m.push(TableMethod::BoTarget((t * 1000.0).round() as u32));
        }
        m
    }

    /// The table in the paper's layout, ours beside the paper's, as Markdown.
    pub fn markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let methods = self.methods();
        let _ = writeln!(
            s,
            "Mean over {} run(s) (seeds 0…{}); #OFIPs / coverage % by face count (by area in brackets). Paper: DESIGN.md §9.\n",
            self.options_runs,
            self.options_runs.saturating_sub(1)
        );
        let mut head = String::from("| object | #IPCs | cell ceiling |");
        let mut rule = String::from("|---|---|---|");
        for m in &methods {
            let _ = write!(head, " {m} |");
            rule.push_str("---|");
        }
        head.push_str(" paper BC | paper WS | paper BO |");
        rule.push_str("---|---|---|");
        let _ = writeln!(s, "{head}\n{rule}");
        for (name, ipcs) in &self.objects {
            let ceiling = self
                .ceilings
                .iter()
                .find(|(n, _)| n == name)
                .and_then(|(_, c)| *c)
                .map(|c| format!("{:.2} %", 100.0 * c.count))
                .unwrap_or("–".into());
            let mut row = format!("| {name} | {ipcs} | {ceiling} |");
            for &m in &methods {
                match mean_of(self, name, m) {
                    Some((k, c, a, ..)) => {
                        let _ = write!(row, " {k:.1} / {c:.2} ({a:.2}) |");
                    }
                    None => row.push_str(" – |"),
                }
            }
            match paper_row(name) {
                Some(p) => {
                    for (k, c) in p {
                        let _ = write!(row, " {k:.0} / {c:.2} |");
                    }
                }
                None => row.push_str(" – | – | – |"),
            }
            let _ = writeln!(s, "{row}");
        }
        let _ = writeln!(
            s,
            "\nPer method: mean |Υ|, ILP status, tour time and wall time per run.\n"
        );
        let _ = writeln!(s, "| object | method | mean \\|Υ\\| | ILP status | tour s | setup s | feasibility s | refine s | cover s | total s |\n|---|---|---|---|---|---|---|---|---|---|");
        for (name, _) in &self.objects {
            for &m in &methods {
                let rs: Vec<&TableRun> = self
                    .runs
                    .iter()
                    .filter(|r| &r.object == name && r.method == m)
                    .collect();
                if let Some((_, _, _, u, tour, total, st)) = mean_of(self, name, m) {
                    let n = rs.len() as f64;
                    let avg = |f: &dyn Fn(&TableRun) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / n;
                    let _ = writeln!(
                        s,
                        "| {name} | {m} | {u:.1} | {st} | {tour:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {total:.2} |",
                        avg(&|r| r.times.setup),
                        avg(&|r| r.times.feasibility),
                        avg(&|r| r.times.refine),
                        avg(&|r| r.times.cover),
                    );
                }
            }
        }
        let _ = writeln!(s, "\nWhole table: {:.0} s wall time.", self.seconds);
        s
    }

    /// Every run as CSV.
    pub fn csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from(
            "object,method,seed,ipcs,unfeasible,ofips,coverage_count_pct,coverage_area_pct,ilp_status,ilp_gap,tour_s,setup_s,candidates_s,feasibility_s,refine_s,cover_s,tour_plan_s,total_s\n",
        );
        for r in &self.runs {
            let t = &r.times;
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{:.4},{:.4},{:?},{:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
                r.object,
                r.method,
                r.seed,
                r.ipcs,
                r.unfeasible,
                r.ofips,
                100.0 * r.coverage_count,
                100.0 * r.coverage_area,
                r.ilp_status,
                r.ilp_gap,
                r.tour_time,
                t.setup,
                t.candidates,
                t.feasibility,
                t.refine,
                t.cover,
                t.tour,
                t.total
            );
        }
        for (name, c) in &self.ceilings {
            if let Some(c) = c {
                let _ = writeln!(
                    s,
                    "{name},ceiling-{},0,,,,{:.4},{:.4},,,,,,,,,,",
                    self.ceiling_samples,
                    100.0 * c.count,
                    100.0 * c.area
                );
            }
        }
        s
    }
}
