//! The `viewplan` command: parses arguments, calls the library, prints.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use viewplan::cell::Cell;
use viewplan::feasibility::Reason;
use viewplan::geometry::{pose_from_rows, pose_to_rows, Pose, RowMajor4};
use viewplan::refine::{Method, ObjectiveWeights, RefineOptions};
use viewplan::sensor::Sensor;
use viewplan::surface::{MeshInput, MeshOptions, Surface, Units, UpAxis};
use viewplan::visibility::{sphere_poses, InspectableSet, Occluder, OccluderShape, TriangleBvh, Visibility};

#[derive(Parser)]
#[command(
    name = "viewplan",
    version,
    about = "Plans reachable, collision-free sensor poses that cover a part for visual inspection"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Coverage of a part from given camera poses (visibility predicate, DESIGN.md §3).
    Coverage(CoverageArgs),
    /// Candidate inspection poses and which of them the robot can reach (Φ / Υ).
    Candidates(CandidatesArgs),
    /// Plans the inspection: candidates, feasibility, refinement, set cover and tour; writes
    /// plan.json, coverage.ply, coverage.glb and report.html into --out.
    Plan(PlanArgs),
    /// Refines the unfeasible candidates: box constraints, workspace sampling or BO.
    Refine(RefineArgs),
    /// Shows or checks a cell (robot, mounts, bodies).
    #[command(subcommand)]
    Cell(CellCommand),
    /// Benchmarks, printed as tables.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Writes a built-in example part as a mesh file (.stl or .ply), in millimetres.
    Example {
        /// parallelepiped, gear, hirth or bracket.
        name: String,
        /// Output file; the extension chooses the format.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum CellCommand {
    /// Prints the resolved cell (the built-in default stage without FILE).
    Show { file: Option<PathBuf> },
    /// Validates a cell file and says what to fix.
    Check { file: PathBuf },
}

/// The cell, the number of candidates and the seed.
#[derive(Args, Clone)]
struct PlanningArgs {
    /// Cell file (TOML); without it the built-in default stage of the paper is used.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Sensor file (TOML) overriding the default Zivid One+ S model.
    #[arg(long)]
    sensor: Option<PathBuf>,
    /// Number of candidate inspection poses (IPCs).
    #[arg(long, default_value_t = 50)]
    ipcs: usize,
    /// Seed of every random step; the same inputs and seed give the same result.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Standoff in metres (default: the middle of the depth of field).
    #[arg(long)]
    standoff: Option<f64>,
}

impl PlanningArgs {
    fn inputs(&self, mesh: &MeshArgs) -> Result<viewplan::plan::PlanInputs> {
        let surface = mesh.load()?;
        let sensor = load_sensor(&self.sensor)?;
        let cell = match &self.cell {
            Some(p) => Cell::from_toml_file(p)?,
            None => Cell::default_stage(),
        };
        Ok(viewplan::plan::PlanInputs {
            surface,
            sensor,
            cell,
            ipcs: self.ipcs,
            seed: self.seed,
            standoff: self.standoff,
        })
    }
}

#[derive(Args)]
struct CandidatesArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    /// Write candidates, IK solutions and feasibility as JSON here (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Refinement options (DESIGN.md §6).
#[derive(Args, Clone)]
struct RefineMethodArgs {
    /// bc (box constraints), ws (workspace sampling) or bo (Bayesian optimisation).
    #[arg(long, value_enum, default_value_t = Method::Bo)]
    method: Method,
    /// BO: weight a of F3 (new coverage) in F = a·F3 + b·F2 + 1/(F1 + ε).
    #[arg(long, default_value_t = 1.0)]
    weight_a: f64,
    /// BO: weight b of F2 (own coverage).
    #[arg(long, default_value_t = 1.0)]
    weight_b: f64,
    /// BO: ε in 1/(F1 + ε).
    #[arg(long, default_value_t = 1.0)]
    epsilon: f64,
    /// BO: EI iterations per pose (after the BC point and 5 random points).
    #[arg(long, default_value_t = 60)]
    bo_iterations: usize,
    /// WS: number of configurations (default: as many as IPCs).
    #[arg(long)]
    ws_count: Option<usize>,
    /// BO: start from the BC point only, as the paper (by default the best bounded IK fit is
    /// probed second).
    #[arg(long)]
    bc_start_only: bool,
}

