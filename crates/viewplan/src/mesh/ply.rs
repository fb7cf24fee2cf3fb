//! PLY reader (ASCII and binary) through `ply-rs-bw`: `vertex` x, y, z of any numeric type,
//! `face` index lists of any length (fanned into triangles).

use std::io::Cursor;

use super::{MeshProblem, RawMesh};

pub fn parse_ply(bytes: &[u8]) -> Result<RawMesh, MeshProblem> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let malformed = |d: String| MeshProblem::Malformed {
        format: "PLY",
        detail: d,
    };
    let parser = Parser::<DefaultElement>::new();
    let mut cursor = Cursor::new(bytes);
    let ply = parser
        .read_ply(&mut cursor)
        .map_err(|e| malformed(e.to_string()))?;
    let scalar = |p: &Property| -> Option<f64> {
        Some(match *p {
            Property::Char(v) => v as f64,
            Property::UChar(v) => v as f64,
            Property::Short(v) => v as f64,
            Property::UShort(v) => v as f64,
            Property::Int(v) => v as f64,
            Property::UInt(v) => v as f64,
            Property::Float(v) => v as f64,
            Property::Double(v) => v,
            _ => return None,
        })
    };
    let list = |p: &Property| -> Option<Vec<i64>> {
        Some(match p {
            Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
            _ => return None,
        })
    };
    let mut raw = RawMesh::default();
    let verts = ply
        .payload
        .get("vertex")
        .ok_or_else(|| malformed("no `vertex` element".into()))?;
    for (i, v) in verts.iter().enumerate() {
        let mut xyz = [0.0; 3];
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            xyz[k] = v
                .get(*name)
                .and_then(scalar)
                .ok_or_else(|| malformed(format!("vertex {i} has no numeric `{name}`")))?;
        }
        raw.vertices.push(xyz);
    }
    if let Some(faces) = ply.payload.get("face") {
        for (i, f) in faces.iter().enumerate() {
            let idx = f
                .get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(list)
                .ok_or_else(|| malformed(format!("face {i} has no `vertex_indices` list")))?;
            if idx.len() < 3 {
                return Err(malformed(format!("face {i} has fewer than three vertices")));
            }
            for k in 1..idx.len() - 1 {
                raw.triangles.push([idx[0], idx[k], idx[k + 1]]);
            }
        }
    }
    Ok(raw)
}
