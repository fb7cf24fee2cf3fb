//! How far a body point can travel during a move (design §8b). A point `p` carried by the
//! chain moves at `|ṗ| ≤ Σ_l r_l |q̇_l|`, where `r_l` bounds its distance from joint `l`'s
//! axis (revolute) or is 1 (prismatic). Along the straight joint-space line `a → b` the
//! travel is then at most `Σ_l r_l |b_l − a_l|` — the bound that sets how densely a move is
//! sampled, and the metric the path planner measures distances in.
//!
//! `r_l` is configuration-independent: the distance from joint `l`'s child frame (on its
//! axis) to a body point is at most the sum of the joint offsets after `l` on the way to the
//! body's link, plus the prismatic travel on that way, plus the body's reach from its link
//! frame ([`CellModel::body_reach`]).

use crate::cell::CellModel;
use crate::kinematics::JointType;

/// The lever arms of the chain's variables: metres of body-point travel per radian
/// (revolute) or per metre (prismatic), per body and over all bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct TravelBound {
    /// Per chain variable, in chain order: the largest arm over the bodies.
    pub arms: Vec<f64>,
    /// Per collision body (in [`CellModel::body_reach`] order), per chain variable.
    pub body_arms: Vec<Vec<f64>>,
}

impl TravelBound {
    /// The lever arms of `model`'s chain over every body it carries (links' geometry, bodies
    /// attached to links, and the part when it rides on the tip).
    pub fn new(model: &CellModel) -> TravelBound {
        let chain = model.chain();
        let robot = &chain.robot;
        let travel = |j: usize| {
            let joint = &robot.joints[j];
            let offset = joint.origin.translation.vector.norm();
            let slide = if joint.kind == JointType::Prismatic && chain.active.contains(&j) {
                joint.limits[0].abs().max(joint.limits[1].abs())
            } else {
                0.0
            };
            offset + slide
        };
        let body_arms: Vec<Vec<f64>> = model
            .body_reach()
            .iter()
            .map(|&(link, radius)| {
                let path = link.map(|l| robot.path_to(l)).unwrap_or_default();
                chain
                    .active
                    .iter()
                    .map(|&j| match path.iter().position(|&p| p == j) {
                        None => 0.0,
                        Some(_) if robot.joints[j].kind == JointType::Prismatic => 1.0,
                        Some(at) => path[at + 1..].iter().map(|&i| travel(i)).sum::<f64>() + radius,
                    })
                    .collect()
            })
            .collect();
        let arms = (0..chain.dof())
            .map(|l| body_arms.iter().map(|b| b[l]).fold(0.0, f64::max))
            .collect();
        TravelBound { arms, body_arms }
    }

    /// The most any body point travels along the straight joint-space line `a → b`, metres.
    pub fn along(&self, a: &[f64], b: &[f64]) -> f64 {
        weighted(&self.arms, a, b)
    }

    /// Per body, the most any of its points travels along `a → b`, metres.
    pub fn body_travel(&self, a: &[f64], b: &[f64]) -> Vec<f64> {
        self.body_arms.iter().map(|arms| weighted(arms, a, b)).collect()
    }
}

fn weighted(arms: &[f64], a: &[f64], b: &[f64]) -> f64 {
    arms.iter()
        .zip(a.iter().zip(b))
        .map(|(r, (x, y))| r * (y - x).abs())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::test_support::example_surface;
    use nalgebra::Point3;
    use rand::{Rng, SeedableRng};

    #[test]
    fn default_stage_arms_by_hand_and_bound_holds() {
        let surface = example_surface("gear");
        let model = CellModel::new(Cell::default_stage(), &surface).unwrap();
        let b = TravelBound::new(&model);
        // The linear axis moves everything it carries one metre per metre.
        assert_eq!(b.arms[0], 1.0);
        // The yaw and pitch arms reach at least the part's farthest vertex from their axes.
        let o = model.object_in_world(&[0.0; 3]);
        let far = surface
            .vertices
            .iter()
            .map(|v| (o * v).coords.xy().norm())
            .fold(0.0, f64::max);
        assert!(b.arms[1] >= far, "{} < {far}", b.arms[1]);
        // Random moves: no vertex of the part travels farther than the bound.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let limits = model.chain().limits();
        for _ in 0..50 {
            let q: Vec<Vec<f64>> = (0..2)
                .map(|_| {
                    limits
                        .iter()
                        .map(|[lo, hi]| rng.random_range(*lo..=*hi))
                        .collect()
                })
                .collect();
            let pa = model.object_in_world(&q[0]);
            // Travel along the path, summed over fine steps, per vertex.
            let steps = 200;
            let worst = surface
                .vertices
                .iter()
                .step_by(37)
                .map(|v: &Point3<f64>| {
                    let mut len = 0.0;
                    let mut prev = pa * v;
                    for s in 1..=steps {
                        let t = s as f64 / steps as f64;
                        let qt: Vec<f64> = q[0].iter().zip(&q[1]).map(|(x, y)| x + t * (y - x)).collect();
                        let p = model.object_in_world(&qt) * v;
                        len += (p - prev).norm();
                        prev = p;
                    }
                    len
                })
                .fold(0.0, f64::max);
            assert!(worst <= b.along(&q[0], &q[1]) + 1e-12, "{worst} > bound");
        }
    }
}
