//! The global method (design §6, "Global" — the paper's stated future work, and the default
//! of `plan`): optimise the pose set as a whole instead of repairing fixed candidates one by
//! one.
//!
//! 1. The pool starts from the feasible candidates `Φ` and the collision-free configurations
//!    the reachable-surface stage sampled ([`crate::reachable`]).
//! 2. [`adaptive_pool`]: while inspectable faces are missed by the whole pool, views aimed at
//!    them ([`aimed_views`]) are solved by IK, checked, and added.
//! 3. [`column_generation`] over the pool alone gives the LP of the pool's partial cover; its
//!    exact cover ([`crate::cover`]) is the *start*.
//! 4. Column generation with search: the LP's face prices steer a local search in joint space
//!    ([`pricing`]) from the poses the LP uses most to configurations worth more than one pose;
//!    they join the pool, the LP is solved again, until nothing is found or the rounds run out.
//!    The pool is then priced to convergence, so the last LP bounds every cover of the final
//!    pool from below: the plan reports that bound and its gap.
//! 5. The exact cover of the final active set is the plan — unless it needs more poses than
//!    the start, or as many but less coverage, in which case the start stays: the global step
//!    never makes the plan worse. On a part of many faces both covers run over a sample of
//!    them, completed greedily where they fall short over all (`sampled_cover`).
//! 6. [`merge`]: pairs of chosen poses are replaced by one configuration that sees what only
//!    they saw, while the cover keeps its requirement.
//!
//! The coverage target is by default what the cell can see less 0.1 point, at most 99.8 % of
//! the inspectable faces ([`auto_target`]): the last faces of a part are the ones only a few
//! poses see, and asking for every one of them costs poses out of proportion (on the Table I
//! gear, 20 000 random configurations need 39 poses for 99.54 % and 46 for 100 %).

pub mod adaptive_pool;
pub mod aimed_views;
pub mod column_generation;
pub mod merge;
pub mod pricing;
mod sampled_cover;

use std::time::Instant;

use serde::Serialize;

use crate::cover::{self, CoverOptions, CoverSolution, Requirement};
use crate::error::Error;
use crate::reachable::ReachableSurface;
use crate::refine::{PoseOrigin, PosePool};
use crate::scene::Scene;
use sampled_cover::{covered, exact_cover, face_sample};

pub use adaptive_pool::{AimOptions, AimRound};
pub use column_generation::{GenerationOptions, GenerationRound, LpTarget};
pub use pricing::SearchOptions;

/// Rounds of pool-only pricing at most, before the start cover and after the search.
const POOL_PRICING_ROUNDS: usize = 60;

/// Time limit of the start's exact cover, seconds at most (a quarter of the cover's limit
/// otherwise): the start only has to be good, the final cover is the one that must be exact.
const START_TIME_LIMIT: f64 = 3.0;

/// Time limit of each LP of column generation, seconds at most: a failed LP ends column
/// generation (the exact cover of what it has then still follows).
const LP_TIME_LIMIT: f64 = 10.0;

/// Passes of the search at most, each after the target rose with faces the last one found.
const SEARCH_PASSES: usize = 3;

/// Options of the global method.
#[derive(Clone, Copy, Debug, Default)]
pub struct GlobalOptions {
    /// Share of the inspectable faces the plan must see (`None`: [`auto_target`]).
    pub coverage_target: Option<f64>,
    pub aim: AimOptions,
    pub generation: GenerationOptions,
    pub seed: u64,
}

