//! The library's error: each stage's own error (mesh, sensor, cell, robot, pose file), an
//! option with a value that cannot be used, or output that cannot be written. Messages say
//! what is wrong and how to fix it, in the library's words (the CLI names its own flags).

use crate::cell::CellError;
use crate::kinematics::RobotError;
use crate::mesh::MeshError;
use crate::pose_file::PoseFileError;
use crate::sensor::SensorError;

/// Everything that can go wrong between the inputs and the written plan. The stages' own
/// errors are boxed: an `Error` travels through every `Result` of the pipeline, and the
/// common case is that there is none.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Mesh(Box<MeshError>),
    #[error(transparent)]
    Sensor(Box<SensorError>),
    #[error(transparent)]
    Cell(Box<CellError>),
    #[error(transparent)]
    Robot(Box<RobotError>),
    #[error(transparent)]
    PoseFile(Box<PoseFileError>),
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

macro_rules! boxed_from {
    ($($source:ty => $variant:ident),*) => {
        $(impl From<$source> for Error {
            fn from(e: $source) -> Self {
                Error::$variant(Box::new(e))
            }
        })*
    };
}

boxed_from!(MeshError => Mesh, SensorError => Sensor, CellError => Cell, RobotError => Robot, PoseFileError => PoseFile);

impl Error {
    /// An [`Error::InvalidOption`].
    pub fn invalid(option: &'static str, problem: impl Into<String>) -> Self {
        Error::InvalidOption {
            option,
            problem: problem.into(),
        }
    }
}
