//! What a person looks at (DESIGN.md §8): the part coloured by how many chosen poses see each
//! face — as PLY (MeshLab, CloudCompare) and glTF binary (any glTF viewer, with each pose's
//! sensor frustum) — and one self-contained HTML page with a summary, images rendered here by
//! ray casting on the visibility BVH (the part from several angles; each pose as the sensor
//! sees it) and a plot of coverage against the number of poses in tour order (SVG).

use std::fmt::Write as _;

use base64::Engine as _;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::geometry::{viewing_frame, Pose};
use crate::sensor::Sensor;
use crate::surface::Surface;
use crate::visibility::{BitColumn, Visibility};

/// RGB colour of a face: red when inspectable and unseen, grey on the fixture, greens by the
/// number of poses that see it.
pub fn coverage_color(hits: u32, inspectable: bool) -> [u8; 3] {
    if !inspectable {
        return [150, 150, 150];
    }
    match hits {
        0 => [220, 38, 38],
        1 => [186, 228, 140],
        2 => [120, 198, 110],
        3 => [55, 160, 90],
        _ => [20, 110, 80],
    }
}

/// Per-face colours from per-face hit counts.
pub fn face_colors(surface: &Surface, hits: &[u32]) -> Vec<[u8; 3]> {
    hits.iter()
        .zip(&surface.inspectable)
        .map(|(&h, &s)| coverage_color(h, s))
        .collect()
}

/// Binary PLY of the part (metres, object frame), three vertices per face so each face keeps
/// its own colour (vertex colours, which every viewer reads).
pub fn coverage_ply(surface: &Surface, colors: &[[u8; 3]]) -> Vec<u8> {
    let m = surface.face_count();
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\ncomment viewplan coverage: green = seen (darker = more poses), red = unseen, grey = fixture\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face {m}\nproperty list uchar int vertex_indices\nend_header\n",
        3 * m
    )
    .into_bytes();
    for (i, color) in colors.iter().enumerate().take(m) {
        for p in surface.triangle(i) {
            for c in [p.x, p.y, p.z] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
            out.extend_from_slice(color);
        }
    }
    for i in 0..m {
        out.push(3);
        for k in 0..3 {
            out.extend_from_slice(&((3 * i + k) as i32).to_le_bytes());
        }
    }
    out
}

/// The 8 corners of a sensor's viewing frustum between `near` and `far`, object frame.
pub fn frustum_corners(sensor: &Sensor, camera_in_object: &Pose) -> [Point3<f64>; 8] {
    let (tx, ty) = (
        (0.5 * sensor.camera.fov[0]).tan(),
        (0.5 * sensor.camera.fov[1]).tan(),
    );
    let mut c = [Point3::origin(); 8];
    for (k, d) in [sensor.depth_of_field[0], sensor.depth_of_field[1]]
        .into_iter()
        .enumerate()
    {
        for (m, (sx, sy)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            c[4 * k + m] = camera_in_object * Point3::new(sx * tx * d, sy * ty * d, d);
        }
    }
    c
}

