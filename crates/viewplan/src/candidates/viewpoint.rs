//! Candidate inspection poses (design §4, steps 2–4): a camera at the standoff along each
//! sample's normal looking back at it — the viewpoint frame `H_O_Cj` — and the objectpoints
//! of eqs. 4–5, where the robot must bring the object (or the camera).

use super::poisson_disk::{poisson_disk_samples, SurfaceSample};
use crate::geometry::{viewing_frame, Pose};
use crate::surface::Surface;

/// One candidate inspection pose.
#[derive(Clone, Debug)]
pub struct Candidate {
    pub sample: SurfaceSample,
    /// Distance from the sample to the camera centre along the normal, metres.
    pub standoff: f64,
    /// `H_O_Cj`: the viewpoint frame (design §4, steps 2–3).
    pub camera_in_object: Pose,
}

impl Candidate {
    /// `H_C_Oj = (H_O_Cj)⁻¹`, the objectpoint (eq. 4).
    pub fn object_in_camera(&self) -> Pose {
        self.camera_in_object.inverse()
    }

    /// `H_W_Oj = H_W_C · H_C_Oj` (eq. 5): where the robot must bring the object.
    pub fn object_target_in_world(&self, camera_in_world: &Pose) -> Pose {
        camera_in_world * self.object_in_camera()
    }

    /// Where the camera must be in the world when the object is fixed at `H_W_O`.
    pub fn camera_target_in_world(&self, object_in_world: &Pose) -> Pose {
        object_in_world * self.camera_in_object
    }
}

/// How to generate candidates.
#[derive(Clone, Copy, Debug)]
pub struct CandidateOptions {
    /// `N`, the number of candidates.
    pub count: usize,
    /// Standoff in metres (`None`: the middle of the sensor's depth of field).
    pub standoff: f64,
    pub seed: u64,
    /// Dense samples drawn per final sample before elimination.
    pub oversampling: usize,
}

/// The candidates: `opts.count` samples, each with its viewpoint frame at the standoff.
pub fn generate(surface: &Surface, opts: &CandidateOptions) -> Vec<Candidate> {
    poisson_disk_samples(surface, opts.count, opts.seed, opts.oversampling)
        .into_iter()
        .map(|sample| {
            let n = sample.normal();
            let centre = sample.point() + n * opts.standoff;
            Candidate {
                sample,
                standoff: opts.standoff,
                camera_in_object: viewing_frame(centre, -n),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface as example;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn candidate_frames_and_objectpoints() {
        let s = example("hirth");
        let opts = CandidateOptions {
            count: 40,
            standoff: 0.525,
            seed: 1,
            oversampling: 20,
        };
        let cands = generate(&s, &opts);
        assert_eq!(cands.len(), 40);
        let camera_in_world = Pose::new(Vector3::new(0.0, -0.525, 0.15), Vector3::new(-1.2, 0.3, 0.1));
        for c in &cands {
            let r = c.camera_in_object.rotation.to_rotation_matrix();
            let m = r.matrix();
            // Orthonormal and right-handed.
            assert!((m.transpose() * m - nalgebra::Matrix3::identity()).abs().max() < 1e-12);
            assert!((m.determinant() - 1.0).abs() < 1e-12);
            let (x, y, z) = (
                m.column(0).into_owned(),
                m.column(1).into_owned(),
                m.column(2).into_owned(),
            );
            assert!((x - y.cross(&z)).norm() < 1e-12, "x = y × z");
            // z = −n, camera at the standoff along the normal.
            assert!((z + c.sample.normal()).norm() < 1e-12);
            let centre = Point3::from(c.camera_in_object.translation.vector);
            assert!(((centre - c.sample.point()).norm() - 0.525).abs() < 1e-12);
            // y is the object's +z made orthogonal (or +y when looking straight up/down).
            if z.z.abs() < 0.999 {
                assert!(y.z > 0.0 && y.dot(&z).abs() < 1e-12);
                assert!(
                    y.dot(&z.cross(&Vector3::z())).abs() < 1e-12,
                    "y lies in the plane of z and +z"
                );
            }
            // Eqs. 4–5 round trip: the object at H_W_Oj puts the camera at H_O_Cj.
            let h_w_o = c.object_target_in_world(&camera_in_world);
            let back = h_w_o.inverse() * camera_in_world;
            assert!(
                (back.to_homogeneous() - c.camera_in_object.to_homogeneous())
                    .abs()
                    .max()
                    < 1e-12
            );
            let h_w_c = c.camera_target_in_world(&h_w_o);
            assert!(
                (h_w_c.to_homogeneous() - camera_in_world.to_homogeneous())
                    .abs()
                    .max()
                    < 1e-12
            );
        }
    }
}