impl RefineMethodArgs {
    fn options(&self, seed: u64) -> Result<RefineOptions> {
        for (name, v) in [
            ("--weight-a", self.weight_a),
            ("--weight-b", self.weight_b),
            ("--epsilon", self.epsilon),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                bail!("{name} must be a finite number ≥ 0, got {v}");
            }
        }
        if self.epsilon <= 0.0 {
            bail!("--epsilon must be positive (it keeps 1/(F1 + ε) finite)");
        }
        Ok(RefineOptions {
            method: self.method,
            weights: ObjectiveWeights {
                a: self.weight_a,
                b: self.weight_b,
                epsilon: self.epsilon,
            },
            bo: viewplan::bayesopt::BoOptions {
                iterations: self.bo_iterations,
                ..Default::default()
            },
            ws_count: self.ws_count,
            probe_bounded_fit: !self.bc_start_only,
            seed,
        })
    }
}

#[derive(Args)]
struct RefineArgs {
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

#[derive(Args)]
struct PlanArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    #[command(flatten)]
    refine: RefineMethodArgs,
    /// Time limit of the exact set cover (HiGHS), seconds.
    #[arg(long, default_value_t = 60.0)]
    cover_time_limit: f64,
    /// Instead of covering every face some pose sees, choose the fewest poses that see at
    /// least this share (0–1) of the inspectable faces, e.g. 0.995.
    #[arg(long)]
    coverage_target: Option<f64>,
    /// Output folder (replaced as a whole when the plan is complete).
    #[arg(long)]
    out: PathBuf,
}

/// Progress bars on a terminal, nothing when stdout is piped.
struct Bars {
    enabled: bool,
    bar: std::sync::Mutex<Option<indicatif::ProgressBar>>,
}

impl viewplan::plan::Progress for Bars {
    fn start(&self, stage: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let pb = indicatif::ProgressBar::new(total);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{prefix:>28} [{bar:30}] {pos}/{len} {elapsed}")
                .expect("template")
                .progress_chars("=> "),
        );
        pb.set_prefix(stage.to_string());
        *self.bar.lock().expect("progress lock") = Some(pb);
    }
    fn step(&self) {
        if let Some(pb) = self.bar.lock().expect("progress lock").as_ref() {
            pb.inc(1);
        }
    }
    fn finish(&self) {
        if let Some(pb) = self.bar.lock().expect("progress lock").take() {
            pb.set_position(pb.length().unwrap_or(0));
            pb.finish();
        }
    }
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Reproduces the paper's Table I: BC, WS, BO (and WS with many candidates) on every object
    /// of a manifest, averaged over seeds 0…runs−1, with the cell's coverage ceiling.
    Table1 {
        /// Manifest of objects (mesh, units, up, scale, #IPCs).
        #[arg(long, default_value = "../shared/meshes/table1.toml")]
        objects: PathBuf,
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Write table1.md, table1.csv and table1.json here (atomically).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Random collision-free configurations for the cell's coverage ceiling (0: skip).
        #[arg(long, default_value_t = 5000)]
        ceiling_samples: usize,
        /// The extra WS column's number of configurations (0: skip).
        #[arg(long, default_value_t = 1000)]
        ws_many: usize,
        #[arg(long, default_value_t = 60)]
        bo_iterations: usize,
        /// Set-cover time limit per run, seconds.
        #[arg(long, default_value_t = 30.0)]
        cover_time_limit: f64,
        /// Adds a BO column with the partial cover at this coverage share (e.g. 0.995).
        #[arg(long)]
        coverage_target: Option<f64>,
        /// BO starts from the BC point only, as the paper.
        #[arg(long)]
        bc_start_only: bool,
    },
    /// Times BO refinement on the rabbit (or a built-in part): per refined pose, per objective
    /// evaluation, and the optimiser's own overhead.
    Refine {
        #[arg(long, default_value_t = 50)]
        ipcs: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// BO iterations per pose.
        #[arg(long, default_value_t = 60)]
        iterations: usize,
    },
    /// Times the visibility matrix on the rabbit (or a built-in dense mesh) × 50, 200, 1000 poses.
    Visibility {
        /// Pose counts to time.
        #[arg(long, value_delimiter = ',', default_value = "50,200,1000")]
        poses: Vec<usize>,
        /// Thread counts to time.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
        /// Repeats per timing (the best is kept).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
    },
}