/// glTF 2.0 binary: the coloured part (one triangle primitive, per-vertex colours) and, per
/// pose, its frustum as lines from the camera centre to the far corners and around the near
/// and far rectangles. Object frame, metres (glTF's unit), +z up as in `O`.
pub fn coverage_glb(surface: &Surface, colors: &[[u8; 3]], sensor: &Sensor, poses: &[Pose]) -> Vec<u8> {
    let m = surface.face_count();
    let mut bin: Vec<u8> = Vec::new();
    let put_f32 = |bin: &mut Vec<u8>, v: f32| bin.extend_from_slice(&v.to_le_bytes());
    // Mesh: positions, colours.
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for i in 0..m {
        for p in surface.triangle(i) {
            for (k, c) in [p.x as f32, p.y as f32, p.z as f32].into_iter().enumerate() {
                put_f32(&mut bin, c);
                lo[k] = lo[k].min(c);
                hi[k] = hi[k].max(c);
            }
        }
    }
    let pos_len = bin.len();
    for c in colors.iter().take(m) {
        for _ in 0..3 {
            bin.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    let col_len = bin.len() - pos_len;
    // Frustum lines.
    let line_start = bin.len();
    let mut lines: Vec<Point3<f64>> = Vec::new();
    for p in poses {
        let c = frustum_corners(sensor, p);
        let apex = Point3::from(p.translation.vector);
        for far in &c[4..8] {
            lines.push(apex);
            lines.push(*far);
        }
        for ring in [0, 4] {
            for k in 0..4 {
                lines.push(c[ring + k]);
                lines.push(c[ring + (k + 1) % 4]);
            }
        }
    }
    let mut llo = [f32::INFINITY; 3];
    let mut lhi = [f32::NEG_INFINITY; 3];
    for p in &lines {
        for (k, c) in [p.x as f32, p.y as f32, p.z as f32].into_iter().enumerate() {
            put_f32(&mut bin, c);
            llo[k] = llo[k].min(c);
            lhi[k] = lhi[k].max(c);
        }
    }
    let line_len = bin.len() - line_start;
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut meshes = vec![serde_json::json!({
        "name": "part coloured by coverage",
        "primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "material": 0, "mode": 4}]
    })];
    let mut accessors = vec![
        serde_json::json!({"bufferView": 0, "componentType": 5126, "count": 3 * m, "type": "VEC3", "min": lo, "max": hi}),
        serde_json::json!({"bufferView": 1, "componentType": 5121, "normalized": true, "count": 3 * m, "type": "VEC4"}),
    ];
    let mut views = vec![
        serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": pos_len, "target": 34962}),
        serde_json::json!({"buffer": 0, "byteOffset": pos_len, "byteLength": col_len, "target": 34962}),
    ];
    let mut nodes = vec![serde_json::json!({"name": "part", "mesh": 0})];
    if !lines.is_empty() {
        views.push(serde_json::json!({"buffer": 0, "byteOffset": line_start, "byteLength": line_len, "target": 34962}));
        accessors.push(serde_json::json!({"bufferView": 2, "componentType": 5126, "count": lines.len(), "type": "VEC3", "min": llo, "max": lhi}));
        meshes.push(serde_json::json!({
            "name": "sensor frustums",
            "primitives": [{"attributes": {"POSITION": 2}, "material": 1, "mode": 1}]
        }));
        nodes.push(serde_json::json!({"name": "frustums", "mesh": 1}));
    }
    let node_ids: Vec<usize> = (0..nodes.len()).collect();
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": concat!("viewplan ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": node_ids}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [
            {"name": "coverage", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 1.0}, "doubleSided": true},
            {"name": "frustum", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.3, 0.9, 1], "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]
    });
    let mut js = serde_json::to_vec(&json).expect("glTF JSON");
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// An RGB image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// PNG bytes.
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("PNG header");
            w.write_image_data(&self.rgb).expect("PNG data");
        }
        out
    }
}

/// Renders the part by ray casting from `camera` (camera frame: z forward, y up, x to the
/// image's left) with the given full fields of view, colouring faces with `colors` under
/// headlight shading.
pub fn render(
    vis: &Visibility,
    surface: &Surface,
    colors: &[[u8; 3]],
    camera: &Pose,
    fov: [f64; 2],
    size: [u32; 2],
    background: [u8; 3],
) -> Image {
    let [w, h] = size;
    let (tx, ty) = ((0.5 * fov[0]).tan(), (0.5 * fov[1]).tan());
    let origin = Point3::from(camera.translation.vector);
    let rgb: Vec<u8> = (0..h)
        .into_par_iter()
        .flat_map_iter(|v| {
            (0..w).flat_map(move |u| {
                let x = -(2.0 * (u as f64 + 0.5) / w as f64 - 1.0) * tx;
                let y = -(2.0 * (v as f64 + 0.5) / h as f64 - 1.0) * ty;
                let dir = camera.rotation * Vector3::new(x, y, 1.0);
                match vis.bvh().closest_hit(&origin, &dir) {
                    Some((f, _)) => {
                        let shade = 0.35 + 0.65 * surface.normals[f].dot(&dir.normalize()).abs();
                        colors[f].map(|c| (c as f64 * shade).round().min(255.0) as u8)
                    }
                    None => background,
                }
            })
        })
        .collect();
    Image {
        width: w,
        height: h,
        rgb,
    }
}

/// Views of the whole part: three from above at 120° steps and one from below.
pub fn overview_cameras(surface: &Surface, fov: f64) -> Vec<(String, Pose)> {
    let c = surface.bbox_center();
    let dist = 0.5 * surface.diagonal() / (0.5 * fov).tan() * 1.15;
    [
        (30.0, 35.0, "front left, from above"),
        (150.0, 35.0, "back, from above"),
        (270.0, 35.0, "front right, from above"),
        (210.0, -40.0, "from below"),
    ]
    .iter()
    .map(|(az, el, name)| {
        let (a, e) = (f64::to_radians(*az), f64::to_radians(*el));
        let d = Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        (name.to_string(), viewing_frame(c + d * dist, -d))
    })
    .collect()
}

