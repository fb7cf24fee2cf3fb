//! What the visibility predicate (design §3) sets up once per camera pose and reuses for
//! every face: the camera's and the projector's centres and inverse poses in the object frame
//! `O`, and per device the cell occluders that may come between it and the part. An occluder
//! whose ball is clear of every segment from the device to the start points' ball blocks
//! none of them, so condition 4 skips it for this pose (skipped, not changed).

use nalgebra::Point3;

use super::occluder::{Occluder, OccluderInSight, OccluderSubset};
use crate::geometry::Pose;

/// Per device, the occluders of a [`PoseContext`] that may block a segment to one cluster's
/// faces.
#[derive(Clone, Copy)]
pub(super) struct NearbyOccluders {
    pub camera: OccluderSubset,
    pub projector: OccluderSubset,
}

impl NearbyOccluders {
    /// Nothing known: for faces asked one at a time.
    pub const ALL: NearbyOccluders = NearbyOccluders {
        camera: OccluderSubset::ALL,
        projector: OccluderSubset::ALL,
    };
}

/// A device (the projector) placed for one pose.
pub(super) struct PlacedDevice {
    /// `H_P_O`: object frame to device frame.
    pub to_device: Pose,
    pub centre: Point3<f64>,
    /// The occluders that may block a segment from the part to this device, as seen from it.
    pub occluders: Vec<OccluderInSight>,
}

/// The per-pose constants of the predicate; see the module.
pub(super) struct PoseContext {
    /// `H_C_O`: object frame to camera frame.
    pub to_camera: Pose,
    pub camera_centre: Point3<f64>,
    pub camera_occluders: Vec<OccluderInSight>,
    pub projector: Option<PlacedDevice>,
}

impl PoseContext {
    /// The context of the camera pose `camera_in_object` (`H_O_C`), with the projector at
    /// `projector_in_camera` (`H_C_P`) if the sensor has one, for shadow segments starting
    /// within the ball `(centre, radius)` (the part's, or one point's).
    pub fn new(
        camera_in_object: &Pose,
        projector_in_camera: Option<&Pose>,
        occluders: &[Occluder],
        (part_centre, part_radius): (Point3<f64>, f64),
    ) -> Self {
        let between = |eye: &Point3<f64>| {
            occluders
                .iter()
                .filter(|o| o.may_block_between(eye, &part_centre, part_radius))
                .map(|o| OccluderInSight::new(o.clone(), *eye))
                .collect()
        };
        let projector = projector_in_camera.map(|h_c_p| {
            let h_o_p = camera_in_object * h_c_p;
            let centre = Point3::from(h_o_p.translation.vector);
            PlacedDevice {
                to_device: h_o_p.inverse(),
                occluders: between(&centre),
                centre,
            }
        });
        let camera_centre = Point3::from(camera_in_object.translation.vector);
        PoseContext {
            to_camera: camera_in_object.inverse(),
            camera_occluders: between(&camera_centre),
            camera_centre,
            projector,
        }
    }
}