/// Where the part comes from and how to read it.
#[derive(Args, Clone)]
struct MeshArgs {
    /// Mesh file: STL (ASCII or binary), OBJ or PLY (ASCII or binary).
    #[arg(required_unless_present = "example", conflicts_with = "example")]
    mesh: Option<PathBuf>,
    /// A built-in example part instead of a file: parallelepiped, gear, hirth, bracket.
    #[arg(long)]
    example: Option<String>,
    /// What one unit of the file is: mm, m or in.
    #[arg(long, default_value = "mm")]
    units: Units,
    /// The file's axis that points up on the fixture: +x, -x, +y, -y, +z, -z.
    #[arg(long, default_value = "+z", allow_hyphen_values = true)]
    up: UpAxis,
    /// Scale applied after the unit conversion.
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
}

impl MeshArgs {
    fn load(&self) -> Result<Surface> {
        let input = match (&self.mesh, &self.example) {
            (Some(p), _) => MeshInput::File(p.clone()),
            (None, Some(n)) => MeshInput::Example(n.clone()),
            (None, None) => bail!("give a mesh file or --example NAME"),
        };
        let s = Surface::load(
            &input,
            &MeshOptions {
                units: self.units,
                up: self.up,
                scale: self.scale,
            },
        )?;
        if s.degenerate_dropped > 0 {
            eprintln!(
                "warning: {}: dropped {} degenerate (zero-area) faces",
                s.source.path, s.degenerate_dropped
            );
        }
        Ok(s)
    }
}

#[derive(Args)]
struct CoverageArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    /// Sensor file (TOML) overriding the default Zivid One+ S model.
    #[arg(long)]
    sensor: Option<PathBuf>,
    /// JSON list of 4×4 row-major camera_in_object matrices (metres), or of objects with a
    /// `camera_in_object` key.
    #[arg(long, conflicts_with = "sphere")]
    poses: Option<PathBuf>,
    /// N poses spread evenly on a sphere about the part's bounding-box centre, aimed at it.
    #[arg(long, required_unless_present = "poses")]
    sphere: Option<usize>,
    /// Sphere radius in metres (default: the middle of the depth of field).
    #[arg(long)]
    distance: Option<f64>,
    /// Extra occluder meshes, in the same units and frame as the part.
    #[arg(long)]
    occluder: Vec<PathBuf>,
    /// Write the result as JSON here (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Serialize)]
struct CoverageOut {
    mesh: MeshOut,
    sensor: Sensor,
    poses: Vec<PoseOut>,
    coverage: viewplan::visibility::Coverage,
    face_hits: Vec<u32>,
}

#[derive(Serialize)]
struct MeshOut {
    path: String,
    units: Units,
    up: UpAxis,
    scale: f64,
    sha256: String,
    faces: usize,
    inspectable: usize,
    degenerate_dropped: usize,
}

