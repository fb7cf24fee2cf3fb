//! BC, box constraints (design §6): each unfeasible candidate's unbounded IK solution clamped
//! to the limit box, `w = clamp(q_j, q_lo, q_hi)`, used as is; a clamped pose that collides is
//! dropped (and counted).

use std::time::Instant;

use rayon::prelude::*;

use super::objective::{objective, COLLIDING};
use super::{GrowingPool, Method, PoseOrigin, RefineOptions, RefinedPose, Refinement};
use crate::bitset::BitSet;
use crate::feasibility::FeasibleSet;
use crate::scene::Scene;

pub(crate) fn refine(scene: &Scene, set: &FeasibleSet, opts: &RefineOptions) -> Refinement {
    let checker = scene.checker(opts.seed);
    let chain = scene.model.chain();
    // Each clamped pose is independent: checked in parallel, then recorded in index order.
    let results: Vec<(usize, Vec<f64>, Option<BitSet>, f64)> = set
        .unfeasible
        .par_iter()
        .map(|&j| {
            let t = Instant::now();
            let w = chain.clamp(&set.checks[j].q);
            let col = checker.valid(&w).then(|| checker.column_at(&w));
            (j, w, col, t.elapsed().as_secs_f64())
        })
        .collect();
    let mut run = GrowingPool::new(scene, set);
    for (j, w, col, seconds) in results {
        let (reference, uncovered) = run.targets(j);
        let obj = match &col {
            Some(c) => objective(c, &reference, &uncovered, &scene.inspectable, &opts.weights),
            None => COLLIDING,
        };
        let report = RefinedPose {
            candidate: j,
            reason: run.reason(j),
            start_q: set.checks[j].q.clone(),
            clamped_q: w.clone(),
            q: w,
            before: obj,
            after: obj,
            evaluations: 1,
            colliding_evaluations: usize::from(col.is_none()),
            dropped: col.is_none(),
            seconds,
        };
        run.record(report, PoseOrigin::Clamped(j), col);
    }
    run.finish(Method::Bc, 0.0)
}
