//! The pipeline of design §1, stage by stage: scene → candidates → feasibility → refinement →
//! set cover → tour. [`check_candidates`] runs the first stages (the `candidates` and
//! `refine` commands stop there); [`run`] runs them all and returns the [`Plan`].
//! [`check_candidates_in`] and [`run_checked`] split them where plans share work: a scene
//! (mesh, BVH, the clear cones it proves) serves any number of plans of its part, and one
//! check of the candidates serves every method run on it (Table I).

pub mod options;
pub mod plan;
pub mod progress;

use std::sync::Arc;
use std::time::Instant;

use crate::candidates::{generate, Candidate, CandidateOptions};
use crate::cover;
use crate::error::Error;
use crate::feasibility::FeasibleSet;
use crate::global::{self, GlobalOptions};
use crate::motion::{plan_executable_tour, ExecutionOptions};
use crate::reachable;
use crate::refine::{self, Method, PosePool};
use crate::scene::Scene;
use crate::tour::TourOptions;
use crate::visibility::Coverage;

pub use options::{PlanInputs, PlanOptions, StageTimes};
pub use plan::{Plan, PlanStep};
pub use progress::{Progress, Quiet};

/// The candidates and their feasibility: the first stages' result. A clone shares the
/// scene.
#[derive(Clone)]
pub struct CheckedCandidates {
    pub scene: Arc<Scene>,
    pub candidates: Vec<Candidate>,
    pub set: FeasibleSet,
    pub seed: u64,
    /// The candidate count asked for ([`PlanOptions::ipcs`]) and the standoff used (metres).
    pub ipcs: usize,
    pub standoff: f64,
    /// `setup`, `candidates` and `feasibility` are filled.
    pub times: StageTimes,
}

impl CheckedCandidates {
    /// Union coverage of `Φ` alone.
    pub fn feasible_coverage(&self) -> Coverage {
        self.scene.inspectable.coverage(&self.set.feasible_union())
    }
}

/// Builds the scene, generates the candidates (design §4) and splits them into `Φ` and `Υ`
/// (design §5).
pub fn check_candidates(inputs: PlanInputs, options: &PlanOptions) -> Result<CheckedCandidates, Error> {
    let t0 = Instant::now();
    options.validate_candidates(&inputs.sensor)?;
    let scene = Scene::new(inputs.surface, inputs.sensor, inputs.cell)?;
    let setup = t0.elapsed().as_secs_f64();
    let mut checked = check_candidates_in(Arc::new(scene), options)?;
    checked.times.setup = setup;
    Ok(checked)
}

/// [`check_candidates`] in a scene already built (its `setup` time is 0): plans of one part
/// can share the scene, whose answers never depend on what other plans asked it (only how
/// fast they come: the clear cones one plan proves spare the next their proofs).
pub fn check_candidates_in(scene: Arc<Scene>, options: &PlanOptions) -> Result<CheckedCandidates, Error> {
    options.validate_candidates(&scene.sensor)?;
    let standoff = options.standoff_for(&scene.sensor);
    let mut times = StageTimes::default();
    let t1 = Instant::now();
    let candidates = generate(
        &scene.surface,
        &CandidateOptions {
            count: options.ipcs,
            standoff,
            seed: options.seed,
            oversampling: 20,
        },
    );
    times.candidates = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let set = scene.checker(options.seed).check_all(&candidates);
    times.feasibility = t2.elapsed().as_secs_f64();
    Ok(CheckedCandidates {
        scene,
        candidates,
        set,
        seed: options.seed,
        ipcs: options.ipcs,
        standoff,
        times,
    })
}

/// Runs the pipeline: candidates → feasibility → refinement → set cover → tour.
pub fn run(inputs: PlanInputs, options: &PlanOptions, progress: &dyn Progress) -> Result<Plan, Error> {
    options.validate(&inputs.sensor)?;
    progress.start("candidates and feasibility", 1);
    let checked = check_candidates(inputs, options)?;
    progress.finish();
    run_checked(checked, options, progress)
}