impl MeshOut {
    fn of(s: &Surface) -> Self {
        MeshOut {
            path: s.source.path.clone(),
            units: s.source.units,
            up: s.source.up,
            scale: s.source.scale,
            sha256: s.source.sha256.clone(),
            faces: s.face_count(),
            inspectable: s.inspectable_count(),
            degenerate_dropped: s.degenerate_dropped,
        }
    }
}

#[derive(Serialize)]
struct PoseOut {
    camera_in_object: RowMajor4,
    faces_visible: usize,
}

fn load_sensor(path: &Option<PathBuf>) -> Result<Sensor> {
    match path {
        Some(p) => Sensor::from_toml_file(p),
        None => Ok(Sensor::default()),
    }
}

fn read_poses(path: &std::path::Path) -> Result<Vec<Pose>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the poses file", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", path.display()))?;
    let list = match &value {
        serde_json::Value::Array(a) => a.clone(),
        serde_json::Value::Object(o) => match o.get("poses") {
            Some(serde_json::Value::Array(a)) => a.clone(),
            _ => bail!(
                "{}: expected a JSON list of poses or an object with a `poses` list",
                path.display()
            ),
        },
        _ => bail!("{}: expected a JSON list of poses", path.display()),
    };
    list.iter()
        .enumerate()
        .map(|(k, item)| {
            let m = item.get("camera_in_object").unwrap_or(item);
            let rows: RowMajor4 = serde_json::from_value(m.clone()).with_context(|| {
                format!(
                    "{}: pose {k} is not a 4×4 row-major matrix of numbers",
                    path.display()
                )
            })?;
            pose_from_rows(&rows).map_err(|e| anyhow::anyhow!("{}: pose {k}: {e}", path.display()))
        })
        .collect()
}

