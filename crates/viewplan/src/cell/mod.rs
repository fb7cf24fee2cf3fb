//! The inspection cell (design §5): the robot or stage, which of its links carries the object
//! (moving object, the default) or the sensor (moving sensor), the fixed pose of the other,
//! the object mount, the collision bodies and which of them occlude the view.
//!
//! - [`default_stage`]: the built-in cell, the paper's linear axis + rotary table + goniometer.
//! - [`mod@file`]: cell files (TOML), which override any value or bring a URDF robot.
//! - [`model`]: a cell with a part placed in it — `H_O_C(q)`, occluders and collisions at `q`.
//! - [`describe`]: the resolved cell as text.
//!
//! Frames: `H_W_O(q) = H_W_B · h(q) · H_E_O` for a moving object, with the sensor fixed at
//! `H_W_C`; `H_W_C(q) = H_W_B · h(q) · H_E_C` for a moving sensor, with the object fixed at
//! `H_W_O`. Either way the planner works with `H_O_C(q) = H_W_O⁻¹ · H_W_C`.

pub mod default_stage;
pub mod describe;
pub mod file;
pub mod model;

use serde::{Deserialize, Serialize};

use crate::collision::ColliderError;
use crate::geometry::Pose;
use crate::kinematics::{Chain, RobotError};
use crate::shape::Shape;

pub use model::CellModel;

/// Which side moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Setup {
    /// The object rides on the robot's tip link; the sensor is fixed.
    MovingObject,
    /// The sensor rides on the robot's tip link; the object is fixed.
    MovingSensor,
}

/// What a body is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attach {
    World,
    Link(usize),
}

/// A solid of the cell besides the links' own collision geometry.
#[derive(Clone, Debug)]
pub struct CellBody {
    pub name: String,
    pub attach: Attach,
    /// Shape frame in the attached frame.
    pub origin: Pose,
    pub shape: Shape,
    /// Does it block the sensor's view (design §3, condition 4)?
    pub occluder: bool,
}

/// A cell as configured, before a part is placed in it.
#[derive(Clone, Debug)]
pub struct Cell {
    pub name: String,
    /// Where the cell came from (`built-in default stage` or a file path).
    pub source: String,
    pub setup: Setup,
    pub chain: Chain,
    /// `H_W_B`.
    pub base_in_world: Pose,
    /// Moving object: the object's placement frame in the tip link. Moving sensor: `H_E_C`.
    pub mount: Pose,
    /// Moving object: `H_W_C`. Moving sensor: the object's placement frame in the world.
    pub fixed: Pose,
    pub bodies: Vec<CellBody>,
    /// Links whose collision geometry does not occlude the view.
    pub non_occluding_links: Vec<usize>,
    /// Extra pairs (body or link names; `object` is the part) allowed to touch.
    pub allowed: Vec<(String, String)>,
    /// Bodies closer than this collide, metres.
    pub clearance: f64,
    /// Settle time after each move, seconds (design §7).
    pub settle_time: f64,
    /// Time the sensor needs at each pose to acquire, seconds (design §8b); the dwell at a
    /// pose is `settle_time + exposure_time`.
    pub exposure_time: f64,
    /// Home configuration (start and end of the tour).
    pub home: Vec<f64>,
}

/// A cell that cannot be used, with the file it came from.
#[derive(Debug, thiserror::Error)]
#[error("{source_name}: {problem}")]
pub struct CellError {
    /// The cell file, or `built-in default stage`.
    pub source_name: String,
    pub problem: CellProblem,
}

/// What is wrong with a cell, and where.
#[derive(Debug, thiserror::Error)]
pub enum CellProblem {
    #[error("cannot read the cell file ({0})")]
    Unreadable(String),
    #[error("invalid cell file: {0}")]
    Syntax(String),
    /// A key or section with a value that cannot be used; `key` names it as the file does.
    #[error("{key}: {problem}")]
    Key { key: String, problem: String },
    #[error("key `urdf`: {0}")]
    Robot(Box<RobotError>),
    /// A body's or link's shape that cannot be built (mesh file, convex hull).
    #[error("{owner}: {source}")]
    Shape {
        owner: String,
        #[source]
        source: Box<ColliderError>,
    },
    #[error("{part}: cannot build the part's collision mesh ({problem})")]
    PartMesh { part: String, problem: String },
}

impl CellProblem {
    /// A problem with the key or section `key`.
    pub fn key(key: impl Into<String>, problem: impl Into<String>) -> Self {
        CellProblem::Key {
            key: key.into(),
            problem: problem.into(),
        }
    }
}
