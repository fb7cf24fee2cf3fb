//! OBJ reader through `tobj`, with every face index checked against the vertices read so far.

use std::io::Cursor;

use super::{MeshProblem, RawMesh};

pub fn parse_obj(bytes: &[u8]) -> Result<RawMesh, MeshProblem> {
    let malformed = |d: String| MeshProblem::Malformed {
        format: "OBJ",
        detail: d,
    };
    let text = String::from_utf8_lossy(bytes);
    let mut raw = RawMesh::default();
    // tobj parses the vertex data (it knows OBJ's many forms); the face indices are checked
    // here against the vertex count, which tobj itself does not do for all inputs.
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let mut reader = std::io::BufReader::new(Cursor::new(bytes));
    obj_face_indices(&text)?;
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| malformed(e.to_string()))?;
    for m in &models {
        let base = raw.vertices.len() as i64;
        let pos = &m.mesh.positions;
        for v in pos.chunks_exact(3) {
            raw.vertices.push([v[0] as f64, v[1] as f64, v[2] as f64]);
        }
        for t in m.mesh.indices.chunks_exact(3) {
            raw.triangles
                .push([base + t[0] as i64, base + t[1] as i64, base + t[2] as i64]);
        }
    }
    Ok(raw)
}

/// Checks every `f`, `l` and `p` line of an OBJ file: each index must name an existing vertex,
/// texture coordinate or normal (OBJ indices are 1-based, negative ones count back from the last one
/// read so far). tobj does not check the latter two (an index near `usize::MAX` overflowed
/// inside it, found by fuzzing).
fn obj_face_indices(text: &str) -> Result<(), MeshProblem> {
    let mut vertices: i64 = 0;
    let mut texcoords: i64 = 0;
    let mut normals: i64 = 0;
    let mut face = 0usize;
    for (lineno, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let coords: Vec<&str> = it.collect();
                if coords.len() < 3 {
                    return Err(MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: a vertex needs three coordinates", lineno + 1),
                    });
                }
                for c in &coords[..3] {
                    let v: f64 = c.parse().map_err(|_| MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: `{c}` is not a number", lineno + 1),
                    })?;
                    if !v.is_finite() {
                        return Err(MeshProblem::NonFinite {
                            vertex: vertices as usize,
                        });
                    }
                }
                vertices += 1;
            }
            Some("vt") => texcoords += 1,
            Some("vn") => normals += 1,
            // Faces, and the line and point elements tobj reads with the same indices (a
            // line's texture index counting back past the first one overflowed inside tobj,
            // found by fuzzing).
            Some(kind @ ("f" | "l" | "p")) => {
                let items: Vec<&str> = it.collect();
                let (least, element) = match kind {
                    "f" => (3, "a face needs at least three vertices"),
                    "l" => (2, "a line element needs at least two vertices"),
                    _ => (1, "a point element needs at least one vertex"),
                };
                if items.len() < least {
                    return Err(MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: {element}", lineno + 1),
                    });
                }
                for item in items {
                    let mut parts = item.split('/');
                    let first = parts.next().unwrap_or("");
                    let idx: i64 = first.parse().map_err(|_| MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: `{item}` is not a vertex index", lineno + 1),
                    })?;
                    let names = |idx: i64, count: i64| {
                        let resolved = if idx < 0 { count + idx } else { idx - 1 };
                        idx != 0 && resolved >= 0 && resolved < count
                    };
                    if !names(idx, vertices) {
                        if kind != "f" {
                            return Err(MeshProblem::Malformed {
                                format: "OBJ",
                                detail: format!(
                                    "line {}: the element refers to vertex `{idx}`, but the file has {vertices} before it",
                                    lineno + 1
                                ),
                            });
                        }
                        return Err(MeshProblem::IndexOutOfRange {
                            face,
                            index: idx,
                            vertices: vertices as usize,
                        });
                    }
                    for (part, (what, count)) in
                        parts.zip([("texture coordinate", texcoords), ("normal", normals)])
                    {
                        if part.is_empty() {
                            continue;
                        }
                        let ok = part.parse::<i64>().is_ok_and(|i| names(i, count));
                        if !ok {
                            return Err(MeshProblem::Malformed {
                                format: "OBJ",
                                detail: format!(
                                    "line {}: {} refers to {what} `{part}`, but the file has {count} before it",
                                    lineno + 1,
                                    if kind == "f" { format!("face {face}") } else { "the element".to_string() }
                                ),
                            });
                        }
                    }
                }
                if kind == "f" {
                    face += 1;
                }
            }
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.5 0.5\n";

    #[test]
    fn line_and_point_elements_are_checked_like_faces() {
        // A line element whose texture index counts back past the first one (tobj overflowed
        // on it), one naming a missing vertex, and a point element with none.
        for (element, says) in [
            ("l 1/1 2/-2\n", "texture coordinate `-2`"),
            ("l 1 9\n", "vertex `9`"),
            ("p\n", "at least one vertex"),
        ] {
            let text = format!("{SQUARE}f 1/1 2/1 3/1\n{element}");
            let err = parse_obj(text.as_bytes()).unwrap_err().to_string();
            assert!(err.contains("line 7") && err.contains(says), "{element:?}: {err}");
        }
        // Valid ones are read, the face first (tobj adds a line element as a degenerate
        // triangle, which the surface's checks then meet).
        let text = format!("{SQUARE}f 1/1 2/1 3/1\nl 1/1 2/1\np 4\n");
        let raw = parse_obj(text.as_bytes()).unwrap();
        assert_eq!(raw.triangles[0], [0, 1, 2]);
    }
}
