//! Questions about single points from one pose, beside the columns of [`Visibility`]: the
//! predicate of design §3 (conditions 1–5) at points that need not be face centroids (the
//! feasibility check's target point, a simulated scan's pixel hits on the part), the part's
//! exact segment test on its own, and which cell occluder hides a face (the reason the
//! reachable-surface stage gives). None of them uses the clear-cone certificates: each
//! segment is traversed, so a point's answer is the brute-force predicate's.

use nalgebra::{Point3, Vector3};

use super::{Settled, Visibility};
use crate::geometry::Pose;
use crate::visibility::clear_cones::NO_CERTIFICATE;
use crate::visibility::occluder::Occluder;
use crate::visibility::pose_context::NearbyOccluders;

impl Visibility {
    /// The visibility predicate (conditions 1–5) for a point `p` with unit normal `n` on the
    /// part, from the camera pose `camera_in_object` (`H_O_C`), with cell occluders.
    pub fn point_visible(
        &self,
        p: &Point3<f64>,
        n: &Vector3<f64>,
        camera_in_object: &Pose,
        occluders: &[Occluder],
    ) -> bool {
        let reach = n.norm() * self.eps * (1.0 + 1e-9) + 1e-12;
        let ctx = self.context_within(camera_in_object, occluders, (*p, reach));
        self.visible_with(&ctx, p, n, NO_CERTIFICATE, NearbyOccluders::ALL, Settled::NOTHING)
    }

    /// The predicate (conditions 1–5) at many points of the part (each within its bounding
    /// ball: points on its triangles), all from one camera pose: [`point_visible`] with the
    /// pose's set-up made once. For simulated scans, where each camera pixel's hit on the part
    /// is such a point.
    ///
    /// [`point_visible`]: Self::point_visible
    pub fn points_visible(
        &self,
        points: &[(Point3<f64>, Vector3<f64>)],
        camera_in_object: &Pose,
        occluders: &[Occluder],
    ) -> Vec<bool> {
        let ctx = self.context(camera_in_object, occluders);
        points
            .iter()
            .map(|(p, n)| {
                self.visible_with(&ctx, p, n, NO_CERTIFICATE, NearbyOccluders::ALL, Settled::NOTHING)
            })
            .collect()
    }

    /// True when no triangle of the part meets the closed segment `a–b` (exact).
    pub fn part_segment_clear(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        self.shadow.segment_clear(a, b)
    }

    /// The shadow segments' start offset `ε` along a face's normal (design §3, condition 4).
    pub fn start_offset(&self) -> f64 {
        self.eps
    }

    /// The first of `occluders` that blocks face `face`'s shadow segment to the camera or to
    /// the projector from `camera_in_object` — why a face that faces the sensor is not seen.
    pub fn blocking_occluder(
        &self,
        face: usize,
        camera_in_object: &Pose,
        occluders: &[Occluder],
    ) -> Option<usize> {
        let ctx = self.context(camera_in_object, &[]);
        let start = self.centroids[face] + self.normals[face] * self.eps;
        let mut centres = vec![ctx.camera_centre];
        centres.extend(ctx.projector.as_ref().map(|d| d.centre));
        occluders
            .iter()
            .position(|o| centres.iter().any(|c| o.blocks(c, &start)))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::geometry::{sphere_poses, viewing_frame};
    use crate::sensor::Sensor;
    use crate::test_support::{cube, example_surface};
    use crate::visibility::OccluderShape;

    /// At each face's centroid and normal, the point predicate is the column's answer (which
    /// skips segments by certified clear cones and culls whole clusters): on the gear from 12
    /// poses with the default sensor, camera and projector, and with a plate in the way of
    /// every other one. Clusters seen from several poses have their cones proved by then.
    #[test]
    fn at_face_centroids_the_point_predicate_is_the_column() {
        let s = example_surface("gear");
        let vis = Visibility::new(&s, &Sensor::default());
        let centre = s.bbox_center();
        let plate = Arc::new(OccluderShape::Cuboid {
            half_extents: Vector3::new(0.02, 0.02, 0.002),
        });
        let poses = sphere_poses(centre, 0.5, 12);
        let points: Vec<(Point3<f64>, Vector3<f64>)> = (0..s.face_count())
            .map(|f| (s.centroids[f], s.normals[f]))
            .collect();
        let (mut seen_total, mut hidden_by_plate) = (0, 0);
        for (k, pose) in poses.iter().enumerate() {
            // Every other pose has the plate halfway between the camera and the part.
            let between = Point3::from((pose.translation.vector + centre.coords) * 0.5);
            let occluders: Vec<Occluder> = if k % 2 == 1 {
                vec![Occluder::new(
                    plate.clone(),
                    Pose::translation(between.x, between.y, between.z),
                )]
            } else {
                Vec::new()
            };
            let column = vis.column(pose, &occluders);
            let many = vis.points_visible(&points, pose, &occluders);
            for (f, (p, n)) in points.iter().enumerate() {
                let one = vis.point_visible(p, n, pose, &occluders);
                assert_eq!(one, column.get(f), "pose {k}, face {f}");
                assert_eq!(many[f], one, "pose {k}, face {f}");
            }
            seen_total += column.count();
            if !occluders.is_empty() {
                hidden_by_plate += vis.column(pose, &[]).count() - column.count();
            }
        }
        assert!(hidden_by_plate > 0, "the plate hides faces");
        assert!(seen_total > 0, "the poses see some of the gear");
        assert!(vis.clear_cones.proved() > 0, "later columns used certificates");
    }

    /// A plate between the camera and the cube's top: the top faces' segments are blocked by
    /// it (occluder 1 of the list, the one aside is 0), and the part's own segment test still
    /// calls them clear; without the plate in the list nothing blocks them.
    #[test]
    fn the_plate_in_the_way_is_the_blocking_occluder() {
        let s = cube();
        let sensor = Sensor {
            projector: None,
            ..Default::default()
        };
        let vis = Visibility::new(&s, &sensor);
        let eye = Point3::new(0.0, 0.0, 0.55);
        let pose = viewing_frame(eye, -Vector3::z());
        let plate = Arc::new(OccluderShape::Cuboid {
            half_extents: Vector3::new(0.1, 0.1, 0.002),
        });
        let aside = Occluder::new(plate.clone(), Pose::translation(0.3, 0.0, 0.3));
        let between = Occluder::new(plate, Pose::translation(0.0, 0.0, 0.3));
        let top: Vec<usize> = (0..s.face_count()).filter(|&f| s.normals[f].z > 0.99).collect();
        assert_eq!(top.len(), 2);
        let both = [aside.clone(), between];
        for &f in &top {
            assert_eq!(vis.blocking_occluder(f, &pose, &both), Some(1), "face {f}");
            assert_eq!(vis.blocking_occluder(f, &pose, &both[..1]), None, "face {f}");
            let start = s.centroids[f] + s.normals[f] * vis.start_offset();
            assert!(vis.part_segment_clear(&eye, &start), "face {f}");
            assert!(!vis.point_visible(&s.centroids[f], &s.normals[f], &pose, &both));
            assert!(vis.point_visible(&s.centroids[f], &s.normals[f], &pose, &both[..1]));
        }
        // A bottom face's segment to the camera runs through the cube itself.
        let bottom = (0..s.face_count()).find(|&f| s.normals[f].z < -0.99).unwrap();
        let start = s.centroids[bottom] + s.normals[bottom] * vis.start_offset();
        assert!(!vis.part_segment_clear(&eye, &start));
    }
}
