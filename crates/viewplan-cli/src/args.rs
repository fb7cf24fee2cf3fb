//! Arguments shared by several commands: where the part comes from, the cell and sensor with
//! the candidate settings, and the refinement options — each turned into the library's types.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use viewplan::cell::Cell;
use viewplan::global::GlobalOptions;
use viewplan::mesh::{MeshOptions, Units, UpAxis};
use viewplan::optim::BoOptions;
use viewplan::pipeline::{PlanInputs, PlanOptions};
use viewplan::reachable::ReachOptions;
use viewplan::refine::{Method, ObjectiveWeights, RefineOptions};
use viewplan::sensor::Sensor;
use viewplan::surface::{MeshInput, Surface};

/// The command-line flag that sets each option the library names in its errors.
const FLAGS: &[(&str, &str)] = &[
    ("number of candidates (IPCs)", "--ipcs"),
    ("standoff", "--standoff"),
    ("objective weight a", "--weight-a"),
    ("objective weight b", "--weight-b"),
    ("objective epsilon", "--epsilon"),
    ("workspace samples", "--ws-count"),
    ("GP refit interval", "--bo-refit-every"),
    ("set-cover time limit", "--cover-time-limit"),
    ("coverage target", "--coverage-target"),
    (
        "reachable-surface sampling",
        "--reach-round / --reach-max-samples",
    ),
    ("reachable-surface growth threshold", "--reach-min-growth"),
    ("adaptive candidates", "--aim-faces"),
    ("column generation", "--generation-starts"),
];

/// The error as the user should read it: an invalid option is named by its flag (the
/// library names options as the design does, not as this command line spells them).
pub fn with_flag_names(e: &anyhow::Error) -> String {
    if let Some(viewplan::error::Error::InvalidOption { option, problem }) = e.downcast_ref() {
        if let Some((_, flag)) = FLAGS.iter().find(|(name, _)| name == option) {
            return format!("{flag} ({option}): {problem}");
        }
    }
    format!("{e:#}")
}

/// Where the part comes from and how to read it.
#[derive(Args, Clone)]
pub struct MeshArgs {
    /// Part file: a mesh (STL ASCII or binary, OBJ, PLY ASCII or binary) or a STEP file
    /// (.stp, .step; AP203, AP214, AP242), which carries its own unit.
    #[arg(required_unless_present = "example", conflicts_with = "example")]
    pub mesh: Option<PathBuf>,
    /// A built-in example part instead of a file: parallelepiped, gear, hirth, bracket.
    #[arg(long)]
    pub example: Option<String>,
    /// What one unit of the file is: mm, m or in.
    #[arg(long, default_value = "mm")]
    pub units: Units,
    /// The file's axis that points up on the fixture: +x, -x, +y, -y, +z, -z.
    #[arg(long, default_value = "+z", allow_hyphen_values = true)]
    pub up: UpAxis,
    /// Scale applied after the unit conversion.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// STEP parts: chordal tolerance of the tessellation, a length with its unit (e.g.
    /// 0.02mm): how far the triangles may lie from the CAD surface.
    #[arg(long, value_parser = parse_length, default_value = "0.02mm")]
    pub tolerance: f64,
}

impl MeshArgs {
    pub fn options(&self) -> MeshOptions {
        MeshOptions {
            units: self.units,
            up: self.up,
            scale: self.scale,
            tolerance: self.tolerance,
        }
    }

    /// Reads the part, warning about what the reader read past and dropped degenerate faces.
    pub fn load(&self) -> Result<Surface> {
        let input = match (&self.mesh, &self.example) {
            (Some(p), _) => MeshInput::File(p.clone()),
            (None, Some(n)) => MeshInput::Example(n.clone()),
            (None, None) => bail!("give a mesh file or --example NAME"),
        };
        let s = Surface::load(&input, &self.options())?;
        for w in &s.warnings {
            eprintln!("warning: {}: {w}", s.source.path);
        }
        if s.degenerate_dropped > 0 {
            eprintln!(
                "warning: {}: dropped {} degenerate (zero-area) faces",
                s.source.path, s.degenerate_dropped
            );
        }
        Ok(s)
    }
}

