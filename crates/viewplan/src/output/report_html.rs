//! The self-contained HTML report a person opens (design §8): a summary, the part rendered
//! from several angles coloured by coverage, the coverage curve, and one row per pose in
//! visiting order with a thumbnail of what the sensor sees from there.

use std::fmt::Write as _;

use base64::Engine as _;

use super::plot::coverage_plot_svg;
use super::render::{overview_cameras, pose_colors, render};
use crate::bitset::BitSet;
use crate::feasibility::Reason;
use crate::kinematics::JointType;
use crate::pipeline::{Plan, PlanStep};
use crate::reachable::Unreachable;
use crate::surface::Surface;
use crate::visibility::cad_face_coverage;

/// The reports' stylesheet (this one and the alignment's).
pub const REPORT_STYLE: &str =
    "body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #1f2328; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #d0d7de; padding: 4px 8px; text-align: left; vertical-align: middle; }
table.kv th { background: #f6f8fa; width: 14em; }
figure { display: inline-block; margin: 0 8px 8px 0; }
figcaption { text-align: center; font-size: 90%; }
.legend span { display: inline-block; padding: 2px 8px; margin-right: 6px; border-radius: 3px; }";

/// `data:` URI of PNG bytes.
pub fn png_data_uri(png: &[u8]) -> String {
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(png)
    )
}

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One section of key/value rows.
pub fn table(rows: &[(&str, String)]) -> String {
    let mut s = String::from("<table class=\"kv\">");
    for (k, v) in rows {
        let _ = write!(s, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
    }
    s.push_str("</table>");
    s
}

/// The reasons faces lie outside the reachable surface, as one line.
fn unreachable_text(u: &Unreachable) -> String {
    let mut parts: Vec<String> = u
        .blocked_by
        .iter()
        .map(|(body, n)| format!("{n} blocked by {body}"))
        .collect();
    parts.push(format!("{} beyond the incidence limit", u.beyond_incidence));
    parts.push(format!("{} seen from no sampled pose", u.not_seen));
    parts.join(", ")
}

/// The self-contained HTML report.
pub fn report_html(plan: &Plan, steps: &[PlanStep], colors: &[[u8; 3]]) -> String {
    let ws = plan.scene();
    let surface = &ws.surface;
    let set = &plan.candidates.set;
    let cov = plan.coverage();
    let c = &plan.cover;
    let cell = &ws.model.cell;
    let names = cell.chain.joint_names();
    let revolute: Vec<bool> = cell
        .chain
        .active
        .iter()
        .map(|&j| cell.chain.robot.joints[j].kind == JointType::Revolute)
        .collect();
    let uncovered = ws.inspectable.count - cov.faces;
    let reasons: Vec<String> = Reason::ALL
        .iter()
        .map(|r| format!("{} {}", r.name(), set.count(*r)))
        .collect();
    let t = &plan.times;
    let summary = table(&[
        ("part", format!("{} — {} faces, {} inspectable", surface.source.path, surface.face_count(), ws.inspectable.count)),
        ("units / up / scale", format!("{} / {} / {}", surface.source.units, surface.source.up, surface.source.scale)),
        ("SHA-256", surface.source.sha256.clone()),
        ("sensor", ws.sensor.name.clone()),
        ("cell", format!("{} ({}), {:?}, joints {}", cell.name, cell.source, cell.setup, names.join(", "))),
        ("method / seed", format!("{} / {}", plan.refinement.method, plan.candidates.seed)),
        ("#IPCs", plan.candidates.candidates.len().to_string()),
        ("|Φ| feasible", set.feasible.len().to_string()),
        ("|Υ| unfeasible", format!("{} ({})", set.unfeasible.len(), reasons.join(", "))),
        ("refined set", format!("{} poses, coverage {:.2} %", plan.refinement.pool.len(), 100.0 * plan.refinement.coverage(&ws.inspectable).count)),
        ("#OFIPs (chosen poses)", plan.visiting_order.len().to_string()),
        ("coverage", format!("{:.2} % by face count, {:.2} % by area", 100.0 * cov.count, 100.0 * cov.area)),
        ("of what this cell can see", match (plan.coverage_of_reachable(), &plan.reachable) {
            (Some(c), Some(r)) => format!(
                "{:.2} % (the cell reaches {:.2} % of the part from {} sampled configurations{}; unreached: {})",
                100.0 * c.count,
                100.0 * r.coverage_of_part.count,
                r.samples,
                if r.converged { "" } else { ", still growing" },
                unreachable_text(&r.unreachable)
            ),
            _ => "not estimated".into(),
        }),
        ("global method", match &plan.global {
            Some(g) => format!(
                "target {:.2} % of the faces and {:.2} % of the area; pool {} feasible + {} sampled + {} aimed + {} generated; exact cover before the search {} poses; LP bound of the final pool {}",
                100.0 * g.coverage_target,
                100.0 * g.required_area_share,
                g.pool.feasible,
                g.pool.sampled,
                g.pool.aimed,
                g.pool.generated,
                g.start_poses,
                g.lp_bound.map_or("not proven".to_string(), |b| format!("{b:.2}"))
            ),
            None => "not used".into(),
        }),
        ("faces left uncovered", format!("{uncovered} ({} seen by no pose of the refined set)", c.uncoverable.len())),
        ("set cover", format!("{:?}, {}, greedy {} poses, rows {} → {} → {}", c.status, c.bound_summary(), c.greedy.len(), c.rows, c.unique_rows, c.reduced_rows)),
        ("tour", {
            let (straight, planned, blocked) = plan.moves.counts();
            format!(
                "{:.1} s of moves and dwells ({} order; given order {:.1} s); {} moves: {straight} straight, {planned} planned around obstacles, {blocked} blocked; {:.2} s at each pose",
                plan.tour.time,
                if plan.tour.exact { "exact" } else { "heuristic" },
                plan.tour.unordered_time,
                plan.moves.moves.len(),
                plan.moves.dwell
            )
        }),
        ("stage times", format!(
            "setup {:.2} s, candidates {:.2} s, feasibility {:.2} s, reachable surface {:.2} s, refinement {:.2} s, set cover {:.2} s, tour {:.3} s",
            t.setup, t.candidates, t.feasibility, t.reachable, t.refine, t.cover, t.tour
        )),
    ]);
    let fov = 30f64.to_radians();
    let views: Vec<String> = overview_cameras(surface, fov)
        .iter()
        .map(|(name, cam)| {
            let img = render(&ws.visibility, surface, colors, cam, [fov, fov], [420, 420], [255, 255, 255]);
            format!("<figure><img alt=\"part {name}\" src=\"{}\" width=\"420\" height=\"420\"><figcaption>{}</figcaption></figure>", png_data_uri(&img.png()), esc(name))
        })
        .collect();
    let aspect = ws.sensor.camera.resolution[1] as f64 / ws.sensor.camera.resolution[0] as f64;
    let (tw, th) = (240u32, (240.0 * aspect).round().max(1.0) as u32);
    let rows: Vec<String> = steps
        .iter()
        .enumerate()
        .map(|(step, s)| {
            let k = s.pool_index;
            let col = plan.refinement.pool.visibility.column(k);
            let img = render(&ws.visibility, surface, &pose_colors(surface, col), &plan.refinement.pool.camera_in_object[k], ws.sensor.camera.fov, [tw, th], [40, 44, 52]);
            let q = &plan.refinement.pool.q[k];
            let joints: Vec<String> = names
                .iter()
                .zip(q)
                .zip(&revolute)
                .map(|((n, v), r)| if *r { format!("{n} {:.2}°", v.to_degrees()) } else { format!("{n} {:.1} mm", v * 1e3) })
                .collect();
            format!(
                "<tr><td>{}</td><td><img alt=\"pose {} as the sensor sees it\" src=\"{}\" width=\"{tw}\" height=\"{th}\"></td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{:.2} %</td></tr>",
                step + 1,
                step + 1,
                png_data_uri(&img.png()),
                esc(&joints.join(", ")),
                plan.refinement.pool.origin[k],
                s.seen.count(),
                s.newly_seen,
                100.0 * s.coverage_after.count
            )
        })
        .collect();
    let stop = |i: usize| {
        if i == 0 || i == steps.len() + 1 {
            "home".to_string()
        } else {
            i.to_string()
        }
    };
    let move_rows: Vec<String> = plan
        .moves
        .moves
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let hit = m
                .straight_collision
                .as_ref()
                .map_or(String::new(), |(a, b)| format!("{a} / {b}"));
            format!(
                "<tr><td>{} → {}</td><td>{:?}</td><td>{:.2} s</td><td>{}</td><td>{}</td></tr>",
                stop(i),
                stop(i + 1),
                m.kind,
                m.duration(),
                m.via_points().len(),
                esc(&hit)
            )
        })
        .collect();
    let cad = cad_faces_section(surface, &plan.covered());
    let count: Vec<f64> = steps.iter().map(|s| 100.0 * s.coverage_after.count).collect();
    let area: Vec<f64> = steps.iter().map(|s| 100.0 * s.coverage_after.area).collect();
    let plot = coverage_plot_svg(&count, &area);
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>viewplan — {title}</title>
<style>
{style}
</style></head><body>
<h1>Inspection plan: {title}</h1>
{summary}
<h2>The part, coloured by how many chosen poses see each face</h2>
<p class="legend"><span style="background:#bae48c">1 pose</span><span style="background:#78c66e">2</span><span style="background:#37a05a;color:#fff">3</span><span style="background:#146e50;color:#fff">4+</span><span style="background:#dc2626;color:#fff">not seen</span><span style="background:#969696;color:#fff">on the fixture (not inspectable)</span></p>
{views}
<p>Open <code>coverage.ply</code> in MeshLab or CloudCompare, or <code>coverage.glb</code> (with each pose's sensor frustum) in any glTF viewer.</p>
{cad}
<h2>Coverage against the number of poses, in tour order</h2>
{plot}
<h2>Poses in visiting order</h2>
<p>Each thumbnail is the part as the sensor sees it from that pose (ray cast with the sensor's field of view): green faces are measured from this pose.</p>
<table><tr><th>#</th><th>sensor view</th><th>joints</th><th>origin</th><th>faces seen</th><th>newly covered</th><th>coverage after</th></tr>
{rows}
</table>
<h2>Moves</h2>
<p>Every move is checked for collisions at samples no body point travels more than {resolution:.1} mm between; a blocked straight move is planned around (via-points in plan.json). Durations are synchronised trapezoidal profiles; the robot then dwells {dwell:.2} s at the pose.</p>
<table><tr><th>move</th><th>kind</th><th>duration</th><th>via-points</th><th>the straight move would hit</th></tr>
{move_rows}
</table>
<p>viewplan {version}</p>
</body></html>
"#,
        title = esc(&surface.source.path),
        summary = summary,
        views = views.join("\n"),
        plot = plot,
        cad = cad,
        style = REPORT_STYLE,
        rows = rows.join("\n"),
        move_rows = move_rows.join("\n"),
        resolution = 1e3 * plan.moves.resolution,
        dwell = plan.moves.dwell,
        version = env!("CARGO_PKG_VERSION"),
    )
}

