//! Timing of one straight joint-space segment (design §8b): a rest-to-rest trapezoidal
//! velocity profile with the joints synchronised. All joints follow one progress `s(t)`,
//! `q(t) = a + s(t)·(b − a)`, so the path stays the straight line the collision check
//! sampled; `s` accelerates at `A`, cruises at `V` and decelerates, with
//! `V = min_l v_l / |Δq_l|` and `A = min_l a_l / |Δq_l|` so that no joint exceeds its speed
//! or acceleration limit. Under these limits the trapezoid is the time-optimal profile of `s`
//! (it is what a UR `movej` or an ABB `MoveAbsJ` does between two joint targets).

use serde::{Deserialize, Serialize};

/// The profile of one segment, in units of progress `s ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trapezoid {
    /// Seconds from rest to rest.
    pub duration: f64,
    /// Seconds of acceleration (and of deceleration).
    pub accel_time: f64,
    /// Largest progress rate reached, 1/s.
    pub peak_rate: f64,
    /// Progress acceleration, 1/s².
    pub accel: f64,
}

impl Trapezoid {
    /// The fastest synchronised profile from `a` to `b` under per-joint `velocities` and
    /// `accelerations` (all positive).
    pub fn between(a: &[f64], b: &[f64], velocities: &[f64], accelerations: &[f64]) -> Trapezoid {
        let mut v = f64::INFINITY;
        let mut acc = f64::INFINITY;
        for l in 0..a.len() {
            let d = (b[l] - a[l]).abs();
            if d > 0.0 {
                v = v.min(velocities[l] / d);
                acc = acc.min(accelerations[l] / d);
            }
        }
        if !v.is_finite() {
            return Trapezoid {
                duration: 0.0,
                accel_time: 0.0,
                peak_rate: 0.0,
                accel: 0.0,
            };
        }
        if v * v / acc >= 1.0 {
            // Triangular: the cruise speed is never reached.
            let t = (1.0 / acc).sqrt();
            Trapezoid {
                duration: 2.0 * t,
                accel_time: t,
                peak_rate: acc * t,
                accel: acc,
            }
        } else {
            let t = v / acc;
            Trapezoid {
                duration: 1.0 / v + t,
                accel_time: t,
                peak_rate: v,
                accel: acc,
            }
        }
    }

    /// Progress `s(t)`, clamped to `[0, 1]` outside the segment.
    pub fn progress(&self, t: f64) -> f64 {
        if self.duration == 0.0 || t >= self.duration {
            return 1.0;
        }
        if t <= 0.0 {
            return 0.0;
        }
        let (ta, a, v) = (self.accel_time, self.accel, self.peak_rate);
        if t < ta {
            0.5 * a * t * t
        } else if t <= self.duration - ta {
            0.5 * a * ta * ta + v * (t - ta)
        } else {
            let r = self.duration - t;
            1.0 - 0.5 * a * r * r
        }
    }

    /// Progress rate `ṡ(t)`; joint `l` moves at `ṡ(t)·Δq_l`.
    pub fn rate(&self, t: f64) -> f64 {
        if t <= 0.0 || t >= self.duration {
            return 0.0;
        }
        let ta = self.accel_time;
        if t < ta {
            self.accel * t
        } else if t <= self.duration - ta {
            self.peak_rate
        } else {
            self.accel * (self.duration - t)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_and_triangle_by_hand() {
        // One joint, 1 rad at 0.5 rad/s and 1 rad/s²: 0.5 s up (0.125 rad), 1.5 s at speed
        // (0.75 rad), 0.5 s down — 2.5 s.
        let p = Trapezoid::between(&[0.0], &[1.0], &[0.5], &[1.0]);
        assert!((p.duration - 2.5).abs() < 1e-12 && (p.accel_time - 0.5).abs() < 1e-12);
        assert!((p.progress(0.5) - 0.125).abs() < 1e-12);
        assert!((p.progress(2.0) - 0.875).abs() < 1e-12);
        assert_eq!(p.progress(2.5), 1.0);
        assert!((p.rate(1.0) - 0.5).abs() < 1e-12);
        // 0.1 rad at the same limits never reaches 0.5 rad/s: 2·√0.1 s.
        let p = Trapezoid::between(&[0.0], &[0.1], &[0.5], &[1.0]);
        assert!((p.duration - 2.0 * 0.1f64.sqrt()).abs() < 1e-12);
        assert!((p.progress(p.duration / 2.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn synchronised_joints_respect_every_limit() {
        // Joint 0 travels 2 rad at 1 rad/s, joint 1 travels 0.3 m at 0.05 m/s: joint 1 is the
        // slow one (6 s of cruise alone); both finish together and neither exceeds its limits.
        let (a, b) = ([0.0, 0.0], [2.0, -0.3]);
        let (v, acc) = ([1.0, 0.05], [2.0, 0.1]);
        let p = Trapezoid::between(&a, &b, &v, &acc);
        assert!(p.duration >= 0.3 / 0.05);
        let n = 1000;
        for k in 0..=n {
            let t = p.duration * k as f64 / n as f64;
            for l in 0..2 {
                let d = (b[l] - a[l]).abs();
                assert!(p.rate(t) * d <= v[l] * (1.0 + 1e-12));
            }
        }
        for l in 0..2 {
            assert!(p.accel * (b[l] - a[l]).abs() <= acc[l] * (1.0 + 1e-12));
        }
        // The profile is continuous and ends at rest at s = 1.
        assert!((p.progress(p.duration - 1e-9) - 1.0).abs() < 1e-9);
        assert_eq!(p.rate(p.duration), 0.0);
        // No motion takes no time.
        assert_eq!(Trapezoid::between(&a, &a, &v, &acc).duration, 0.0);
    }
}
