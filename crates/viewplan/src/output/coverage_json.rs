//! JSON of a coverage check (`viewplan coverage --out`): the part, the sensor, each pose with
//! the faces it sees, the union coverage and per-face hit counts. Its `poses` list reads back
//! as a pose file.

use serde::Serialize;

use super::stage_json::MeshSummary;
use crate::geometry::{pose_to_rows, Pose, RowMajor4};
use crate::sensor::Sensor;
use crate::surface::Surface;
use crate::visibility::{Coverage, VisibilityMatrix};

/// JSON of one pose of a coverage check.
#[derive(Serialize)]
pub struct CoveragePose {
    pub camera_in_object: RowMajor4,
    pub faces_visible: usize,
}

/// JSON of a coverage check.
#[derive(Serialize)]
pub struct CoverageReport {
    pub mesh: MeshSummary,
    pub sensor: Sensor,
    pub poses: Vec<CoveragePose>,
    pub coverage: Coverage,
    pub face_hits: Vec<u32>,
}

impl CoverageReport {
    pub fn new(
        surface: &Surface,
        sensor: &Sensor,
        poses: &[Pose],
        matrix: &VisibilityMatrix,
        coverage: Coverage,
    ) -> Self {
        CoverageReport {
            mesh: MeshSummary::of(surface),
            sensor: sensor.clone(),
            poses: poses
                .iter()
                .enumerate()
                .map(|(j, p)| CoveragePose {
                    camera_in_object: pose_to_rows(p),
                    faces_visible: matrix.column(j).count(),
                })
                .collect(),
            coverage,
            face_hits: matrix.face_hits(&matrix.all_poses()),
        }
    }
}
