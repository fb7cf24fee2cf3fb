//! `viewplan plan`: the whole pipeline; writes plan.json, the coverage meshes and the report.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use viewplan::cover::CoverOptions;
use viewplan::output::write_plan;
use viewplan::pipeline::{run as run_pipeline, Progress};

use crate::args::{load_sensor, GlobalArgs, MeshArgs, PlanningArgs, ReachArgs, RefineMethodArgs};
use crate::progress::Bars;

#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    planning: PlanningArgs,
    #[command(flatten)]
    refine: RefineMethodArgs,
    /// Time limit of the exact set cover (HiGHS), seconds.
    #[arg(long, default_value_t = 60.0)]
    cover_time_limit: f64,
    /// Choose the fewest poses that see at least this share (0–1) of the inspectable faces,
    /// e.g. 0.995, and that share of the area the poses can see. Default: for global, what
    /// the cell can see less 0.1 point, at most 0.998; for bc, ws and bo, every face some pose
    /// sees.
    #[arg(long)]
    coverage_target: Option<f64>,
    #[command(flatten)]
    global: GlobalArgs,
    #[command(flatten)]
    reach: ReachArgs,
    /// Skip the reachable-surface estimate (coverage is then stated against the part only).
    #[arg(long)]
    no_reachable: bool,
    /// Output folder (replaced as a whole when the plan is complete).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &PlanArgs) -> Result<()> {
    let mut options = args.planning.options(args.refine.options(args.planning.seed));
    options.cover = CoverOptions {
        time_limit: args.cover_time_limit,
        exact: true,
        coverage_target: args.coverage_target,
    };
    options.reachable = (!args.no_reachable).then(|| args.reach.options(args.planning.seed));
    options.global = args.global.options(args.planning.seed);
    // Checked before the part is read: a typo in an option fails at once. The sensor is
    // read first, as the standoff must lie in its depth of field.
    let sensor = load_sensor(&args.planning.sensor)?;
    options.validate(&sensor)?;
    let inputs = args.planning.inputs_with_sensor(&args.mesh, sensor)?;
    let bars = Bars::on_terminal();
    let plan = run_pipeline(inputs, &options, &bars)?;
    bars.start("report", 1);
    let report_start = std::time::Instant::now();
    write_plan(&args.out, &plan)?;
    let report_seconds = report_start.elapsed().as_secs_f64();
    bars.finish();
    let scene = plan.scene();
    let cov = plan.coverage();
    let c = &plan.cover;
    println!(
        "{}: {} faces ({} inspectable)",
        scene.surface.source.path,
        scene.surface.face_count(),
        scene.inspectable.count
    );
    println!(
        "#IPCs {}  |Φ| {}  |Υ| {}  refined set {} ({})",
        plan.candidates.candidates.len(),
        plan.candidates.set.feasible.len(),
        plan.candidates.set.unfeasible.len(),
        plan.refinement.pool.len(),
        plan.refinement.method
    );
    println!(
        "#OFIPs {}  coverage {:.2} % by count, {:.2} % by area",
        plan.visiting_order.len(),
        100.0 * cov.count,
        100.0 * cov.area
    );
    if let (Some(c), Some(r)) = (plan.coverage_of_reachable(), &plan.reachable) {
        println!(
            "{:.2} % of what this cell can see (it reaches {:.2} % of the part from {} configurations{})",
            100.0 * c.count,
            100.0 * r.coverage_of_part.count,
            r.samples,
            if r.converged {
                ""
            } else {
                "; the estimate was still growing"
            }
        );
    }
    if let Some(g) = &plan.global {
        println!(
            "global: pool {} ({} feasible, {} sampled, {} aimed, {} generated), target {:.2} % \
             ({:.2} % of the area), start {} poses, LP bound of the pool {}{}",
            plan.refinement.pool.len(),
            g.pool.feasible,
            g.pool.sampled,
            g.pool.aimed,
            g.pool.generated,
            100.0 * g.coverage_target,
            100.0 * g.required_area_share,
            g.start_poses,
            g.lp_bound.map_or("not proven".to_string(), |b| format!("{b:.2}")),
            if g.rounds_exhausted {
                " (search rounds ran out)"
            } else {
                ""
            }
        );
    }
    println!(
        "set cover: {:?}, {} (greedy: {} poses){}",
        c.status,
        c.bound_summary(),
        c.greedy.len(),
        c.working_set.map_or(String::new(), |w| format!(
            "; the pool sifted to {} poses in {} LP rounds",
            w.poses, w.rounds
        ))
    );
    let m = &plan.moves;
    let (straight, planned, blocked) = m.counts();
    println!(
        "tour: {:.1} s with {:.2} s at each pose (given order {:.1} s); moves: {straight} straight, {planned} planned around obstacles, {blocked} blocked — every move checked at {:.1} mm ({} configurations)",
        plan.tour.time,
        m.dwell,
        plan.tour.unordered_time,
        1e3 * m.resolution,
        m.configurations_checked
    );
    let unreachable = plan.unreachable_steps();
    if !unreachable.is_empty() {
        let steps: Vec<String> = unreachable.iter().map(usize::to_string).collect();
        eprintln!(
            "warning: no collision-free path was found to the pose(s) at step {} in this order; plan.json lists the blocked moves (raise the planning budget, or move the cell's bodies)",
            steps.join(", ")
        );
    }
    let t = &plan.times;
    println!(
        "time: setup {:.2} s, candidates {:.2} s, feasibility {:.2} s, reachable {:.2} s, refinement {:.2} s, cover {:.2} s, tour {:.3} s, report {:.2} s",
        t.setup, t.candidates, t.feasibility, t.reachable, t.refine, t.cover, t.tour, report_seconds
    );
    println!(
        "wrote {}/{{plan.json, coverage.ply, coverage.glb, report.html}}",
        args.out.display()
    );
    Ok(())
}