/// The stages after [`check_candidates`]: refinement → set cover → tour, on `checked`, which
/// must come from the same candidate settings (`ipcs`, `seed`, `standoff`) as `options`. The
/// plan's `total` time counts the check's stages as they were measured, so a plan made on a
/// shared check reports the time it would have taken alone (less any proofs shared).
pub fn run_checked(
    checked: CheckedCandidates,
    options: &PlanOptions,
    progress: &dyn Progress,
) -> Result<Plan, Error> {
    let t0 = Instant::now();
    options.validate(&checked.scene.sensor)?;
    let standoff = options.standoff_for(&checked.scene.sensor);
    if (checked.ipcs, checked.seed, checked.standoff) != (options.ipcs, options.seed, standoff) {
        return Err(Error::invalid(
            "checked candidates",
            format!(
                "they were made with {} IPCs, seed {} and standoff {} m, the plan asks for {}, {} and {} m: check the candidates with the plan's options",
                checked.ipcs, checked.seed, checked.standoff, options.ipcs, options.seed, standoff
            ),
        ));
    }
    let mut times = checked.times.clone();
    let checked_seconds = times.setup + times.candidates + times.feasibility;
    let global = options.refine.method == Method::Global;
    let reach_options = options
        .reachable
        .or(global.then(reachable::ReachOptions::default));
    let mut reachable = reach_options.map(|r| {
        progress.start("reachable surface", 1);
        let t = Instant::now();
        let r = reachable::estimate(
            &checked.scene,
            &reachable::ReachOptions {
                seed: options.seed,
                ..r
            },
        );
        times.reachable = t.elapsed().as_secs_f64();
        progress.finish();
        r
    });
    let steps = match options.refine.method {
        Method::Bo => checked.set.unfeasible.len() as u64,
        _ => 1,
    };
    progress.start(&format!("refinement ({})", options.refine.method), steps);
    let t = Instant::now();
    let mut refinement = refine::refine(&checked.scene, &checked.set, &options.refine, &|| progress.step());
    times.refine = t.elapsed().as_secs_f64();
    progress.finish();
    let (cover, global_report) = match (&mut reachable, global) {
        (Some(reach), true) => {
            progress.start("global optimisation", 1);
            let t = Instant::now();
            let pool = std::mem::replace(&mut refinement.pool, PosePool::new(0));
            let result = global::optimise(
                &checked.scene,
                pool,
                reach,
                &GlobalOptions {
                    seed: options.refine.seed,
                    ..options.global
                },
                &options.cover,
            );
            refinement.pool = result.pool;
            let mut seen = refinement.pool.visibility.union_all();
            seen.intersect_with(&checked.scene.inspectable.mask);
            reach.include(&checked.scene, &seen);
            times.cover = result.report.seconds.cover;
            times.refine += t.elapsed().as_secs_f64() - times.cover;
            progress.finish();
            (result.cover, Some(result.report))
        }
        _ => {
            progress.start("set cover", 1);
            let t = Instant::now();
            let cover = cover::solve(
                &refinement.pool.visibility,
                &checked.scene.inspectable.mask,
                &checked.scene.inspectable.areas,
                &options.cover,
            );
            times.cover = t.elapsed().as_secs_f64();
            progress.finish();
            (cover, None)
        }
    };
    progress.start("tour and moves", 1);
    let t = Instant::now();
    // Each chosen configuration as its whole-turn equivalent nearest home: the same pose
    // and the same view, with moves that do not spin joints through needless turns.
    let chain = checked.scene.model.chain();
    let home = checked.scene.model.cell.home.clone();
    for &k in &cover.chosen {
        refinement.pool.q[k] = chain.nearest_equivalent(&refinement.pool.q[k], &home);
    }
    let configs: Vec<Vec<f64>> = cover
        .chosen
        .iter()
        .map(|&k| refinement.pool.q[k].clone())
        .collect();
    let (tour, moves) = plan_executable_tour(
        &checked.scene.model,
        &configs,
        &ExecutionOptions {
            tour: TourOptions {
                seed: checked.seed,
                ..Default::default()
            },
            ..options.execution
        },
    );
    let visiting_order = tour.order.iter().map(|&i| cover.chosen[i]).collect();
    times.tour = t.elapsed().as_secs_f64();
    progress.finish();
    times.total = checked_seconds + t0.elapsed().as_secs_f64();
    Ok(Plan {
        candidates: checked,
        refinement,
        cover,
        visiting_order,
        tour,
        moves,
        reachable,
        global: global_report,
        options: *options,
        times,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::cell::Setup;
    use crate::sensor::Sensor;
    use crate::test_support::{example_surface, shared_path};

    fn gear_plan(seed: u64) -> Plan {
        let inputs = PlanInputs {
            surface: example_surface("gear"),
            sensor: Sensor::default(),
            cell: Cell::default_stage(),
        };
        let mut options = PlanOptions {
            ipcs: 16,
            seed,
            ..Default::default()
        };
        options.refine.seed = seed;
        options.refine.method = Method::Bo;
        options.refine.bo.iterations = 8;
        run(inputs, &options, &Quiet).unwrap()
    }

    #[test]
    fn the_default_method_is_global_and_covers_what_the_cell_can_see() {
        assert_eq!(PlanOptions::default().refine.method, Method::Global);
        let inputs = PlanInputs {
            surface: example_surface("hirth"),
            sensor: Sensor::default(),
            cell: Cell::default_stage(),
        };
        let mut options = PlanOptions {
            ipcs: 16,
            reachable: Some(reachable::ReachOptions {
                round: 400,
                max_samples: 800,
                diagnosis_samples: 100,
                ..Default::default()
            }),
            ..Default::default()
        };
        options.global.generation.rounds = 3;
        let plan = run(inputs, &options, &Quiet).unwrap();
        let g = plan.global.as_ref().expect("the global report");
        let scene = plan.scene();
        // It reaches its target: what the cell can see less 0.1 point, at most 99.8 %.
        let reach = plan.reachable.as_ref().unwrap();
        assert_eq!(
            g.coverage_target,
            global::auto_target(reach.faces.count() as f64 / scene.inspectable.count as f64)
        );
        assert!(plan.coverage().faces >= g.required_faces);
        assert!(plan.coverage_of_reachable().unwrap().count >= 0.995);
        // Every pose is usable, and its column is what its configuration sees.
        let checker = scene.checker(0);
        let pool = &plan.refinement.pool;
        for &k in &plan.visiting_order {
            assert!(checker.valid(&pool.q[k]));
            assert_eq!(pool.visibility.column(k), &checker.column_at(&pool.q[k]));
        }
        let mut order = plan.visiting_order.clone();
        order.sort_unstable();
        assert_eq!(order, plan.cover.chosen);
        assert!(g.start_poses >= plan.visiting_order.len());
    }

    #[test]
    fn the_pipeline_plans_the_built_in_gear() {
        let plan = gear_plan(1);
        let scene = plan.scene();
        let checked = &plan.candidates;
        assert_eq!(checked.candidates.len(), 16);
        assert_eq!(checked.set.feasible.len() + checked.set.unfeasible.len(), 16);
        // The cover is optimal and sees everything the refined set sees.
        assert_eq!(plan.cover.status, cover::CoverStatus::Optimal);
        let pool = &plan.refinement.pool;
        let mut pool_seen = pool.visibility.union_all();
        pool_seen.intersect_with(&scene.inspectable.mask);
        let mut plan_seen = plan.covered();
        plan_seen.intersect_with(&scene.inspectable.mask);
        assert_eq!(plan_seen, pool_seen);
        // The visiting order is a permutation of the chosen poses.
        let mut order = plan.visiting_order.clone();
        order.sort_unstable();
        assert_eq!(order, plan.cover.chosen);
        // Steps: the coverage after the last pose is the plan's; newly seen faces add up.
        let steps = plan.steps();
        assert_eq!(steps.len(), plan.visiting_order.len());
        assert_eq!(steps.last().unwrap().coverage_after, plan.coverage());
        let newly: usize = steps.iter().map(|s| s.newly_seen).sum();
        assert_eq!(newly, plan.coverage().faces);
        for w in steps.windows(2) {
            assert!(w[1].coverage_after.faces >= w[0].coverage_after.faces);
        }
        // Every chosen configuration is inside the limits and collision-free.
        let checker = scene.checker(1);
        for &k in &plan.visiting_order {
            assert!(checker.valid(&pool.q[k]));
        }
        // Face hits count the chosen poses that see each face.
        let hits = plan.face_hits();
        for (f, &h) in hits.iter().enumerate() {
            let expect = plan
                .visiting_order
                .iter()
                .filter(|&&k| pool.visibility.column(k).get(f))
                .count();
            assert_eq!(h as usize, expect);
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_plan_and_bad_options_fail_early() {
        let (a, b) = (gear_plan(2), gear_plan(2));
        assert_eq!(a.visiting_order, b.visiting_order);
        let qa: Vec<_> = a
            .visiting_order
            .iter()
            .map(|&k| a.refinement.pool.q[k].clone())
            .collect();
        let qb: Vec<_> = b
            .visiting_order
            .iter()
            .map(|&k| b.refinement.pool.q[k].clone())
            .collect();
        assert_eq!(qa, qb);
        let inputs = PlanInputs {
            surface: example_surface("parallelepiped"),
            sensor: Sensor::default(),
            cell: Cell::default_stage(),
        };
        let bad = PlanOptions {
            ipcs: 0,
            ..Default::default()
        };
        assert!(matches!(
            run(inputs, &bad, &Quiet),
            Err(Error::InvalidOption { .. })
        ));
    }

    #[test]
    fn plans_sharing_a_scene_and_a_check_are_the_plans_made_alone() {
        let inputs = || PlanInputs {
            surface: example_surface("gear"),
            sensor: Sensor::default(),
            cell: Cell::default_stage(),
        };
        let options = |method: Method, seed: u64| {
            let mut o = PlanOptions {
                ipcs: 16,
                seed,
                ..Default::default()
            };
            o.refine.seed = seed;
            o.refine.method = method;
            o.refine.bo.iterations = 8;
            o
        };
        let i = inputs();
        let scene = Arc::new(Scene::new(i.surface, i.sensor, i.cell).unwrap());
        for seed in [0, 1] {
            // BO first: its evaluations prove clear cones the later plans then use.
            let checked = check_candidates_in(scene.clone(), &options(Method::Bo, seed)).unwrap();
            for method in [Method::Bo, Method::Ws, Method::Bc] {
                let shared = run_checked(checked.clone(), &options(method, seed), &Quiet).unwrap();
                let alone = run(inputs(), &options(method, seed), &Quiet).unwrap();
                assert_eq!(shared.candidates.set.unfeasible, alone.candidates.set.unfeasible);
                assert_eq!(shared.cover.chosen, alone.cover.chosen);
                assert_eq!(shared.visiting_order, alone.visiting_order);
                let q = |p: &Plan| -> Vec<Vec<f64>> {
                    p.visiting_order
                        .iter()
                        .map(|&k| p.refinement.pool.q[k].clone())
                        .collect()
                };
                assert_eq!(q(&shared), q(&alone));
                assert_eq!(shared.covered(), alone.covered());
                assert!(shared.times.total >= shared.times.feasibility);
            }
        }
        // A check made for other candidate settings is refused, not planned on.
        let checked = check_candidates_in(scene.clone(), &options(Method::Bc, 0)).unwrap();
        for other in [
            options(Method::Bc, 1),
            PlanOptions {
                ipcs: 17,
                ..options(Method::Bc, 0)
            },
            PlanOptions {
                standoff: Some(0.45),
                ..options(Method::Bc, 0)
            },
        ] {
            other.validate(&scene.sensor).unwrap();
            let e = run_checked(checked.clone(), &other, &Quiet).err();
            assert!(
                matches!(
                    e,
                    Some(Error::InvalidOption {
                        option: "checked candidates",
                        ..
                    })
                ),
                "{e:?}"
            );
        }
    }

    #[test]
    #[ignore = "reads ../shared/robots: run with `cargo test -- --ignored` beside ../shared"]
    fn moving_sensor_on_a_ur5() {
        shared_path("robots/ur5/ur5.urdf");
        let cell_path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cells/ur5_moving_sensor.toml");
        let cell = Cell::from_toml_file(&cell_path).unwrap();
        assert_eq!(cell.setup, Setup::MovingSensor);
        assert_eq!(cell.chain.dof(), 6);
        let inputs = PlanInputs {
            surface: example_surface("parallelepiped"),
            sensor: Sensor::default(),
            cell,
        };
        let options = PlanOptions {
            ipcs: 12,
            ..Default::default()
        };
        let checked = check_candidates(inputs, &options).unwrap();
        let set = &checked.set;
        assert_eq!(set.feasible.len() + set.unfeasible.len(), 12);
        assert!(!set.feasible.is_empty(), "the UR5 reaches some views of the box");
        let model = &checked.scene.model;
        for &j in &set.feasible {
            let k = &set.checks[j];
            // Moving sensor: the object stays put and the camera moves with q.
            let moved = model.object_in_world(&k.q).to_homogeneous()
                - model.object_in_world(&model.cell.home).to_homogeneous();
            assert!(moved.abs().max() < 1e-15);
            assert!(k.bounded.direction_error <= 2f64.to_radians());
            assert_eq!(model.collision(&k.q), None);
        }
        // At home the arm is clear of the part and the table.
        assert_eq!(model.collision(&model.cell.home), None);
    }
}