/// Colours for one pose's thumbnail: what it sees in green, the rest grey.
pub fn pose_colors(surface: &Surface, seen: &BitColumn) -> Vec<[u8; 3]> {
    (0..surface.face_count())
        .map(|i| {
            if seen.get(i) {
                [60, 170, 90]
            } else if surface.inspectable[i] {
                [175, 175, 175]
            } else {
                [120, 120, 120]
            }
        })
        .collect()
}

/// SVG line plot of coverage (%) against the number of poses.
pub fn coverage_plot_svg(count: &[f64], area: &[f64]) -> String {
    use plotters::prelude::*;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 360)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let n = count.len().max(1);
        let lo = count.iter().chain(area).cloned().fold(100.0, f64::min).min(100.0);
        let y0 = (lo / 10.0).floor() * 10.0;
        let chart = ChartBuilder::on(&root)
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .caption("coverage against poses in tour order", ("sans-serif", 18))
            .build_cartesian_2d(0f64..n as f64, y0.min(95.0)..100.5f64);
        if let Ok(mut chart) = chart {
            let _ = chart
                .configure_mesh()
                .x_desc("poses visited")
                .y_desc("coverage %")
                .draw();
            let pts = |v: &[f64]| -> Vec<(f64, f64)> {
                std::iter::once((0.0, 0.0f64.max(y0)))
                    .chain(v.iter().enumerate().map(|(k, c)| ((k + 1) as f64, *c)))
                    .collect()
            };
            let _ = chart
                .draw_series(LineSeries::new(pts(count), BLUE.stroke_width(2)))
                .map(|s| {
                    s.label("by face count")
                        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE))
                });
            let _ = chart
                .draw_series(LineSeries::new(pts(area), RED.stroke_width(2)))
                .map(|s| {
                    s.label("by area")
                        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED))
                });
            let _ = chart.draw_series(
                count
                    .iter()
                    .enumerate()
                    .map(|(k, c)| Circle::new(((k + 1) as f64, *c), 3, BLUE.filled())),
            );
            let _ = chart
                .configure_series_labels()
                .background_style(WHITE)
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw();
        }
        let _ = root.present();
    }
    svg
}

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

/// The four output files of a plan: `plan.json`, `coverage.ply`, `coverage.glb`,
/// `report.html`, as (name, bytes). The meshes and the report are rendered first so that
/// their time (`times.report`) is in plan.json.
pub fn plan_files(plan: &mut crate::plan::Plan) -> anyhow::Result<Vec<(&'static str, Vec<u8>)>> {
    let t = std::time::Instant::now();
    let ws = plan.workspace();
    let s = &ws.surface;
    let hits = plan.face_hits();
    let colors = face_colors(s, &hits);
    let poses: Vec<Pose> = plan
        .visiting_order
        .iter()
        .map(|&k| plan.refinement.pool.camera_in_object[k])
        .collect();
    let ply = coverage_ply(s, &colors);
    let glb = coverage_glb(s, &colors, &ws.sensor, &poses);
    let html = report_html(plan, &colors);
    plan.times.report = t.elapsed().as_secs_f64();
    let mut json = serde_json::to_vec_pretty(&plan.document())?;
    json.push(b'\n');
    Ok(vec![
        ("plan.json", json),
        ("coverage.ply", ply),
        ("coverage.glb", glb),
        ("report.html", html.into_bytes()),
    ])
}

