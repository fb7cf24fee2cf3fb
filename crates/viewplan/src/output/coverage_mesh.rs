//! The part coloured by how many chosen poses see each face, as binary PLY (MeshLab,
//! CloudCompare) and glTF binary (any glTF viewer, with each pose's sensor frustum as lines).

use nalgebra::Point3;

use crate::geometry::Pose;
use crate::mesh::write::binary_ply;
use crate::sensor::Sensor;
use crate::surface::Surface;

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
    let vertices: Vec<[f64; 3]> = (0..m)
        .flat_map(|i| surface.triangle(i).map(|p| [p.x, p.y, p.z]))
        .collect();
    let vertex_colors: Vec<[u8; 3]> = colors.iter().take(m).flat_map(|c| [*c; 3]).collect();
    let triangles: Vec<[i64; 3]> = (0..m as i64).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    binary_ply(
        &vertices,
        Some(&vertex_colors),
        &triangles,
        Some("viewplan coverage: green = seen (darker = more poses), red = unseen, grey = fixture"),
    )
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::sphere_poses;
    use crate::mesh::{MeshOptions, Units};
    use crate::test_support::example_surface;

    #[test]
    fn ply_and_glb_are_well_formed() {
        let s = example_surface("parallelepiped");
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
                units: Units::M,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(back.face_count(), s.face_count());
        // Same corners, face by face (f32 precision).
        for i in 0..s.face_count() {
            for (a, b) in back.triangle(i).iter().zip(s.triangle(i)) {
                assert!((a - b).norm() < 1e-6);
            }
        }
        assert!(
            ply.windows(15).any(|w| w == b"property uchar "),
            "colours are in the file"
        );
        let poses = sphere_poses(s.bbox_center(), 0.5, 3);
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
}
