//! BO, Bayesian optimisation (design §6, the paper's method): for each `j ∈ Υ` in index order,
//! `q_j* = argmax_{w ∈ [q_lo, q_hi]} F(w)` with `F` of eq. 15b, a colliding `w` scoring 0. The
//! first probes are the BC point (the paper's start) and, by default, the best bounded IK fit
//! — the closest view the limits allow, which the clamp of the unbounded solution can miss by
//! far on a many-joint arm — then 5 seeded random points and 60 EI iterations.

use std::time::Instant;

use super::objective::{objective, Objective, COLLIDING};
use super::{GrowingPool, Method, PoseOrigin, RefineOptions, RefinedPose, Refinement};
use crate::bitset::BitSet;
use crate::feasibility::FeasibleSet;
use crate::optim::{maximize, BoOptions};
use crate::scene::Scene;

pub(crate) fn refine(
    scene: &Scene,
    set: &FeasibleSet,
    opts: &RefineOptions,
    on_pose: &(dyn Fn() + Sync),
) -> Refinement {
    let checker = scene.checker(opts.seed);
    let chain = scene.model.chain();
    let limits = chain.limits();
    let mut run = GrowingPool::new(scene, set);
    let mut objective_seconds = 0.0;
    for &j in &set.unfeasible {
        let t = Instant::now();
        let k = &set.checks[j];
        let (reference, uncovered) = run.targets(j);
        let w0 = chain.clamp(&k.q);
        let mut colliding = 0;
        // The objective of the first evaluation (the BC point, probed first) and the
        // objective and column of the best collision-free one: the optimiser's own
        // evaluations, not recomputed afterwards.
        let mut first_objective: Option<Objective> = None;
        let mut best: Option<(Objective, BitSet)> = None;
        let objective_time = std::cell::Cell::new(0.0);
        let eval = |w: &[f64]| -> (Objective, Option<BitSet>) {
            let t = Instant::now();
            let out = if !checker.valid(w) {
                (COLLIDING, None)
            } else {
                let col = scene
                    .visibility
                    .column_parallel(&scene.model.camera_in_object(w), &scene.model.occluders(w));
                (
                    objective(&col, &reference, &uncovered, &scene.inspectable, &opts.weights),
                    Some(col),
                )
            };
            objective_time.set(objective_time.get() + t.elapsed().as_secs_f64());
            out
        };
        let bo = BoOptions {
            seed: opts.seed.wrapping_mul(1_000_003).wrapping_add(j as u64),
            ..opts.bo
        };
        let mut f = |w: &[f64]| {
            let (o, col) = eval(w);
            first_objective.get_or_insert(o);
            if o.collides {
                colliding += 1;
            }
            // Strictly greater, as the optimiser's own best: the same evaluation.
            if let Some(c) = col {
                if best.as_ref().is_none_or(|(b, _)| o.f > b.f) {
                    best = Some((o, c));
                }
            }
            o.f
        };
        let mut first = vec![w0.clone()];
        if opts.probe_bounded_fit && k.bounded.q != w0 {
            first.push(k.bounded.q.clone());
        }
        let r = maximize(&mut f, &limits, &first, &bo);
        objective_seconds += objective_time.get();
        let before = first_objective.unwrap_or(COLLIDING);
        // No best means no evaluation was collision-free.
        let (after, column) = match best {
            Some((o, c)) => (o, Some(c)),
            None => (COLLIDING, None),
        };
        let report = RefinedPose {
            candidate: j,
            reason: run.reason(j),
            start_q: k.q.clone(),
            clamped_q: w0,
            q: r.best_x,
            before,
            after,
            evaluations: r.history.len(),
            colliding_evaluations: colliding,
            dropped: after.collides,
            seconds: t.elapsed().as_secs_f64(),
        };
        run.record(report, PoseOrigin::Refined(j), column);
        on_pose();
    }
    run.finish(Method::Bo, objective_seconds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::refine::{reference_faces, refine as refine_with, uncovered_faces};
    use crate::test_support::{at_one_and_two_threads, gear_candidates};

    #[test]
    fn bo_covers_more_than_bc_on_the_gear_and_records_honest_objectives() {
        for seed in [0, 1, 2] {
            let (scene, set) = gear_candidates(seed, 24);
            let s = &scene.inspectable;
            let options = |method| RefineOptions {
                method,
                seed,
                ..Default::default()
            };
            let bc = refine_with(&scene, &set, &options(Method::Bc), &|| {});
            let bo = refine_with(&scene, &set, &options(Method::Bo), &|| {});
            let (cbc, cbo) = (bc.coverage(s).count, bo.coverage(s).count);
            assert!(cbo > cbc, "seed {seed}: BO {cbo} should beat BC {cbc}");
            // Every refined configuration is inside the limits and collision-free.
            let checker = scene.checker(seed);
            for q in &bo.pool.q {
                assert!(checker.valid(q));
            }
            assert_eq!(bo.refined.len(), set.unfeasible.len());
            // Replaying the refinement from Φ: each kept pose's column is the one its
            // configuration sees, and its recorded objective is eq. 15b recomputed against
            // the faces still uncovered at its turn.
            let mut covered = set.visibility.union(&set.feasible);
            let mut next = set.feasible.len();
            let mut improved = 0;
            for r in &bo.refined {
                if r.dropped {
                    continue;
                }
                let col = checker.column_at(&r.q);
                assert_eq!(
                    &col,
                    bo.pool.visibility.column(next),
                    "seed {seed}, candidate {}",
                    r.candidate
                );
                assert_eq!(bo.pool.q[next], r.q);
                let reference = reference_faces(set.visibility.column(r.candidate), s);
                let again = objective(
                    &col,
                    &reference,
                    &uncovered_faces(&covered, s),
                    s,
                    &Default::default(),
                );
                assert_eq!(again, r.after, "seed {seed}, candidate {}", r.candidate);
                improved += usize::from(r.after.f > r.before.f + 1e-9);
                covered.union_with(&col);
                next += 1;
            }
            assert_eq!(next, bo.pool.len());
            assert!(improved > 0, "seed {seed}: BO improves on some BC points");
        }
    }

    #[test]
    fn bo_is_deterministic_across_thread_counts() {
        let (scene, set) = gear_candidates(4, 12);
        let opts = RefineOptions {
            method: Method::Bo,
            seed: 4,
            bo: BoOptions {
                iterations: 15,
                ..BoOptions::default()
            },
            ..Default::default()
        };
        let (one, two) = at_one_and_two_threads(|| refine_with(&scene, &set, &opts, &|| {}));
        assert_eq!(one.pool.q, two.pool.q);
        assert_eq!(one.pool.visibility, two.pool.visibility);
    }
}
