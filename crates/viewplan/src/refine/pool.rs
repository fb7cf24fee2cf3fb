//! The refined set: the configurations that go on to the set cover, each with where it came
//! from and its achieved visibility column, and the report on each refined candidate.

use serde::Serialize;

use super::objective::Objective;
use crate::bitset::BitSet;
use crate::feasibility::Reason;
use crate::geometry::Pose;
use crate::visibility::VisibilityMatrix;

/// Where a pose of the refined set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "candidate")]
pub enum PoseOrigin {
    /// A feasible candidate, as checked.
    Feasible(usize),
    /// An unfeasible candidate clamped to the limits (BC).
    Clamped(usize),
    /// An unfeasible candidate refined by BO.
    Refined(usize),
    /// A random configuration (WS, and the global method's pool).
    Sampled,
    /// A view aimed at faces the pool missed (global method, adaptive candidates).
    Aimed,
    /// A configuration found by column generation (global method).
    Generated,
}

/// The configurations that go on to set cover, with their achieved visibility.
#[derive(Clone, Debug)]
pub struct PosePool {
    pub q: Vec<Vec<f64>>,
    pub camera_in_object: Vec<Pose>,
    pub origin: Vec<PoseOrigin>,
    pub visibility: VisibilityMatrix,
}

impl PosePool {
    /// An empty pool over `faces` faces.
    pub fn new(faces: usize) -> Self {
        PosePool {
            q: Vec::new(),
            camera_in_object: Vec::new(),
            origin: Vec::new(),
            visibility: VisibilityMatrix::new(faces),
        }
    }

    /// Adds configuration `q`, its camera pose in the object frame and its column.
    pub fn push(&mut self, q: Vec<f64>, camera_in_object: Pose, origin: PoseOrigin, column: BitSet) {
        self.camera_in_object.push(camera_in_object);
        self.q.push(q);
        self.origin.push(origin);
        self.visibility.push(column);
    }

    pub fn len(&self) -> usize {
        self.q.len()
    }

    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }
}

/// The report on one refined (BO) or clamped (BC) candidate.
#[derive(Clone, Debug, Serialize)]
pub struct RefinedPose {
    pub candidate: usize,
    pub reason: Reason,
    /// `q_j`, the unbounded IK solution.
    pub start_q: Vec<f64>,
    /// The BC point `clamp(q_j)`.
    pub clamped_q: Vec<f64>,
    /// `q_j*` (the clamped point for BC).
    pub q: Vec<f64>,
    /// The objective at the BC point.
    pub before: Objective,
    /// The objective at `q_j*`.
    pub after: Objective,
    pub evaluations: usize,
    pub colliding_evaluations: usize,
    /// Dropped: it collides (BC) or no collision-free point was found (BO).
    pub dropped: bool,
    pub seconds: f64,
}
