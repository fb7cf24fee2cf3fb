//! Mesh writers: binary and ASCII STL, binary and ASCII PLY. Used to export the built-in parts,
//! to write the coverage mesh of a plan, and by tests that read files back.

use super::RawMesh;

/// Binary STL bytes of a mesh.
pub fn to_binary_stl(m: &RawMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * m.triangles.len());
    let mut header = [0u8; 80];
    let tag = b"viewplan binary STL";
    header[..tag.len()].copy_from_slice(tag);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
    for t in &m.triangles {
        for c in m.face_normal(t).map(|x| x as f32) {
            out.extend_from_slice(&c.to_le_bytes());
        }
        for &i in t {
            for c in m.vertices[i as usize] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// ASCII STL text of a mesh.
pub fn to_ascii_stl(m: &RawMesh) -> String {
    use std::fmt::Write;
    let mut s = String::from("solid viewplan\n");
    for t in &m.triangles {
        let n = m.face_normal(t).map(|x| x as f32);
        let _ = writeln!(s, "facet normal {} {} {}\n outer loop", n[0], n[1], n[2]);
        for &i in t {
            let v = m.vertices[i as usize];
            let _ = writeln!(s, "  vertex {} {} {}", v[0], v[1], v[2]);
        }
        s.push_str(" endloop\nendfacet\n");
    }
    s.push_str("endsolid viewplan\n");
    s
}

/// ASCII PLY text of a mesh.
pub fn to_ascii_ply(m: &RawMesh) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.vertices.len(),
        m.triangles.len()
    );
    for v in &m.vertices {
        let _ = writeln!(s, "{} {} {}", v[0], v[1], v[2]);
    }
    for t in &m.triangles {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s
}

/// Binary (little-endian) PLY bytes of a mesh (vertices as f32).
pub fn to_binary_ply(m: &RawMesh) -> Vec<u8> {
    binary_ply(&m.vertices, None, &m.triangles, None)
}

/// Binary (little-endian) PLY: vertices as f32, optional per-vertex RGB colours (one per
/// vertex) and an optional header comment, then the triangles. The one binary PLY writer:
/// example exports and the coverage mesh both go through it.
pub fn binary_ply(
    vertices: &[[f64; 3]],
    colours: Option<&[[u8; 3]]>,
    triangles: &[[i64; 3]],
    comment: Option<&str>,
) -> Vec<u8> {
    let mut header = String::from("ply\nformat binary_little_endian 1.0\n");
    if let Some(c) = comment {
        header.push_str(&format!("comment {c}\n"));
    }
    header.push_str(&format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        vertices.len()
    ));
    if colours.is_some() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    header.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        triangles.len()
    ));
    let mut out = header.into_bytes();
    for (k, v) in vertices.iter().enumerate() {
        for c in v {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
        if let Some(cs) = colours {
            out.extend_from_slice(&cs[k]);
        }
    }
    for t in triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}