impl GlobalOptions {
    /// Checks the target and the efforts.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(t) = self.coverage_target {
            if !(t > 0.0 && t <= 1.0) {
                return Err(Error::invalid(
                    "coverage target",
                    format!("must lie in (0, 1], e.g. 0.998; got {t}"),
                ));
            }
        }
        if self.aim.rounds > 0 && (self.aim.faces_per_round == 0 || self.aim.views_per_face == 0) {
            return Err(Error::invalid(
                "adaptive candidates",
                "faces per round and views per face must be at least 1",
            ));
        }
        if !(self.aim.cone_share > 0.0 && self.aim.cone_share <= 1.0) {
            return Err(Error::invalid(
                "aimed views' cone",
                format!(
                    "must be a share of the incidence limit in (0, 1], got {}",
                    self.aim.cone_share
                ),
            ));
        }
        let g = &self.generation;
        if g.rounds > 0 && (g.starts == 0 || g.search.evaluations == 0) {
            return Err(Error::invalid(
                "column generation",
                "searches per round and evaluations per search must be at least 1",
            ));
        }
        if !(g.search.initial_step > 0.0 && g.search.initial_step <= 1.0) {
            return Err(Error::invalid(
                "column generation step",
                format!(
                    "must be a share of the joint ranges in (0, 1], got {}",
                    g.search.initial_step
                ),
            ));
        }
        Ok(())
    }
}

/// The default target: what the cell can see (share `reachable` of the inspectable faces)
/// less 0.1 point, at most 99.8 %.
pub fn auto_target(reachable: f64) -> f64 {
    if reachable > 0.002 {
        (reachable - 0.001).min(0.998)
    } else {
        reachable
    }
}

/// How many poses of each origin the final pool holds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PoolCounts {
    pub feasible: usize,
    pub sampled: usize,
    pub aimed: usize,
    pub generated: usize,
}

/// What the global method did.
#[derive(Clone, Debug, Serialize)]
pub struct GlobalReport {
    /// The share of the inspectable faces asked for, the face count it means, and the share
    /// of the inspectable area (that share of what the poses can see; see
    /// [`cover::Requirement`]).
    pub coverage_target: f64,
    pub required_faces: usize,
    pub required_area_share: f64,
    pub pool: PoolCounts,
    /// Poses in the last LP.
    pub active: usize,
    pub adaptive: Vec<AimRound>,
    pub generation: Vec<GenerationRound>,
    /// The exact cover of the pool before the search: its size, coverage (faces) and the
    /// faces it had to see (the target rises when the search finds faces the pool missed).
    pub start_poses: usize,
    pub start_faces: usize,
    pub start_required_faces: usize,
    /// The LP optimum over the final pool (a lower bound on any of its covers) when pricing
    /// converged, and the plan's gap to it.
    pub lp_bound: Option<f64>,
    pub gap: Option<f64>,
    /// The search rounds ran out before column generation converged.
    pub rounds_exhausted: bool,
    /// Pairs of chosen poses replaced by one new configuration after the cover (the LP
    /// bound is that of the pool before these).
    pub merges: usize,
    pub evaluations: usize,
    pub seconds: GlobalSeconds,
}

/// Wall time of each step, seconds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct GlobalSeconds {
    pub adaptive: f64,
    pub start: f64,
    pub generation: f64,
    pub cover: f64,
    pub merge: f64,
}

/// The pool, the chosen cover (indices into the pool) and the report.
pub struct GlobalResult {
    pub pool: PosePool,
    pub cover: CoverSolution,
    pub report: GlobalReport,
}

