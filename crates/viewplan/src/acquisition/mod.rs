//! Acquisition (design §1, the method's second half; §8b "Acquisition"): the point clouds a
//! plan's poses record. [`Scanner`] simulates a structured-light scan at the joint values
//! the stage really reached ([`PositioningError`] draws them from the commanded ones), with
//! depth noise ([`DepthNoise`]) and the background the cell's bodies give; [`PointCloud`] is
//! one scan in the camera frame with its binary PLY file; [`scan_plan`] scans every pose of
//! a plan (rebuilt from plan.json by [`scene_of_plan`]) and writes scans.json's content.

pub mod depth_noise;
pub mod part_warp;
pub mod plan_scans;
pub mod plan_scene;
pub mod point_cloud;
pub mod positioning_error;
pub mod ray_cast;
pub mod scans_folder;
pub mod simulated_scan;

pub use depth_noise::DepthNoise;
pub use part_warp::warped_part;
pub use plan_scans::{scan_plan, PlanScans, ScanEntry, ScansFile, Simulation, SCANS_SCHEMA};
pub use plan_scene::scene_of_plan;
pub use point_cloud::{PointCloud, PointSource};
pub use positioning_error::PositioningError;
pub use scans_folder::read_scans;
pub use simulated_scan::{ScanOptions, Scanner, DEFAULT_SUBSAMPLE};

/// What can keep a plan from being scanned.
#[derive(Debug, thiserror::Error)]
pub enum AcquisitionError {
    /// plan.json cannot be used.
    #[error("{path}: {problem}")]
    Plan { path: String, problem: String },
    /// The plan's mesh, cell or sensor cannot be read or built.
    #[error("{0}")]
    Input(String),
    /// An option's value is outside its range.
    #[error("{0}")]
    Option(String),
}