/// Faces of a STEP part shown at most, the least covered first.
const CAD_ROWS: usize = 40;

/// The report's section on a STEP part's CAD faces: how many are wholly covered, and the
/// least covered ones with their kind and coverage by area. Empty for a mesh part.
fn cad_faces_section(surface: &Surface, covered: &BitSet) -> String {
    let Some(mut faces) = cad_face_coverage(surface, covered) else {
        return String::new();
    };
    faces.retain(|f| f.coverage_by_area.is_some());
    let full = faces
        .iter()
        .filter(|f| f.coverage_by_area >= Some(1.0 - 1e-12))
        .count();
    faces.sort_by(|a, b| {
        a.coverage_by_area
            .partial_cmp(&b.coverage_by_area)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.number.cmp(&b.number))
    });
    let rows: Vec<String> = faces
        .iter()
        .filter(|f| f.coverage_by_area < Some(1.0 - 1e-12))
        .take(CAD_ROWS)
        .map(|f| {
            format!(
                "<tr><td>#{}</td><td>#{}</td><td>{}</td><td>{:.1} mm²</td><td>{:.1} %</td></tr>",
                f.number,
                f.step_id,
                esc(&f.kind),
                f.inspectable_area * 1e6,
                100.0 * f.coverage_by_area.unwrap_or(0.0)
            )
        })
        .collect();
    let partial = faces.len() - full;
    let mut html = format!(
        "<h2>CAD faces</h2>\n<p>{full} of the part's {} inspectable CAD faces are wholly covered.",
        faces.len()
    );
    if partial > 0 {
        let which = if rows.len() == partial {
            format!("The other {partial}")
        } else {
            format!("The {} least covered of the other {partial}", rows.len())
        };
        html.push_str(&format!(
            " {which} (plan.json's <code>totals.cad_faces</code> lists every face):</p>\n<table><tr><th>face</th><th>STEP entity</th><th>surface</th><th>inspectable area</th><th>covered by area</th></tr>\n{}\n</table>",
            rows.join("\n")
        ));
    } else {
        html.push_str("</p>");
    }
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_text_is_escaped() {
        assert_eq!(esc("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        let t = table(&[("part <x>", "1 & 2".into())]);
        assert!(t.contains("<th>part &lt;x&gt;</th><td>1 &amp; 2</td>"), "{t}");
        assert!(png_data_uri(&[1, 2, 3]).starts_with("data:image/png;base64,AQID"));
    }
}