/// The self-contained HTML report.
pub fn report_html(plan: &crate::plan::Plan, colors: &[[u8; 3]]) -> String {
    let ws = plan.workspace();
    let s = &ws.surface;
    let set = &plan.stage.set;
    let cov = plan.coverage();
    let c = &plan.cover;
    let cell = &ws.model.cell;
    let names = cell.chain.joint_names();
    let revolute: Vec<bool> = cell
        .chain
        .active
        .iter()
        .map(|&j| cell.chain.robot.joints[j].kind == crate::kinematics::JointType::Revolute)
        .collect();
    let covered = plan.covered();
    let uncovered = ws.inspectable.count - ws.inspectable.coverage(&covered).faces;
    let reasons: Vec<String> = crate::feasibility::Reason::ALL
        .iter()
        .map(|r| format!("{} {}", r.name(), set.count(*r)))
        .collect();
    let t = &plan.times;
    let summary = table(&[
        ("part", format!("{} — {} faces, {} inspectable", s.source.path, s.face_count(), ws.inspectable.count)),
        ("units / up / scale", format!("{} / {} / {}", s.source.units, s.source.up, s.source.scale)),
        ("SHA-256", s.source.sha256.clone()),
        ("sensor", ws.sensor.name.clone()),
        ("cell", format!("{} ({}), {:?}, joints {}", cell.name, cell.source, cell.setup, names.join(", "))),
        ("method / seed", format!("{} / {}", plan.refinement.method, plan.stage.seed)),
        ("#IPCs", plan.stage.candidates.len().to_string()),
        ("|Φ| feasible", set.feasible.len().to_string()),
        ("|Υ| unfeasible", format!("{} ({})", set.unfeasible.len(), reasons.join(", "))),
        ("refined set", format!("{} poses, coverage {:.2} %", plan.refinement.pool.len(), 100.0 * plan.refinement.coverage(&ws.inspectable).count)),
        ("#OFIPs (chosen poses)", plan.visiting_order.len().to_string()),
        ("coverage", format!("{:.2} % by face count, {:.2} % by area", 100.0 * cov.count, 100.0 * cov.area)),
        ("faces left uncovered", format!("{uncovered} ({} seen by no pose of the refined set)", c.uncoverable.len())),
        ("set cover", format!("{:?}, LP bound {:.2}, gap {:.2} %, greedy {} poses, rows {} → {} → {}", c.status, c.lp_bound, 100.0 * c.gap, c.greedy.len(), c.rows, c.unique_rows, c.reduced_rows)),
        ("tour", format!("{:.1} s ({} order; given order {:.1} s)", plan.tour.time, if plan.tour.exact { "exact" } else { "heuristic" }, plan.tour.unordered_time)),
        ("stage times", format!(
            "setup {:.2} s, candidates {:.2} s, feasibility {:.2} s, refinement {:.2} s, set cover {:.2} s, tour {:.3} s",
            t.setup, t.candidates, t.feasibility, t.refine, t.cover, t.tour
        )),
    ]);
    let fov = 30f64.to_radians();
    let views: Vec<String> = overview_cameras(s, fov)
        .iter()
        .map(|(name, cam)| {
            let img = render(&ws.visibility, s, colors, cam, [fov, fov], [420, 420], [255, 255, 255]);
            format!("<figure><img alt=\"part {name}\" src=\"{}\" width=\"420\" height=\"420\"><figcaption>{}</figcaption></figure>", png_data_uri(&img.png()), esc(name))
        })
        .collect();
    let aspect = ws.sensor.camera.resolution[1] as f64 / ws.sensor.camera.resolution[0] as f64;
    let (tw, th) = (240u32, (240.0 * aspect).round().max(1.0) as u32);
    let cumulative = plan.cumulative_coverage();
    let mut prev = 0;
    let rows: Vec<String> = plan
        .visiting_order
        .iter()
        .enumerate()
        .map(|(step, &k)| {
            let col = plan.refinement.pool.visibility.column(k);
            let img = render(&ws.visibility, s, &pose_colors(s, col), &plan.refinement.pool.camera_in_object[k], ws.sensor.camera.fov, [tw, th], [40, 44, 52]);
            let q = &plan.refinement.pool.q[k];
            let joints: Vec<String> = names
                .iter()
                .zip(q)
                .zip(&revolute)
                .map(|((n, v), r)| if *r { format!("{n} {:.2}°", v.to_degrees()) } else { format!("{n} {:.1} mm", v * 1e3) })
                .collect();
            let cum = cumulative[step];
            let new = cum.faces - prev;
            prev = cum.faces;
            format!(
                "<tr><td>{}</td><td><img alt=\"pose {} as the sensor sees it\" src=\"{}\" width=\"{tw}\" height=\"{th}\"></td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{:.2} %</td></tr>",
                step + 1,
                step + 1,
                png_data_uri(&img.png()),
                esc(&joints.join(", ")),
                plan.refinement.pool.origin[k],
                col.count_and(&ws.inspectable.mask),
                new,
                100.0 * cum.count
            )
        })
        .collect();
    let count: Vec<f64> = cumulative.iter().map(|c| 100.0 * c.count).collect();
    let area: Vec<f64> = cumulative.iter().map(|c| 100.0 * c.area).collect();
    let plot = coverage_plot_svg(&count, &area);
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>viewplan — {title}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #1f2328; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
th, td {{ border: 1px solid #d0d7de; padding: 4px 8px; text-align: left; vertical-align: middle; }}
table.kv th {{ background: #f6f8fa; width: 14em; }}
figure {{ display: inline-block; margin: 0 8px 8px 0; }}
figcaption {{ text-align: center; font-size: 90%; }}
.legend span {{ display: inline-block; padding: 2px 8px; margin-right: 6px; border-radius: 3px; }}
</style></head><body>
<h1>Inspection plan: {title}</h1>
{summary}
<h2>The part, coloured by how many chosen poses see each face</h2>
<p class="legend"><span style="background:#bae48c">1 pose</span><span style="background:#78c66e">2</span><span style="background:#37a05a;color:#fff">3</span><span style="background:#146e50;color:#fff">4+</span><span style="background:#dc2626;color:#fff">not seen</span><span style="background:#969696;color:#fff">on the fixture (not inspectable)</span></p>
{views}
<p>Open <code>coverage.ply</code> in MeshLab or CloudCompare, or <code>coverage.glb</code> (with each pose's sensor frustum) in any glTF viewer.</p>
<h2>Coverage against the number of poses, in tour order</h2>
{plot}
<h2>Poses in visiting order</h2>
<p>Each thumbnail is the part as the sensor sees it from that pose (ray cast with the sensor's field of view): green faces are measured from this pose.</p>
<table><tr><th>#</th><th>sensor view</th><th>joints</th><th>origin</th><th>faces seen</th><th>newly covered</th><th>coverage after</th></tr>
{rows}
</table>
<p>viewplan {version}</p>
</body></html>
"#,
        title = esc(&s.source.path),
        summary = summary,
        views = views.join("\n"),
        plot = plot,
        rows = rows.join("\n"),
        version = env!("CARGO_PKG_VERSION"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{MeshInput, MeshOptions};

    #[test]
    fn ply_and_glb_are_well_formed() {
        let s = Surface::load(
            &MeshInput::Example("parallelepiped".into()),
            &MeshOptions::default(),
        )
        .unwrap();
        let hits: Vec<u32> = (0..s.face_count() as u32).map(|i| i % 4).collect();
        let colors = face_colors(&s, &hits);
        let ply = coverage_ply(&s, &colors);
        // Reads back with the PLY loader (same faces).
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.ply");
        std::fs::write(&p, &ply).unwrap();
        let back = Surface::load_file(
            &p,
            &MeshOptions {
                units: crate::surface::Units::M,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(back.face_count(), s.face_count());
        let poses = crate::visibility::sphere_poses(s.bbox_center(), 0.5, 3);
        let glb = coverage_glb(&s, &colors, &Sensor::default(), &poses);
        assert_eq!(&glb[0..4], b"glTF");
        let total = u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize;
        assert_eq!(total, glb.len());
        let jlen = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
        let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
        assert_eq!(json["accessors"][0]["count"], 3 * s.face_count());
        // Per pose 12 segments (4 from the centre, 4 around the near and 4 around the far
        // rectangle) of 2 vertices each.
        assert_eq!(json["accessors"][2]["count"], 3 * 24);
        let blen = json["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
        assert_eq!(20 + jlen + 8 + blen, glb.len());
    }

    #[test]
    fn render_sees_the_part_in_the_middle() {
        let s = Surface::load(&MeshInput::Example("gear".into()), &MeshOptions::default()).unwrap();
        let vis = Visibility::new(&s, &Sensor::default());
        let colors = vec![[0, 200, 0]; s.face_count()];
        let cam = &overview_cameras(&s, 30f64.to_radians())[0].1;
        let img = render(
            &vis,
            &s,
            &colors,
            cam,
            [30f64.to_radians(); 2],
            [64, 64],
            [255, 255, 255],
        );
        let px = |u: usize, v: usize| &img.rgb[3 * (v * 64 + u)..3 * (v * 64 + u) + 3];
        assert_eq!(px(0, 0), &[255, 255, 255], "corner is background");
        assert!(px(32, 32)[1] > 50 && px(32, 32)[0] == 0, "centre shows the part");
        let png = img.png();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn plot_is_svg() {
        let svg = coverage_plot_svg(&[60.0, 90.0, 99.0], &[55.0, 88.0, 98.5]);
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        assert!(svg.contains("<polyline") || svg.contains("<path"));
    }
}
