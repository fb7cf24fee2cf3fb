//! Programs a cell can run (design §8b), from plan.json: the timed points of the plan
//! ([`mod@timeline`]) written as a ROS 2 `JointTrajectory` (YAML), a CSV table, a UR program
//! (URScript) or an ABB RAPID module. Formats are documented in `docs/export.md`.
//!
//! The plan is checked against the cell it names before anything is written: same joints,
//! every point inside the limits, and for the robot programs a 6-axis revolute arm.

pub mod csv;
pub mod joint_trajectory;
pub mod plan_file;
pub mod rapid;
pub mod timeline;
pub mod urscript;

use std::path::{Path, PathBuf};

use crate::cell::{Cell, Setup};
use crate::geometry::{pose_from_rows, Pose};
use crate::kinematics::JointType;

pub use plan_file::PlanFile;
pub use timeline::{timeline, PointKind, TimedPoint};

/// What can keep a plan from being exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// plan.json cannot be used.
    #[error("{path}: {problem}")]
    Plan { path: String, problem: String },
    /// The plan's cell cannot be found or read, or does not match the plan.
    #[error("{0}")]
    Cell(String),
    /// The format cannot express this plan or cell.
    #[error("{0}")]
    Unsupported(String),
}

/// The output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// ROS 2 `trajectory_msgs/msg/JointTrajectory` as YAML.
    JointTrajectory,
    /// One row per point: time, step, joints, camera pose.
    Csv,
    /// A UR program.
    Urscript,
    /// An ABB RAPID module.
    Rapid,
}

impl ExportFormat {
    /// The format's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::JointTrajectory => "joint-trajectory",
            ExportFormat::Csv => "csv",
            ExportFormat::Urscript => "urscript",
            ExportFormat::Rapid => "rapid",
        }
    }
}

/// Options of the robot programs.
#[derive(Clone, Debug, Default)]
pub struct ExportOptions {
    /// URScript: a statement that triggers the sensor at each pose (e.g. `zivid_capture()`),
    /// run after the settle time; without it the program sleeps for the whole dwell.
    pub capture: Option<String>,
}

/// The cell a plan was made for: `cell` when given, else the one plan.json names (the
/// built-in stage, or its file — looked up as written, then beside plan.json).
pub fn cell_of(plan: &PlanFile, cell: Option<&Path>) -> Result<Cell, ExportError> {
    let source = &plan.inputs.cell.source;
    let loaded = match cell {
        Some(path) => Cell::from_toml_file(path),
        None if source == &Cell::default_stage().source => Ok(Cell::default_stage()),
        None => {
            let given = PathBuf::from(source);
            let beside = plan.path.parent().map(|d| d.join(&given));
            let found = std::iter::once(given.clone()).chain(beside).find(|p| p.is_file());
            match found {
                Some(p) => Cell::from_toml_file(&p),
                None => {
                    return Err(ExportError::Cell(format!(
                        "{}: the plan was made for cell file `{source}`, which is gone (not found as written nor beside plan.json); pass --cell FILE with that cell",
                        plan.path.display()
                    )))
                }
            }
        }
    }
    .map_err(|e| ExportError::Cell(e.to_string()))?;
    let names = loaded.chain.joint_names();
    if names != plan.inputs.cell.joints {
        return Err(ExportError::Cell(format!(
            "cell `{}` has joints [{}], the plan [{}]: pass --cell FILE with the cell the plan was made for",
            loaded.source,
            names.join(", "),
            plan.inputs.cell.joints.join(", ")
        )));
    }
    let limits = loaded.chain.limits();
    for p in timeline(plan) {
        for (l, (v, [lo, hi])) in p.q.iter().zip(&limits).enumerate() {
            if *v < lo - 1e-9 || *v > hi + 1e-9 {
                return Err(ExportError::Cell(format!(
                    "joint `{}` = {v} at t = {:.3} s lies outside the cell's limits [{lo}, {hi}] (cell `{}`): the cell changed since planning; plan again",
                    names[l], p.time, loaded.source
                )));
            }
        }
    }
    Ok(loaded)
}

/// Checks that `cell` is a 6-axis revolute arm, which `format` drives.
fn require_six_revolute(cell: &Cell, format: ExportFormat, robot: &str) -> Result<(), ExportError> {
    let chain = &cell.chain;
    let kinds: Vec<JointType> = chain.active.iter().map(|&j| chain.robot.joints[j].kind).collect();
    if kinds.len() != 6 || kinds.iter().any(|k| *k != JointType::Revolute) {
        return Err(ExportError::Unsupported(format!(
            "{} drives a 6-joint {robot} arm, but cell `{}` moves {} joint(s) ({}); export it as joint-trajectory or csv",
            format.name(),
            cell.source,
            kinds.len(),
            chain.joint_names().join(", ")
        )));
    }
    Ok(())
}

/// `H_O_C(q)` for the plan's cell: the part's mount is taken from the plan's first pose.
pub struct CameraPoses<'a> {
    cell: &'a Cell,
    /// Moving object: `H_E_O`; moving sensor: `H_W_O`.
    object: Pose,
}

impl<'a> CameraPoses<'a> {
    pub fn new(plan: &PlanFile, cell: &'a Cell) -> Result<CameraPoses<'a>, ExportError> {
        let object = match plan.poses.first() {
            None => Pose::identity(),
            Some(p) => {
                let h_w_o = pose_from_rows(&p.object_in_world).map_err(|e| ExportError::Plan {
                    path: plan.path.display().to_string(),
                    problem: format!("poses[step {}].object_in_world: {e}", p.step),
                })?;
                match cell.setup {
                    Setup::MovingObject => (cell.base_in_world * cell.chain.tip_pose(&p.q)).inverse() * h_w_o,
                    Setup::MovingSensor => h_w_o,
                }
            }
        };
        Ok(CameraPoses { cell, object })
    }

    /// The camera in the object frame at `q`.
    pub fn camera_in_object(&self, q: &[f64]) -> Pose {
        let c = self.cell;
        let tip = c.base_in_world * c.chain.tip_pose(q);
        match c.setup {
            Setup::MovingObject => (tip * self.object).inverse() * c.fixed,
            Setup::MovingSensor => self.object.inverse() * tip * c.mount,
        }
    }
}

/// The plan in `format`.
pub fn export(
    plan: &PlanFile,
    cell: &Cell,
    format: ExportFormat,
    options: &ExportOptions,
) -> Result<String, ExportError> {
    let blocked = plan.blocked_moves();
    if !blocked.is_empty() {
        return Err(ExportError::Unsupported(format!(
            "{}: no collision-free path was found for the move(s) {}; a program would collide there. Plan again (another seed, or move the cell's bodies)",
            plan.path.display(),
            blocked.join(", ")
        )));
    }
    match format {
        ExportFormat::JointTrajectory => Ok(joint_trajectory::write(plan)),
        ExportFormat::Csv => csv::write(plan, &CameraPoses::new(plan, cell)?),
        ExportFormat::Urscript => {
            require_six_revolute(cell, format, "UR")?;
            Ok(urscript::write(plan, options))
        }
        ExportFormat::Rapid => {
            require_six_revolute(cell, format, "ABB")?;
            Ok(rapid::write(plan))
        }
    }
}

#[cfg(test)]
pub(crate) mod test_plans;
