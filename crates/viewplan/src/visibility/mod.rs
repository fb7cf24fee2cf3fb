//! Which faces a sensor pose measures (design §3): the visibility predicate, the visibility
//! matrix `V` (eqs. 6–7) and coverage.
//!
//! - [`bvh`]: rendering rays (closest hits) on the part's triangles.
//! - [`occluder`]: the cell's solids that block the view.
//! - [`view_cone`]: conditions 1–2 (depth of field, image bounds) for one device.
//! - [`face_clusters`]: the faces in BVH leaf order, in clusters a pose can cull at once.
//! - [`segment_triangle`], [`segment_bvh`]: condition 4, shadow segments decided exactly.
//! - [`clear_cones`]: per face, directions in which condition 4 certainly holds (proved by
//!   descending `cone_hierarchy`).
//! - [`predicate`]: conditions 1–5 for one face and one pose, a column, a matrix; what it
//!   sets up once per pose (centres, inverse poses, occluders in sight) is `pose_context`.
//! - [`matrix`]: `V`, one bit column per pose.
//! - [`coverage`]: `COV` by face count and by area over the inspectable set.
//! - [`mod@cad_face_coverage`]: coverage by area per CAD face of a STEP part.
//!
//! Poses are independent, so matrices are computed in parallel over poses (rayon) and are
//! identical at any thread count.

pub mod box_hierarchy;
pub mod bvh;
pub mod cad_face_coverage;
pub mod clear_cones;
mod cone_hierarchy;
pub mod coverage;
pub mod face_clusters;
pub mod matrix;
pub mod occluder;
mod pose_context;
pub mod predicate;
pub mod segment_bvh;
pub mod segment_triangle;
pub mod view_cone;

pub use bvh::TriangleBvh;
pub use cad_face_coverage::{cad_face_coverage, CadFaceCoverage};
pub use coverage::{Coverage, InspectableSet};
pub use matrix::VisibilityMatrix;
pub use occluder::{Occluder, OccluderShape};
pub use predicate::Visibility;
pub use segment_bvh::SegmentMesh;
pub use segment_triangle::ShadowMesh;
