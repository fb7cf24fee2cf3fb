//! `viewplan bench …`: benchmarks runnable by one command. They report throughput on this
//! machine rather than assert timings, which tests must not do.

mod data;
mod longest_first;
mod manifest;
mod motion;
mod refine;
mod scan_align;
mod table1;
mod table_format;
mod visibility;

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Subcommand;
use viewplan::output::write_atomic;
use viewplan::sensor::Sensor;

use crate::progress::Bars;

/// A main column of `bench table1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MainMethod {
    Bc,
    Ws,
    Bo,
    Global,
}

#[derive(Subcommand)]
pub enum BenchCommand {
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
        /// BO: fit the GP's hyperparameters at every this many EI steps (1: every step).
        #[arg(long, default_value_t = viewplan::optim::maximize::REFIT_EVERY)]
        bo_refit_every: usize,
        /// The main columns to run, of bc, ws, bo and global (the extra columns have flags
        /// of their own).
        #[arg(long, value_delimiter = ',', default_value = "bc,ws,bo,global")]
        methods: Vec<MainMethod>,
        /// Set-cover time limit per run, seconds.
        #[arg(long, default_value_t = 30.0)]
        cover_time_limit: f64,
        /// Adds a BO column with the partial cover at this coverage share (e.g. 0.995).
        #[arg(long)]
        coverage_target: Option<f64>,
        /// BO starts from the BC point only, as the paper.
        #[arg(long)]
        bc_start_only: bool,
        /// Adds the frontier column: the exact partial cover over this many random
        /// collision-free configurations at the global plan's coverage (20000 is the
        /// yardstick of design §6 and the table's most expensive column; 0: skip).
        #[arg(long, default_value_t = 0)]
        frontier: usize,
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
        /// GP refit intervals to time, one after the other in this run (e.g. `1,5`: every
        /// step, as before, against the default).
        #[arg(long, value_delimiter = ',', default_value = "5")]
        refit_every: Vec<usize>,
    },
    /// Times the move stage (checks, planning around obstacles, timing) for the poses of a
    /// plan.json, with the part and cell given as for `plan`.
    Motion {
        #[command(flatten)]
        mesh: crate::args::MeshArgs,
        /// Cell file the plan was made in (default: the built-in stage).
        #[arg(long)]
        cell: Option<PathBuf>,
        /// plan.json whose poses are visited.
        #[arg(long)]
        plan: PathBuf,
        /// Thread counts to time.
        #[arg(long, value_delimiter = ',', default_value = "2")]
        threads: Vec<usize>,
    },
    /// Times the acquisition half on a plan.json (`viewplan plan --example gear` for the
    /// gear's): its scans simulated with positioning error and depth noise, then aligned by
    /// the joints' MAP estimate and by a free rigid correction, with the pose errors.
    ScanAlign {
        /// plan.json whose poses are scanned.
        #[arg(long)]
        plan: PathBuf,
        #[arg(long, default_value = "0.5mm,0.2deg")]
        joint_sigma: String,
        #[arg(long, default_value = "0.1mm@0.5m")]
        depth_noise: String,
        /// Scan the part dished by this much at its rim (a part that is not its model).
        #[arg(long, default_value = "0mm", value_parser = crate::args::parse_length)]
        warp: f64,
        /// Thread counts to time.
        #[arg(long, value_delimiter = ',', default_value = "2")]
        threads: Vec<usize>,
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
        /// Also time how the matrix scales: the built-in dense body at 82 k, 328 k and 1.3 M
        /// faces × this many poses, on all threads, with peak memory (1.3 M × 1000 takes
        /// minutes).
        #[arg(long)]
        scale: Option<usize>,
    },
}

pub fn run(cmd: &BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Table1 {
            objects,
            runs,
            out,
            ceiling_samples,
            ws_many,
            bo_iterations,
            bo_refit_every,
            methods,
            cover_time_limit,
            coverage_target,
            bc_start_only,
            frontier,
        } => {
            if *runs == 0 {
                bail!("--runs must be at least 1");
            }
            let list = manifest::read_manifest(objects)?;
            let opts = table1::TableOptions {
                runs: *runs,
                columns: table1::MainColumns {
                    bc: methods.contains(&MainMethod::Bc),
                    ws: methods.contains(&MainMethod::Ws),
                    bo: methods.contains(&MainMethod::Bo),
                    global: methods.contains(&MainMethod::Global),
                },
                ceiling_samples: *ceiling_samples,
                ws_many: *ws_many,
                bo_iterations: *bo_iterations,
                bo_refit_every: *bo_refit_every,
                cover_time_limit: *cover_time_limit,
                coverage_target: *coverage_target,
                probe_bounded_fit: !*bc_start_only,
                frontier: *frontier,
            };
            let table = table1::table1(&list, &opts, &Bars::on_terminal())?;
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
                    write_atomic(&dir.join(name), &bytes)?;
                }
                println!("wrote {}/{{table1.md, table1.csv, table1.json}}", dir.display());
            }
            Ok(())
        }
        BenchCommand::Refine {
            ipcs,
            seed,
            iterations,
            refit_every,
        } => refine::run(*ipcs, *seed, *iterations, refit_every),
        BenchCommand::Motion {
            mesh,
            cell,
            plan,
            threads,
        } => motion::run(mesh, cell, plan, threads),
        BenchCommand::ScanAlign {
            plan,
            joint_sigma,
            depth_noise,
            warp,
            threads,
        } => scan_align::run(plan, joint_sigma, depth_noise, *warp, threads),
        BenchCommand::Visibility {
            poses,
            threads,
            repeats,
            scale,
        } => {
            let surface = data::rabbit_or_blob()?;
            let r = visibility::visibility(&surface, &Sensor::default(), poses, threads, *repeats);
            visibility::print(&r);
            if let Some(n) = scale {
                if *n == 0 {
                    bail!("--scale needs at least one pose");
                }
                drop(surface);
                let rows = visibility::scale(&Sensor::default(), &[6, 7, 8], *n)?;
                visibility::print_scale(&rows);
            }
            Ok(())
        }
    }
}