/// Runs the global method from `pool` (the feasible candidates) and the reachable-surface
/// samples of `reach`. `cover_opts` gives the set cover's time limit and exactness; its
/// coverage target, when set, overrides `opts.coverage_target`.
pub fn optimise(
    scene: &Scene,
    mut pool: PosePool,
    reach: &ReachableSurface,
    opts: &GlobalOptions,
    cover_opts: &CoverOptions,
) -> GlobalResult {
    let s = &scene.inspectable;
    let areas = &s.areas;
    for (q, c) in reach.configurations.iter().zip(reach.visibility.columns()) {
        let pose = scene.model.camera_in_object(q);
        pool.push(q.clone(), pose, PoseOrigin::Sampled, c.clone());
    }
    let t = Instant::now();
    let adaptive = adaptive_pool::aim_at_missed(scene, &mut pool, &opts.aim, opts.seed);
    let mut seconds = GlobalSeconds {
        adaptive: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let lp_limit = cover_opts.time_limit.min(LP_TIME_LIMIT);
    let g = &opts.generation;
    // The target, from what the cell can see: the sampled reachable surface and whatever the
    // pool sees beyond it (aimed views, and later generated ones).
    let aim_of = |pool: &PosePool| {
        let mut coverable = pool.visibility.union_all();
        coverable.intersect_with(&s.mask);
        let mut seen = reach.faces.clone();
        seen.intersect_with(&s.mask);
        seen.union_with(&coverable);
        let target = cover_opts
            .coverage_target
            .or(opts.coverage_target)
            .unwrap_or_else(|| auto_target(seen.count() as f64 / s.count as f64));
        (target, Requirement::of_target(target, s.count, &coverable, areas))
    };
    let (mut target, mut required) = aim_of(&pool);
    let start_required = required;
    let exact_at = |target: f64| CoverOptions {
        coverage_target: Some(target),
        ..*cover_opts
    };

    // The start: the exact cover of the pool as it is.
    let t = Instant::now();
    let first = column_generation::greedy_start(scene, &pool, required.faces);
    let lp_faces = face_sample(&s.mask, opts.seed);
    // Column generation prices poses by the face count: a relaxation of the cover's
    // requirement, so its LP still bounds the cover from below.
    let lp_at = |required_faces: usize| LpTarget {
        required: if lp_faces.count() == s.count {
            required_faces
        } else {
            (required_faces as f64 * lp_faces.count() as f64 / s.count as f64).ceil() as usize
        },
        faces: lp_faces.clone(),
        time_limit: lp_limit,
    };
    let priced = column_generation::generate(
        scene,
        &mut pool,
        &lp_at(required.faces),
        first,
        g,
        (POOL_PRICING_ROUNDS, false),
        opts.seed,
    );
    let start_opts = CoverOptions {
        time_limit: (cover_opts.time_limit / 4.0).min(START_TIME_LIMIT),
        ..exact_at(target)
    };
    let start = exact_cover(
        &pool,
        &priced.active,
        &s.mask,
        &lp_faces,
        areas,
        required,
        &start_opts,
    );
    let start_seen = covered(&pool, &start.chosen, &s.mask);
    let start_faces = start_seen.count();
    seconds.start = t.elapsed().as_secs_f64();

    // Column generation with search. Generated poses may see faces nothing in the pool saw
    // (on an arm, most of what it can see): then the target rises with them and the search
    // runs again, at most `SEARCH_PASSES` times.
    let t = Instant::now();
    let mut active = priced.active;
    let mut rounds = Vec::new();
    let mut rounds_exhausted = false;
    for pass in 0..SEARCH_PASSES {
        let mut searched = column_generation::generate(
            scene,
            &mut pool,
            &lp_at(required.faces),
            active,
            g,
            (g.rounds, true),
            opts.seed ^ ((pass as u64) << 40),
        );
        rounds_exhausted = !searched.converged;
        rounds.append(&mut searched.rounds);
        active = searched.active;
        let (t2, r2) = aim_of(&pool);
        if r2.faces < required.faces + (s.count / 1000).max(1) {
            break;
        }
        (target, required) = (t2, r2);
        // The active set must reach the new requirement for the LP to be feasible.
        for k in column_generation::greedy_start(scene, &pool, required.faces) {
            if !active.contains(&k) {
                active.push(k);
            }
        }
    }
    // Then the pool priced to convergence, so the last LP bounds the pool.
    let closed = column_generation::generate(
        scene,
        &mut pool,
        &lp_at(required.faces),
        active,
        g,
        (POOL_PRICING_ROUNDS, false),
        opts.seed,
    );
    rounds.extend(closed.rounds.iter().cloned());
    seconds.generation = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let mut cover = exact_cover(
        &pool,
        &closed.active,
        &s.mask,
        &lp_faces,
        areas,
        required,
        &exact_at(target),
    );
    let seen = covered(&pool, &cover.chosen, &s.mask);
    let faces = seen.count();
    // The start stays where it meets the final requirement with fewer poses, or with as many
    // and more faces, or where the final cover failed to meet it.
    let start_qualifies = required.met_by(&start_seen, areas);
    let worse = start_qualifies
        && (cover.chosen.len() > start.chosen.len()
            || (cover.chosen.len() == start.chosen.len() && faces < start_faces)
            || !required.met_by(&seen, areas));
    if worse {
        cover = start.clone();
    }
    seconds.cover = t.elapsed().as_secs_f64();

    // Pairs of chosen poses replaced by one configuration that sees what only they saw.
    let t = Instant::now();
    let (merged, merges) = merge::merge_pairs(
        scene,
        &mut pool,
        cover.chosen.clone(),
        required,
        &g.search,
        opts.seed,
    );
    if merges > 0 {
        cover.chosen = merged;
    }
    seconds.merge = t.elapsed().as_secs_f64();

    let sampled = lp_faces.count() != s.count;
    let lp_bound = (closed.converged && !sampled)
        .then(|| closed.last.as_ref().map(|p| p.lp_value))
        .flatten();
    let gap = lp_bound.map(|b| cover::gap(cover.chosen.len(), b));
    if let Some(b) = lp_bound {
        cover.lp_bound = b;
        cover.dual_bound = cover.dual_bound.max(b);
    }
    if let Some(g) = gap {
        cover.gap = g;
    }
    let report = GlobalReport {
        coverage_target: target,
        required_faces: required.faces,
        required_area_share: required.area / s.total_area.max(f64::MIN_POSITIVE),
        pool: count_origins(&pool),
        active: closed.active.len(),
        adaptive,
        evaluations: rounds.iter().map(|r| r.evaluations).sum(),
        generation: rounds,
        start_poses: start.chosen.len(),
        start_faces,
        start_required_faces: start_required.faces,
        lp_bound,
        gap,
        rounds_exhausted,
        merges,
        seconds,
    };
    GlobalResult { pool, cover, report }
}

fn count_origins(pool: &PosePool) -> PoolCounts {
    let mut c = PoolCounts::default();
    for o in &pool.origin {
        match o {
            PoseOrigin::Feasible(_) => c.feasible += 1,
            PoseOrigin::Sampled => c.sampled += 1,
            PoseOrigin::Aimed => c.aimed += 1,
            _ => c.generated += 1,
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MeshOptions;
    use crate::reachable::{estimate, ReachOptions};
    use crate::refine::{self, Method, RefineOptions};
    use crate::surface::Surface;
    use crate::test_support::{at_one_and_two_threads, checked_candidates, example_surface};

    /// `Φ` as the refinement stage passes it to the global method.
    fn feasible_pool(c: &crate::pipeline::CheckedCandidates) -> PosePool {
        let opts = RefineOptions {
            method: Method::Global,
            ..Default::default()
        };
        refine::refine(&c.scene, &c.set, &opts, &|| ()).pool
    }

    #[test]
    fn aimed_views_find_the_pocket_floor_that_fixed_candidates_miss() {
        let surface = Surface::from_raw(
            crate::parts::pocket_block(),
            &MeshOptions::default(),
            "pocket".into(),
            String::new(),
        )
        .unwrap();
        let c = checked_candidates(surface, 50, 0);
        let s = &c.scene.surface;
        // The pocket: 30 × 30 mm in x and y from −10 mm, 10 mm under the top (z = 40 mm).
        let in_pocket = |f: usize| {
            let p = s.centroids[f];
            let inside = |v: f64| v > -0.0101 && v < 0.0201;
            inside(p.x) && inside(p.y) && p.z > 0.0299 && p.z < 0.0399
        };
        let floor: Vec<usize> = (0..s.face_count())
            .filter(|&f| in_pocket(f) && s.normals[f].z > 0.99)
            .collect();
        assert_eq!(
            floor.len(),
            72,
            "the floor: 3 × 3 cells, each 2 × 2 squares of 2 triangles"
        );
        // Candidates on the floor look straight down, which the stage cannot: unfeasible.
        for (j, k) in c.candidates.iter().enumerate() {
            if floor.contains(&k.sample.face) {
                assert!(!c.set.checks[j].feasible);
            }
        }
        let mut pool = feasible_pool(&c);
        let fixed = pool.visibility.union_all();
        assert!(
            floor.iter().all(|&f| !fixed.get(f)),
            "fixed candidates miss the floor"
        );
        let before = pool.len();
        let rounds = adaptive_pool::aim_at_missed(&c.scene, &mut pool, &AimOptions::default(), 0);
        assert!(!rounds.is_empty() && pool.len() > before);
        let seen = pool.visibility.union_all();
        let found = floor.iter().filter(|&&f| seen.get(f)).count();
        assert!(found > 0, "aimed views see the pocket floor: {rounds:?}");
        // Every aimed pose is usable and its column is what its configuration sees.
        let checker = c.scene.checker(0);
        for k in before..pool.len() {
            assert_eq!(pool.origin[k], PoseOrigin::Aimed);
            assert!(checker.valid(&pool.q[k]));
            assert_eq!(pool.visibility.column(k), &checker.column_at(&pool.q[k]));
        }
    }

    fn small_options() -> GlobalOptions {
        GlobalOptions {
            generation: GenerationOptions {
                rounds: 3,
                starts: 6,
                search: SearchOptions {
                    evaluations: 20,
                    ..Default::default()
                },
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn the_global_step_never_loses_against_its_start_and_is_deterministic() {
        let c = checked_candidates(example_surface("gear"), 16, 1);
        let reach = estimate(
            &c.scene,
            &ReachOptions {
                round: 300,
                max_samples: 300,
                diagnosis_samples: 50,
                ..Default::default()
            },
        );
        let run = || {
            optimise(
                &c.scene,
                feasible_pool(&c),
                &reach,
                &small_options(),
                &CoverOptions::default(),
            )
        };
        let (one, two) = at_one_and_two_threads(run);
        assert_eq!(
            one.cover.chosen, two.cover.chosen,
            "the same plan at any thread count"
        );
        assert_eq!(one.pool.q, two.pool.q);
        let (r, s) = (&one.report, &c.scene.inspectable);
        // The pool holds Φ, the samples and what was generated, each column as checked.
        assert_eq!(r.pool.feasible, c.set.feasible.len());
        assert_eq!(r.pool.sampled, reach.configurations.len());
        let checker = c.scene.checker(0);
        for k in 0..one.pool.len() {
            if one.pool.origin[k] == PoseOrigin::Generated {
                assert!(checker.valid(&one.pool.q[k]));
                assert_eq!(one.pool.visibility.column(k), &checker.column_at(&one.pool.q[k]));
            }
        }
        // The target: what the samples see less 0.1 point, at most 99.8 %.
        let reachable = reach.faces.count() as f64 / s.count as f64;
        assert_eq!(r.coverage_target, auto_target(reachable));
        let seen = covered(&one.pool, &one.cover.chosen, &s.mask);
        let faces = seen.count();
        assert!(faces >= r.required_faces, "{faces} < {}", r.required_faces);
        let area = cover::area_of(&seen, &s.areas) / s.total_area;
        assert!(
            r.required_area_share > 0.9 && area >= r.required_area_share,
            "area {area} < {}",
            r.required_area_share
        );
        // Never worse than the start: where the start meets the final requirement, no more
        // poses, and as many only with no less coverage.
        assert!(r.required_faces >= r.start_required_faces);
        if r.start_faces >= r.required_faces {
            assert!(one.cover.chosen.len() <= r.start_poses);
            if one.cover.chosen.len() == r.start_poses {
                assert!(faces >= r.start_faces);
            }
        }
        // The LP bound of the final pool is a lower bound of the plan.
        if let Some(b) = r.lp_bound {
            assert!(b <= one.cover.chosen.len() as f64 + 1e-9);
        }
        // Generated columns are worth more than a pose at the LP that asked for them: the
        // LP optimum never rises from round to round.
        for w in r.generation.windows(2) {
            assert!(w[1].lp_value <= w[0].lp_value + 1e-6, "{:?}", r.generation);
        }
    }
}
