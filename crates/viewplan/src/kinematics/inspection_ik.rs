//! The inspection IK (design §5): the candidate fixes a camera pose in the object frame; the
//! fit minimises the viewing-direction error (weighted by the standoff), the sample point's
//! offset from the achieved optical axis and its depth error, leaving roll about the axis
//! free. Few-DOF stages cannot match all six pose coordinates, so it is a least-squares fit
//! (Levenberg–Marquardt from several seeds: home, the limit-box centre and corners, random
//! points), bounded (inside the limits) or unbounded.

use nalgebra::{DVector, Unit, Vector3};
use serde::Serialize;

use super::lm::{levenberg_marquardt, LmOptions};
use crate::geometry::{angle_between, Pose};
use crate::limit_box;

/// What an inspection pose must achieve (design §5): look along `heading` at `point`
/// (object frame) from `standoff` metres; roll about the optical axis is free.
#[derive(Clone, Copy, Debug)]
pub struct ViewTarget {
    pub point: nalgebra::Point3<f64>,
    pub heading: Unit<Vector3<f64>>,
    pub standoff: f64,
}

impl ViewTarget {
    /// The target of a camera pose: its axis, and the point `standoff` ahead on it.
    pub fn of_pose(camera_in_object: &Pose, standoff: f64) -> ViewTarget {
        let z = camera_in_object.rotation * Vector3::z_axis();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        ViewTarget {
            point: c + z.into_inner() * standoff,
            heading: z,
            standoff,
        }
    }

    /// The seven residuals of the inspection IK: the viewing-direction error weighted by the
    /// standoff (3, ≈ radians × metres), the point's offset from the achieved optical axis
    /// (3, metres) and its depth error against the standoff (1, metres).
    pub fn residuals(&self, camera_in_object: &Pose) -> [f64; 7] {
        let z = camera_in_object.rotation * Vector3::z();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        let v = self.point - c;
        let depth = v.dot(&z);
        let off = v - z * depth;
        let dir = (z - self.heading.into_inner()) * self.standoff;
        [dir.x, dir.y, dir.z, off.x, off.y, off.z, depth - self.standoff]
    }
}

/// An IK solution for a [`ViewTarget`].
#[derive(Clone, Debug, Serialize)]
pub struct ViewFit {
    pub q: Vec<f64>,
    /// `½‖r‖²` of the residuals above.
    pub cost: f64,
    /// Angle between the achieved and the wanted viewing direction, radians.
    pub direction_error: f64,
    /// Distance of the target point from the achieved optical axis, metres.
    pub axis_offset: f64,
    /// Achieved depth of the target point minus the standoff, metres.
    pub depth_error: f64,
    /// Achieved camera centre minus the wanted one (`point − standoff·heading`), metres.
    pub position_error: f64,
}

impl ViewFit {
    pub fn evaluate(q: Vec<f64>, camera_in_object: &Pose, target: &ViewTarget) -> ViewFit {
        let r = target.residuals(camera_in_object);
        let z = camera_in_object.rotation * Vector3::z();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        let wanted = target.point - target.heading.into_inner() * target.standoff;
        ViewFit {
            q,
            cost: 0.5 * r.iter().map(|x| x * x).sum::<f64>(),
            direction_error: angle_between(&z, &target.heading),
            axis_offset: (r[3] * r[3] + r[4] * r[4] + r[5] * r[5]).sqrt(),
            depth_error: r[6],
            position_error: (c - wanted).norm(),
        }
    }
}

/// Deterministic IK seeds: the given extra seeds (e.g. home), the limit-box centre, its
/// corners (all of them up to 4 DOF, else 16 chosen by a seeded generator), and `random`
/// seeded points in the box.
pub fn ik_seeds(limits: &[[f64; 2]], extra: &[Vec<f64>], random: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::{Rng, SeedableRng};
    let n = limits.len();
    let mut seeds: Vec<Vec<f64>> = extra.to_vec();
    seeds.push(limits.iter().map(|[lo, hi]| 0.5 * (lo + hi)).collect());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    // Corners pulled 10 % inward: a seed exactly on a bound has a one-sided Jacobian.
    let corner = |bits: u64| -> Vec<f64> {
        (0..n)
            .map(|k| {
                let [lo, hi] = limits[k];
                let t = if bits >> k & 1 == 1 { 0.9 } else { 0.1 };
                lo + t * (hi - lo)
            })
            .collect()
    };
    if n <= 4 {
        for bits in 0..(1u64 << n) {
            seeds.push(corner(bits));
        }
    } else {
        for _ in 0..16 {
            seeds.push(corner(rng.random::<u64>()));
        }
    }
    for _ in 0..random {
        seeds.push(limit_box::uniform_in(limits, &mut rng));
    }
    seeds
}

/// Fits `q` so that `camera_in_object(q)` achieves `target`, by Levenberg–Marquardt from each
/// seed; `bounds` keeps every iterate inside the limits. Returns one fit per seed, best
/// (lowest cost) first, ties broken by seed order.
pub fn fit_view(
    camera_in_object: &dyn Fn(&[f64]) -> Pose,
    target: &ViewTarget,
    seeds: &[Vec<f64>],
    bounds: Option<&[[f64; 2]]>,
) -> Vec<ViewFit> {
    let res = |q: &[f64]| DVector::from_row_slice(&target.residuals(&camera_in_object(q)));
    let mut fits: Vec<ViewFit> = seeds
        .iter()
        .map(|s| {
            let (q, _) = levenberg_marquardt(&res, s, bounds, &LmOptions::default());
            let pose = camera_in_object(&q);
            ViewFit::evaluate(q, &pose, target)
        })
        .collect();
    fits.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    fits
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{Chain, Robot};
    use crate::test_support::shared_path;

    #[test]
    #[ignore = "reads ../shared/robots: run with `cargo test -- --ignored` beside ../shared"]
    fn ur5_ik_round_trip() {
        use rand::{Rng, SeedableRng};
        let p = shared_path("robots/ur5/ur5.urdf");
        let chain = Chain::new(Robot::from_urdf_file(&p).unwrap(), "tool0").unwrap();
        // The camera is tool0 itself here; 6 DOF give the full freedom (roll is free anyway).
        let fk = |q: &[f64]| chain.tip_pose(q);
        let limits = chain.limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for trial in 0..10 {
            let q: Vec<f64> = (0..6).map(|_| rng.random_range(-1.5..1.5)).collect();
            let pose = fk(&q);
            let target = ViewTarget::of_pose(&pose, 0.4);
            let seeds = ik_seeds(&limits, &[vec![0.0, -1.57, 1.57, -1.57, -1.57, 0.0]], 16, trial);
            let best = &fit_view(&fk, &target, &seeds, Some(&limits))[0];
            assert!(
                best.direction_error.to_degrees() < 0.01,
                "trial {trial}: {best:?}"
            );
            assert!(best.position_error < 1e-6, "trial {trial}: {best:?}");
            assert!(chain.within_limits(&best.q));
        }
    }
}