fn coverage(args: &CoverageArgs) -> Result<()> {
    let surface = args.mesh.load()?;
    let sensor = load_sensor(&args.sensor)?;
    let poses = match (&args.poses, args.sphere) {
        (Some(p), _) => read_poses(p)?,
        (None, Some(n)) => {
            if n == 0 {
                bail!("--sphere needs at least one pose");
            }
            let d = args.distance.unwrap_or_else(|| sensor.standoff());
            if !(d.is_finite() && d > 0.0) {
                bail!("--distance must be a positive number of metres, got {d}");
            }
            sphere_poses(surface.bbox_center(), d, n)
        }
        (None, None) => bail!("give --poses FILE or --sphere N"),
    };
    let mut occluders = Vec::new();
    for p in &args.occluder {
        let o = Surface::load(
            &MeshInput::File(p.clone()),
            &MeshOptions {
                units: args.mesh.units,
                up: args.mesh.up,
                scale: args.mesh.scale,
            },
        )?;
        let corners: Vec<_> = (0..o.face_count()).map(|i| o.triangle(i)).collect();
        occluders.push(Occluder::new(
            std::sync::Arc::new(OccluderShape::Mesh(TriangleBvh::new(&corners))),
            Pose::identity(),
        ));
    }
    let vis = Visibility::new(&surface, &sensor);
    let start = std::time::Instant::now();
    let matrix = vis.matrix(&poses, &occluders);
    let elapsed = start.elapsed();
    let set = InspectableSet::of(&surface);
    let cov = set.coverage(&matrix.union_all());
    println!(
        "{}: {} faces ({} inspectable), {} poses, visibility in {:.3} s",
        surface.source.path,
        surface.face_count(),
        set.count,
        poses.len(),
        elapsed.as_secs_f64()
    );
    println!(
        "coverage by count: {:.2} % ({} of {} inspectable faces)",
        100.0 * cov.count,
        cov.faces,
        set.count
    );
    println!("coverage by area:  {:.2} %", 100.0 * cov.area);
    if let Some(out) = &args.out {
        let doc = CoverageOut {
            mesh: MeshOut::of(&surface),
            sensor,
            poses: poses
                .iter()
                .enumerate()
                .map(|(j, p)| PoseOut {
                    camera_in_object: pose_to_rows(p),
                    faces_visible: matrix.column(j).count(),
                })
                .collect(),
            coverage: cov,
            face_hits: matrix.face_hits(),
        };
        viewplan::io::write_json_atomic(out, &doc)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn bench(cmd: &BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Table1 {
            objects,
            runs,
            out,
            ceiling_samples,
            ws_many,
            bo_iterations,
            cover_time_limit,
            coverage_target,
            bc_start_only,
        } => {
            use std::io::IsTerminal;
            if *runs == 0 {
                bail!("--runs must be at least 1");
            }
            let list = viewplan::bench::read_manifest(objects)?;
            let opts = viewplan::bench::TableOptions {
                runs: *runs,
                ceiling_samples: *ceiling_samples,
                ws_many: *ws_many,
                bo_iterations: *bo_iterations,
                cover_time_limit: *cover_time_limit,
                coverage_target: *coverage_target,
                probe_bounded_fit: !*bc_start_only,
            };
            let bars = Bars {
                enabled: std::io::stdout().is_terminal(),
                bar: std::sync::Mutex::new(None),
            };
            let table = viewplan::bench::table1(&list, &opts, &bars)?;
            let md = table.markdown();
            println!("{md}");
            if let Some(dir) = out {
                let mut json = serde_json::to_vec_pretty(&table)?;
                json.push(b'\n');
                for (name, bytes) in [
                    ("table1.md", md.into_bytes()),
                    ("table1.csv", table.csv().into_bytes()),
                    ("table1.json", json),
                ] {
                    viewplan::io::write_atomic(&dir.join(name), &bytes)?;
                }
                println!("wrote {}/{{table1.md, table1.csv, table1.json}}", dir.display());
            }
            Ok(())
        }
        BenchCommand::Refine {
            ipcs,
            seed,
            iterations,
        } => {
            let surface = viewplan::bench::rabbit_or_blob()?;
            let inputs = viewplan::plan::PlanInputs {
                surface,
                sensor: Sensor::default(),
                cell: Cell::default_stage(),
                ipcs: *ipcs,
                seed: *seed,
                standoff: None,
            };
            let stage = viewplan::plan::candidates_and_feasibility(inputs)?;
            let opts = RefineOptions {
                method: Method::Bo,
                bo: viewplan::bayesopt::BoOptions {
                    iterations: *iterations,
                    ..Default::default()
                },
                seed: *seed,
                ..Default::default()
            };
            let r = viewplan::refine::refine(&stage, &opts);
            let n = r.refined.len().max(1) as f64;
            let evals = r.objective_evaluations.max(1) as f64;
            println!(
                "BO refinement: {} ({} faces), {} IPCs, |Υ| = {}, {} iterations per pose, {} threads",
                stage.workspace.surface.source.path,
                stage.workspace.surface.face_count(),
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
            let c = r.coverage(&stage.workspace.inspectable);
            println!(
                "coverage after BO:     {:.2} % by count, {:.2} % by area",
                100.0 * c.count,
                100.0 * c.area
            );
            Ok(())
        }
        BenchCommand::Visibility {
            poses,
            threads,
            repeats,
        } => {
            let surface = viewplan::bench::rabbit_or_blob()?;
            let r = viewplan::bench::visibility(&surface, &Sensor::default(), poses, threads, *repeats);
            println!(
                "visibility matrix: {} ({} faces), BVH built in {:.3} s",
                r.mesh, r.faces, r.bvh_build_seconds
            );
            println!(
                "{:>6} {:>8} {:>10} {:>16} {:>14}",
                "poses", "threads", "seconds", "pairs/s", "visible pairs"
            );
            for row in &r.rows {
                println!(
                    "{:>6} {:>8} {:>10.4} {:>16.3e} {:>14}",
                    row.poses, row.threads, row.seconds, row.face_pose_pairs_per_second, row.visible_pairs
                );
            }
            if let Some(m) = r.peak_memory_bytes {
                println!("peak memory: {:.1} MiB", m as f64 / (1024.0 * 1024.0));
            }
            Ok(())
        }
    }
}

fn export_example(name: &str, out: &std::path::Path) -> Result<()> {
    let raw = viewplan::parts::example(name).with_context(|| {
        format!(
            "unknown example `{name}`: built-in examples are {}",
            viewplan::parts::EXAMPLES.join(", ")
        )
    })?;
    let bytes = match out.extension().and_then(|e| e.to_str()) {
        Some("stl") => viewplan::parts::to_binary_stl(&raw),
        Some("ply") => viewplan::parts::to_binary_ply(&raw),
        _ => bail!("{}: use a .stl or .ply file name", out.display()),
    };
    viewplan::io::write_atomic(out, &bytes)?;
    println!(
        "wrote {} ({} triangles, millimetres, +z up)",
        out.display(),
        raw.triangles.len()
    );
    Ok(())
}

fn candidates(args: &CandidatesArgs) -> Result<()> {
    let inputs = args.planning.inputs(&args.mesh)?;
    let stage = viewplan::plan::candidates_and_feasibility(inputs)?;
    let set = &stage.set;
    let ws = &stage.workspace;
    println!(
        "{}: {} faces ({} inspectable); cell `{}` ({:?}); seed {}",
        ws.surface.source.path,
        ws.surface.face_count(),
        ws.inspectable.count,
        ws.model.cell.name,
        ws.model.cell.setup,
        stage.seed
    );
    println!("#IPCs: {}", stage.candidates.len());
    println!("|Φ| feasible:   {}", set.feasible.len());
    println!("|Υ| unfeasible: {}", set.unfeasible.len());
    for r in Reason::ALL {
        println!("    {:<20} {}", r.name(), set.count(r));
    }
    let cov = stage.feasible_coverage();
    println!(
        "coverage of Φ alone: {:.2} % by count ({} of {} faces), {:.2} % by area",
        100.0 * cov.count,
        cov.faces,
        ws.inspectable.count,
        100.0 * cov.area
    );
    println!(
        "time: setup {:.2} s, candidates {:.2} s, feasibility {:.2} s",
        stage.times.setup, stage.times.candidates, stage.times.feasibility
    );
    if let Some(out) = &args.out {
        viewplan::io::write_json_atomic(out, &stage.report())?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn plan(args: &PlanArgs) -> Result<()> {
    use std::io::IsTerminal;
    if !(args.cover_time_limit.is_finite() && args.cover_time_limit > 0.0) {
        bail!("--cover-time-limit must be a positive number of seconds");
    }
    let options = viewplan::plan::PlanOptions {
        refine: args.refine.options(args.planning.seed)?,
        cover: viewplan::cover::CoverOptions {
            time_limit: args.cover_time_limit,
            exact: true,
            coverage_target: args.coverage_target,
        },
    };
    if let Some(t) = args.coverage_target {
        if !(t > 0.0 && t <= 1.0) {
            bail!("--coverage-target must lie in (0, 1], e.g. 0.995; got {t}");
        }
    }
    let inputs = args.planning.inputs(&args.mesh)?;
    let bars = Bars {
        enabled: std::io::stdout().is_terminal(),
        bar: std::sync::Mutex::new(None),
    };
    let mut plan = viewplan::plan::run(inputs, &options, &bars)?;
    viewplan::plan::Progress::start(&bars, "report", 1);
    let files = viewplan::report::plan_files(&mut plan)?;
    viewplan::plan::write_dir_atomically(&args.out, &files)?;
    viewplan::plan::Progress::finish(&bars);
    let ws = plan.workspace();
    let cov = plan.coverage();
    let c = &plan.cover;
    println!(
        "{}: {} faces ({} inspectable)",
        ws.surface.source.path,
        ws.surface.face_count(),
        ws.inspectable.count
    );
    println!(
        "#IPCs {}  |Φ| {}  |Υ| {}  refined set {} ({})",
        plan.stage.candidates.len(),
        plan.stage.set.feasible.len(),
        plan.stage.set.unfeasible.len(),
        plan.refinement.pool.len(),
        plan.refinement.method
    );
    println!(
        "#OFIPs {}  coverage {:.2} % by count, {:.2} % by area",
        plan.visiting_order.len(),
        100.0 * cov.count,
        100.0 * cov.area
    );
    println!(
        "set cover: {:?}, LP bound {:.2}, gap {:.2} % (greedy: {} poses)",
        c.status,
        c.lp_bound,
        100.0 * c.gap,
        c.greedy.len()
    );
    println!(
        "tour: {:.1} s (given order {:.1} s)",
        plan.tour.time, plan.tour.unordered_time
    );
    let t = &plan.times;
    println!(
        "time: setup {:.2} s, candidates {:.2} s, feasibility {:.2} s, refinement {:.2} s, cover {:.2} s, tour {:.3} s, report {:.2} s",
        t.setup, t.candidates, t.feasibility, t.refine, t.cover, t.tour, t.report
    );
    println!(
        "wrote {}/{{plan.json, coverage.ply, coverage.glb, report.html}}",
        args.out.display()
    );
    Ok(())
}

fn refine(args: &RefineArgs) -> Result<()> {
    let opts = args.refine.options(args.planning.seed)?;
    let inputs = args.planning.inputs(&args.mesh)?;
    let stage = viewplan::plan::candidates_and_feasibility(inputs)?;
    let ws = &stage.workspace;
    let before = stage.feasible_coverage();
    let r = viewplan::refine::refine(&stage, &opts);
    let after = r.coverage(&ws.inspectable);
    println!(
        "{}: {} faces ({} inspectable); method {}",
        ws.surface.source.path,
        ws.surface.face_count(),
        ws.inspectable.count,
        r.method
    );
    println!(
        "#IPCs {}, |Φ| {}, |Υ| {}",
        stage.candidates.len(),
        stage.set.feasible.len(),
        stage.set.unfeasible.len()
    );
    println!(
        "before: |Φ| = {:>4}, coverage {:.2} % by count, {:.2} % by area",
        stage.set.feasible.len(),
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
        println!(
            "dropped: {} (colliding{})",
            r.dropped,
            if r.method == Method::Bo {
                ", no collision-free point found"
            } else {
                " after clamping"
            }
        );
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
        viewplan::io::write_json_atomic(out, &viewplan::plan::RefineReport::new(&stage, &r))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn cell(cmd: &CellCommand) -> Result<()> {
    match cmd {
        CellCommand::Show { file } => {
            let c = match file {
                Some(p) => Cell::from_toml_file(p)?,
                None => Cell::default_stage(),
            };
            print!("{}", c.describe());
            Ok(())
        }
        CellCommand::Check { file } => {
            let c = Cell::from_toml_file(file)?;
            // Build the collision model too (meshes load, hulls build) with a stand-in part.
            let probe = Surface::load(
                &MeshInput::Example("parallelepiped".into()),
                &MeshOptions::default(),
            )?;
            let model = viewplan::cell::CellModel::new(c, &probe)?;
            if let Some((a, b)) = model.collision(&model.cell.home) {
                println!("warning: at home, `{a}` and `{b}` are closer than the clearance; allow the pair or move home");
            }
            println!(
                "{}: ok ({} joints, tip `{}`)",
                file.display(),
                model.chain().dof(),
                model.chain().robot.links[model.chain().tip].name
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Coverage(a) => coverage(a),
        Command::Bench(b) => bench(b),
        Command::Candidates(a) => candidates(a),
        Command::Cell(c) => cell(c),
        Command::Refine(a) => refine(a),
        Command::Plan(a) => plan(a),
        Command::Example { name, out } => export_example(name, out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