/// The sensor: the default Zivid One+ S model, a built-in preset by name, or a file.
pub fn load_sensor(path: &Option<PathBuf>) -> Result<Sensor> {
    Ok(match path {
        Some(p) => Sensor::from_name_or_file(&p.to_string_lossy())?,
        None => Sensor::default(),
    })
}

/// A seed: a whole number in `0..=u64::MAX`, said so when it is not.
pub fn parse_seed(text: &str) -> Result<u64, String> {
    text.trim().parse::<u64>().map_err(|_| {
        format!(
            "`{text}` is not a seed: give a whole number from 0 to {}",
            u64::MAX
        )
    })
}

/// A length with its unit (`0.5mm`, `50um`, `0.0005m`), in metres.
pub fn parse_length(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let (number, scale) = [("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("cm", 1e-2), ("m", 1.0)]
        .iter()
        .find_map(|(unit, scale)| t.strip_suffix(unit).map(|n| (n, *scale)))
        .ok_or_else(|| format!("`{text}`: give a length with its unit, e.g. 0.5mm, 50um or 0.0005m"))?;
    let v: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: `{number}` is not a number"))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(format!("`{text}`: a length must be finite and ≥ 0"));
    }
    Ok(v * scale)
}

/// An angle with its unit (`0.2deg`, `0.0035rad`), in radians.
pub fn parse_angle(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let (number, scale) = [("deg", 1f64.to_radians()), ("°", 1f64.to_radians()), ("rad", 1.0)]
        .iter()
        .find_map(|(unit, scale)| t.strip_suffix(unit).map(|n| (n, *scale)))
        .ok_or_else(|| format!("`{text}`: give an angle with its unit, e.g. 0.2deg or 0.0035rad"))?;
    let v: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: `{number}` is not a number"))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(format!("`{text}`: an angle must be finite and ≥ 0"));
    }
    Ok(v * scale)
}

/// The cell, the sensor, the number of candidates and the seed.
#[derive(Args, Clone)]
pub struct PlanningArgs {
    /// Cell file (TOML); without it the built-in default stage of the paper is used.
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// A built-in sensor by name (`viewplan sensor list`), or a sensor file (TOML) overriding
    /// the default Zivid One+ S model.
    #[arg(long, value_name = "NAME|FILE")]
    pub sensor: Option<PathBuf>,
    /// Number of candidate inspection poses (IPCs).
    #[arg(long, default_value_t = 50)]
    pub ipcs: usize,
    /// Seed of every random step; the same inputs and seed give the same result.
    #[arg(long, default_value_t = 0, value_parser = parse_seed)]
    pub seed: u64,
    /// Standoff in metres (default: the middle of the depth of field).
    #[arg(long)]
    pub standoff: Option<f64>,
}

/// The global method's effort (design §6, global).
#[derive(Args, Clone)]
pub struct GlobalArgs {
    /// Global: rounds of views aimed at the faces the pool misses (0: none).
    #[arg(long, default_value_t = 4)]
    pub aim_rounds: usize,
    /// Global: missed faces aimed at per round.
    #[arg(long, default_value_t = 48)]
    pub aim_faces: usize,
    /// Global: column-generation rounds that search joint space for better poses (0: none).
    #[arg(long, default_value_t = 12)]
    pub generation_rounds: usize,
    /// Global: searches per round, from the poses the LP uses most.
    #[arg(long, default_value_t = 16)]
    pub generation_starts: usize,
}

impl GlobalArgs {
    pub fn options(&self, seed: u64) -> GlobalOptions {
        let mut o = GlobalOptions {
            seed,
            ..GlobalOptions::default()
        };
        o.aim.rounds = self.aim_rounds;
        o.aim.faces_per_round = self.aim_faces;
        o.generation.rounds = self.generation_rounds;
        o.generation.starts = self.generation_starts;
        o
    }
}

/// How to estimate the cell's reachable surface (what any plan in the cell can see).
#[derive(Args, Clone)]
pub struct ReachArgs {
    /// Collision-free configurations sampled per round.
    #[arg(long, default_value_t = 1000)]
    pub reach_round: usize,
    /// Stop sampling when a round adds fewer new faces than this share of the part's.
    #[arg(long, default_value_t = 1e-4)]
    pub reach_min_growth: f64,
    /// At most this many configurations.
    #[arg(long, default_value_t = 20_000)]
    pub reach_max_samples: usize,
}

