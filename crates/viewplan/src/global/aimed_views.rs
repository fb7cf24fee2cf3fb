//! Views aimed at one face (design §6, global: adaptive pool): a camera looking at the face's
//! centroid from directions within a cone around its normal, at standoffs across the depth of
//! field — not only the candidates' single direction and middle standoff (design §4), since a
//! face in a pocket or under an overhang may be seen only obliquely, or only from near.

use nalgebra::{Unit, Vector3};
use rand::Rng;

use crate::kinematics::ViewTarget;
use crate::sensor::Sensor;
use crate::surface::Surface;

/// Share of the depth of field kept clear at each end, so the IK's depth error (design §5)
/// leaves the face inside it.
const DEPTH_MARGIN: f64 = 0.1;

/// `count` views of face `face`: the first along its normal at the middle of the depth of
/// field; the others tilted from the normal by up to `cone` radians (uniform over the
/// spherical cap) at a random azimuth, with standoffs stratified over the depth of field.
pub fn aimed_views(
    surface: &Surface,
    sensor: &Sensor,
    face: usize,
    count: usize,
    cone: f64,
    rng: &mut impl Rng,
) -> Vec<ViewTarget> {
    let n = surface.normals[face].normalize();
    let point = surface.centroids[face];
    let [near, far] = sensor.depth_of_field;
    let (lo, hi) = (
        near + DEPTH_MARGIN * (far - near),
        far - DEPTH_MARGIN * (far - near),
    );
    // Any two unit vectors orthogonal to n and to each other.
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    (0..count)
        .map(|k| {
            let (direction, standoff) = if k == 0 {
                (n, sensor.standoff())
            } else {
                let cos_tilt = 1.0 - rng.random::<f64>() * (1.0 - cone.cos());
                let sin_tilt = (1.0 - cos_tilt * cos_tilt).max(0.0).sqrt();
                let azimuth = rng.random::<f64>() * std::f64::consts::TAU;
                let d = n * cos_tilt + (u * azimuth.cos() + v * azimuth.sin()) * sin_tilt;
                let stratum = (k - 1) as f64 + rng.random::<f64>();
                (d, lo + stratum / (count - 1) as f64 * (hi - lo))
            };
            ViewTarget {
                point,
                heading: Unit::new_normalize(-direction),
                standoff,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface;
    use rand::SeedableRng;

    #[test]
    fn views_look_at_the_face_within_the_cone_and_the_depth_of_field() {
        let s = example_surface("gear");
        let sensor = Sensor::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let cone = 40f64.to_radians();
        for face in [0, 17, 500] {
            let views = aimed_views(&s, &sensor, face, 9, cone, &mut rng);
            assert_eq!(views.len(), 9);
            let n = s.normals[face].normalize();
            // The first looks straight down the normal from the middle of the depth of field.
            assert!((views[0].heading.dot(&n) + 1.0).abs() < 1e-12);
            assert!((views[0].standoff - sensor.standoff()).abs() < 1e-12);
            let mut standoffs: Vec<f64> = views[1..].iter().map(|v| v.standoff).collect();
            for v in &views {
                assert_eq!(v.point, s.centroids[face]);
                let tilt = (-v.heading.dot(&n)).clamp(-1.0, 1.0).acos();
                assert!(tilt <= cone + 1e-9, "tilt {}°", tilt.to_degrees());
                assert!(v.standoff > 0.385 && v.standoff < 0.665, "{}", v.standoff);
            }
            // Stratified: one standoff in each eighth of the usable depth.
            standoffs.sort_by(f64::total_cmp);
            for (k, d) in standoffs.iter().enumerate() {
                let lo = 0.385 + k as f64 * 0.035;
                assert!(*d >= lo - 1e-12 && *d <= lo + 0.035 + 1e-12, "{k}: {d}");
            }
        }
    }
}
