//! The alignment's HTML report: the merged cloud from the plan report's overview angles,
//! after forward kinematics alone and after ICP, each point coloured by its signed distance
//! to the model (saturated at the coverage tolerance), then one row per scan.

use super::align_scans::{AlignOptions, Alignment, Correction};
use crate::geometry::degrees_for_display;
use crate::output::alignment_html::{alignment_html, AlignmentReport, CloudView};
use crate::output::cloud_render::{distance_color, render_cloud, CloudPicture};
use crate::output::render::overview_cameras;
use crate::scene::Scene;

/// Side of each view, pixels.
const VIEW_SIZE: u32 = 400;

/// The report of `alignment` of the scans of `title` (the plan's part) in `scene`.
pub fn alignment_report(scene: &Scene, alignment: &Alignment, options: &AlignOptions, title: &str) -> String {
    let fov = 30f64.to_radians();
    let surface = &scene.surface;
    // A view spans 1.15 diagonals (overview_cameras); splats wide enough to close the gaps
    // between voxels.
    let pixel = 1.15 * surface.diagonal() / VIEW_SIZE as f64;
    let splat = ((1.5 * options.voxel / pixel).ceil() as u32).clamp(1, 8);
    let scale = options.tolerance;
    let colors = |d: &[f64]| -> Vec<[u8; 3]> { d.iter().map(|&x| distance_color(x, scale)).collect() };
    let (before, after) = (colors(&alignment.distance_fk), colors(&alignment.distance));
    let views: Vec<CloudView> = overview_cameras(surface, fov)
        .into_iter()
        .map(|(name, camera)| {
            let picture = CloudPicture {
                camera,
                fov: [fov, fov],
                size: [VIEW_SIZE, VIEW_SIZE],
                splat,
                background: [255, 255, 255],
            };
            let draw = |cloud: &crate::acquisition::PointCloud, c: &[[u8; 3]]| {
                render_cloud(&cloud.points, &cloud.normals, c, &picture).png()
            };
            CloudView {
                name,
                before: draw(&alignment.merged_fk, &before),
                after: draw(&alignment.merged, &after),
                size: [VIEW_SIZE, VIEW_SIZE],
            }
        })
        .collect();
    let rms = |d: &[f64]| (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    let pct = |n: usize| 100.0 * n as f64 / alignment.inspectable.max(1) as f64;
    let correction = match options.correction {
        Correction::Joints(e) => format!(
            "the joint values reached (MAP, prior σ {:.3} mm, {:.3}°)",
            e.linear * 1e3,
            degrees_for_display(e.angular)
        ),
        Correction::Rigid => "a free rigid correction of each camera pose".to_string(),
    };
    let summary = [
        ("scans", alignment.scans.len().to_string()),
        ("ICP corrects", correction),
        (
            "merged cloud",
            format!(
                "{} points at {:.2} mm voxels",
                alignment.merged.len(),
                options.voxel * 1e3
            ),
        ),
        (
            "RMS distance of the merged points to the model",
            format!(
                "{:.1} µm after FK alone, {:.1} µm after ICP",
                rms(&alignment.distance_fk) * 1e6,
                rms(&alignment.distance) * 1e6
            ),
        ),
        (
            "multi-view step",
            match &alignment.multi_view {
                None => "off (--no-multi-view): each scan as ICP against the model put it".into(),
                Some(m) => m.describe(),
            },
        ),
        (
            "measured coverage",
            format!(
                "{:.2} % of inspectable faces have a point within {:.2} mm (plan predicts {:.2} %)",
                pct(alignment.faces_measured),
                options.tolerance * 1e3,
                pct(alignment.faces_predicted)
            ),
        ),
    ];
    let header = [
        "step",
        "points",
        "kept (silhouette)",
        "RMS before → after (µm)",
        "error FK → aligned (mm, °)",
        "predicted error ± (mm, °)",
    ];
    let rows: Vec<Vec<String>> = alignment
        .scans
        .iter()
        .map(|s| {
            vec![
                s.step.to_string(),
                s.points.to_string(),
                s.kept.to_string(),
                format!("{:.1} → {:.1}", s.rms_before * 1e6, s.rms_after * 1e6),
                match (s.error_fk, s.error_aligned) {
                    (Some(a), Some(b)) => format!(
                        "{:.3}, {:.3} → {:.4}, {:.4}",
                        a.translation_m * 1e3,
                        a.rotation_deg,
                        b.translation_m * 1e3,
                        b.rotation_deg
                    ),
                    _ => "(no true pose: a real sensor's scan)".into(),
                },
                format!(
                    "{:.4}, {:.4}",
                    s.predicted_error.translation_m * 1e3,
                    s.predicted_error.rotation_deg
                ),
            ]
        })
        .collect();
    alignment_html(&AlignmentReport {
        title,
        summary: &summary,
        scale,
        views: &views,
        scan_header: &header,
        scan_rows: &rows,
    })
}