impl ReachArgs {
    pub fn options(&self, seed: u64) -> ReachOptions {
        ReachOptions {
            round: self.reach_round,
            min_growth: self.reach_min_growth,
            max_samples: self.reach_max_samples,
            seed,
            ..ReachOptions::default()
        }
    }
}

impl PlanningArgs {
    /// The part, sensor and cell.
    pub fn inputs(&self, mesh: &MeshArgs) -> Result<PlanInputs> {
        self.inputs_with_sensor(mesh, load_sensor(&self.sensor)?)
    }

    /// The part and cell, with a sensor already read (to check options against it first).
    pub fn inputs_with_sensor(&self, mesh: &MeshArgs, sensor: Sensor) -> Result<PlanInputs> {
        let surface = mesh.load()?;
        let cell = match &self.cell {
            Some(p) => Cell::from_toml_file(p)?,
            None => Cell::default_stage(),
        };
        Ok(PlanInputs {
            surface,
            sensor,
            cell,
        })
    }

    /// The candidate settings, with the other stages' options as given.
    pub fn options(&self, refine: RefineOptions) -> PlanOptions {
        PlanOptions {
            ipcs: self.ipcs,
            seed: self.seed,
            standoff: self.standoff,
            refine,
            ..PlanOptions::default()
        }
    }
}

/// The refinement methods, as the command line names them.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The pose set optimised as a whole: adaptive candidates, column generation, exact cover.
    Global,
    /// Box constraints: clamp to the limits.
    Bc,
    /// Workspace sampling: random collision-free configurations.
    Ws,
    /// Bayesian optimisation of eq. 15b.
    Bo,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Bc => Method::Bc,
            MethodArg::Ws => Method::Ws,
            MethodArg::Bo => Method::Bo,
            MethodArg::Global => Method::Global,
        }
    }
}

/// Refinement options (design §6).
#[derive(Args, Clone)]
pub struct RefineMethodArgs {
    /// global (the pose set optimised as a whole), or the paper's bc (box constraints), ws
    /// (workspace sampling) or bo (Bayesian optimisation).
    #[arg(long, value_enum, default_value_t = MethodArg::Global)]
    pub method: MethodArg,
    /// BO: weight a of F3 (new coverage) in F = a·F3 + b·F2 + 1/(F1 + ε).
    #[arg(long, default_value_t = 1.0)]
    pub weight_a: f64,
    /// BO: weight b of F2 (own coverage).
    #[arg(long, default_value_t = 1.0)]
    pub weight_b: f64,
    /// BO: ε in 1/(F1 + ε).
    #[arg(long, default_value_t = 1.0)]
    pub epsilon: f64,
    /// BO: EI iterations per pose (after the BC point and 5 random points).
    #[arg(long, default_value_t = 60)]
    pub bo_iterations: usize,
    /// BO: fit the GP's hyperparameters at every this many EI steps (1: at every step, as
    /// the paper; in between, new points join the last fit).
    #[arg(long, default_value_t = viewplan::optim::maximize::REFIT_EVERY)]
    pub bo_refit_every: usize,
    /// WS: number of configurations (default: as many as IPCs).
    #[arg(long)]
    pub ws_count: Option<usize>,
    /// BO: start from the BC point only, as the paper (by default the best bounded IK fit is
    /// probed second).
    #[arg(long)]
    pub bc_start_only: bool,
}

impl RefineMethodArgs {
    pub fn options(&self, seed: u64) -> RefineOptions {
        RefineOptions {
            method: self.method.into(),
            weights: ObjectiveWeights {
                a: self.weight_a,
                b: self.weight_b,
                epsilon: self.epsilon,
            },
            bo: BoOptions {
                iterations: self.bo_iterations,
                refit_every: self.bo_refit_every,
                ..Default::default()
            },
            ws_count: self.ws_count,
            probe_bounded_fit: !self.bc_start_only,
            seed,
        }
    }
}
