//! The library's error: each stage's own error (mesh, sensor, cell, robot, pose file), an
//! option with a value that cannot be used, or output that cannot be written. Messages say
//! what is wrong and how to fix it, in the library's words (the CLI names its own flags).

use crate::cell::CellError;
use crate::kinematics::RobotError;
use crate::mesh::MeshError;
use crate::pose_file::PoseFileError;
use crate::sensor::SensorError;

/// Everything that can go wrong between the inputs and the written plan.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    Sensor(#[from] SensorError),
    #[error(transparent)]
    Cell(#[from] CellError),
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error(transparent)]
    PoseFile(#[from] PoseFileError),
    /// The part has no inspectable face: all lie on the fixture.
    #[error("{part}: no face is inspectable (all lie on the fixture)")]
    NothingInspectable { part: String },
    /// An option with a value that cannot be used; `option` names it as the library does.
    #[error("{option}: {problem}")]
    InvalidOption { option: &'static str, problem: String },
    /// A file or folder that cannot be written.
    #[error("{path}: {problem}")]
    Output { path: String, problem: String },
}

impl Error {
    /// An [`Error::InvalidOption`].
    pub fn invalid(option: &'static str, problem: impl Into<String>) -> Self {
        Error::InvalidOption {
            option,
            problem: problem.into(),
        }
    }
}
