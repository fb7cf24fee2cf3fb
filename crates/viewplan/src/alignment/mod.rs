//! Alignment (design §1, the method's second half; §8b "Alignment"): scans brought into the
//! object frame by forward kinematics of the joint values they were recorded at, cleaned of
//! background by silhouette masking, refined by robust point-to-plane ICP against the model,
//! and merged into one cloud whose coverage of the part is measured.

pub mod align_scans;
pub mod alignment_report;
pub mod joint_offsets;
pub mod merged_cloud;
pub mod model_samples;
pub mod multi_view_icp;
pub mod point_to_plane_icp;
pub mod silhouette_mask;

pub use align_scans::{
    align_scans, check_scans_match_plan, AlignOptions, Alignment, Correction, MultiViewSummary, PoseError,
    ScanAlignment, DEFAULT_POSITIONING_ERROR,
};
pub use alignment_report::alignment_report;
pub use joint_offsets::JointOffsets;
pub use model_samples::{ModelSamples, NearestSample};
pub use multi_view_icp::{align_jointly, MultiViewOptions, MultiViewResult, ViewToAlign};
pub use point_to_plane_icp::{align_to_model, IcpOptions, IcpResult, PoseParameters, RigidCorrection};
pub use silhouette_mask::Silhouette;
