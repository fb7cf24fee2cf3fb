//! A device's viewing cone, conditions 1–2 of design §3: the depth of field along the optical
//! axis `+z` and the image bounds `|x| ≤ z·tan(fov_x/2)`, `|y| ≤ z·tan(fov_y/2)`, all in the
//! device frame (metres).

use nalgebra::Point3;

/// The constants of conditions 1–2 for one device (camera or projector).
#[derive(Clone, Copy, Debug)]
pub struct ViewCone {
    pub tan_x: f64,
    pub tan_y: f64,
    pub near: f64,
    pub far: f64,
}

impl ViewCone {
    /// A cone of full angles `fov` (radians) and depths `near..=far`.
    pub fn new(fov: [f64; 2], near: f64, far: f64) -> Self {
        ViewCone {
            tan_x: (0.5 * fov[0]).tan(),
            tan_y: (0.5 * fov[1]).tan(),
            near,
            far,
        }
    }

    /// Conditions 1–2 for a point `q` in the device frame (false for a NaN coordinate).
    #[inline]
    pub fn admits(&self, q: &Point3<f64>) -> bool {
        q.z >= self.near
            && q.z <= self.far
            && q.z > 0.0
            && q.x.abs() <= self.tan_x * q.z
            && q.y.abs() <= self.tan_y * q.z
    }

    /// True only when no point of the ball of centre `q` (device frame) and radius `r` is
    /// admitted: the whole ball lies beyond one depth limit or one image border. Conservative
    /// by a margin far above the rounding of [`admits`](Self::admits), so culling a ball never
    /// drops a point that `admits` would keep.
    pub fn excludes_ball(&self, q: &Point3<f64>, r: f64) -> bool {
        let r = with_margin(q, r);
        if q.z + r < self.near || q.z - r > self.far || q.z + r <= 0.0 {
            return true;
        }
        let side = |c: f64, t: f64| t.is_finite() && beyond_side(c, t, q.z) > r;
        side(q.x, self.tan_x) || side(q.y, self.tan_y)
    }

    /// True only when every point of the ball of centre `q` (device frame) and radius `r` is
    /// admitted: the whole ball lies within the depth limits and inside the four image
    /// borders. Conservative by the same margin as [`excludes_ball`](Self::excludes_ball), so
    /// a point of the ball that [`admits`](Self::admits) computes on is admitted.
    pub fn holds_ball(&self, q: &Point3<f64>, r: f64) -> bool {
        let r = with_margin(q, r);
        if !(q.z - r >= self.near && q.z + r <= self.far && q.z - r > 0.0) {
            return false;
        }
        // An infinite `tan` (a full angle of 180° or more) bounds nothing on that side.
        let inside = |c: f64, t: f64| !t.is_finite() || -beyond_side(c, t, q.z) > r;
        inside(q.x, self.tan_x) && inside(q.y, self.tan_y)
    }
}

/// A ball's radius `r` about `q` grown by the margin of both ball tests, far above the
/// rounding of [`ViewCone::admits`].
fn with_margin(q: &Point3<f64>, r: f64) -> f64 {
    r + 1e-9 * (1.0 + q.coords.norm() + r)
}

/// The signed distance of the point `(c, z)` beyond the side plane `|c| = t·z` of one image
/// axis (negative inside the image).
fn beyond_side(c: f64, t: f64, z: f64) -> f64 {
    (c.abs() - t * z) / (1.0 + t * t).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn an_excluded_ball_holds_no_admitted_point() {
        let cone = ViewCone::new([40f64.to_radians(), 25f64.to_radians()], 0.35, 0.7);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut excluded, mut admitted_points) = (0, 0);
        for _ in 0..4000 {
            let q = Point3::new(
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.4..0.4),
                rng.random_range(-0.2..1.0),
            );
            let r = rng.random_range(0.0..0.1);
            if !cone.excludes_ball(&q, r) {
                continue;
            }
            excluded += 1;
            for _ in 0..50 {
                let d = nalgebra::Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if d.norm() > 1.0 {
                    continue;
                }
                admitted_points += usize::from(cone.admits(&(q + d * r)));
            }
        }
        assert!(excluded > 1000, "the test excludes balls: {excluded}");
        assert_eq!(admitted_points, 0);
        // A ball straddling the near plane, inside the image: not excluded.
        assert!(!cone.excludes_ball(&Point3::new(0.0, 0.0, 0.34), 0.02));
        // Just beyond the far plane, and just beyond the +x border.
        assert!(cone.excludes_ball(&Point3::new(0.0, 0.0, 0.75), 0.02));
        let x = 0.5 * (20f64.to_radians().tan());
        assert!(cone.excludes_ball(&Point3::new(x + 0.05, 0.0, 0.5), 0.02));
        assert!(!cone.excludes_ball(&Point3::new(x + 0.01, 0.0, 0.5), 0.02));
    }

    #[test]
    fn a_held_ball_holds_only_admitted_points() {
        let cone = ViewCone::new([40f64.to_radians(), 25f64.to_radians()], 0.35, 0.7);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let (mut held, mut tested) = (0, 0);
        for _ in 0..4000 {
            let q = Point3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.2..0.2),
                rng.random_range(0.2..0.9),
            );
            let r = rng.random_range(0.0..0.1);
            if !cone.holds_ball(&q, r) {
                continue;
            }
            held += 1;
            assert!(!cone.excludes_ball(&q, r));
            // Points inside the ball and on its sphere.
            for _ in 0..50 {
                let d = nalgebra::Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if d.norm() > 1.0 || d.norm() < 1e-3 {
                    continue;
                }
                for p in [q + d * r, q + d.normalize() * r] {
                    assert!(cone.admits(&p), "{p} of the ball ({q}, {r}) is not admitted");
                    tested += 1;
                }
            }
        }
        assert!(
            held > 200 && tested > 10_000,
            "{held} balls held, {tested} points"
        );
        // Just inside the near and far planes and the +x border; a hair beyond each.
        let x = 0.5 * (20f64.to_radians().tan());
        let across = 0.02 * (1.0 + 20f64.to_radians().tan().powi(2)).sqrt();
        assert!(cone.holds_ball(&Point3::new(0.0, 0.0, 0.371), 0.02));
        assert!(!cone.holds_ball(&Point3::new(0.0, 0.0, 0.369), 0.02));
        assert!(cone.holds_ball(&Point3::new(0.0, 0.0, 0.679), 0.02));
        assert!(!cone.holds_ball(&Point3::new(0.0, 0.0, 0.681), 0.02));
        assert!(cone.holds_ball(&Point3::new(x - across - 1e-4, 0.0, 0.5), 0.02));
        assert!(!cone.holds_ball(&Point3::new(x - across + 1e-4, 0.0, 0.5), 0.02));
        // A NaN holds nothing.
        assert!(!cone.holds_ball(&Point3::new(f64::NAN, 0.0, 0.5), 0.01));
    }
}
