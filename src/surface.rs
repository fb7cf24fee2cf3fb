//! The part's surface: mesh input, the object frame `O` and the surface elements
//! (DESIGN.md §2–3).
//!
//! A mesh file carries no units: the user states them (`mm` by default, as CAD exports), and
//! which axis of the file points up. The object frame is the file's coordinates converted to
//! metres, turned so the file's up axis becomes +z (shortest rotation), then scaled. No
//! re-centring is done: where the part sits on the fixture is the cell's mount transform.
//!
//! Surface elements are the mesh triangles: centroid `p_i`, unit normal `n_i` (from the
//! winding) and area `a_i`. Degenerate triangles are dropped and counted. The inspectable set
//! `S` excludes the faces that lie on the fixture (normal within 5° of −z and centroid within
//! 0.5 mm of the lowest z).

use std::fmt;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use nalgebra::{Point3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::parts;

/// What one unit of a mesh file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres (the default, as CAD tools export STL/OBJ/PLY).
    #[default]
    Mm,
    /// Metres.
    M,
    /// Inches.
    In,
}

impl Units {
    /// Metres per file unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::M => 1.0,
            Units::In => 0.0254,
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "mm" => Ok(Units::Mm),
            "m" => Ok(Units::M),
            "in" => Ok(Units::In),
            _ => Err(format!("unknown unit `{s}`: use mm, m or in")),
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Units::Mm => "mm",
            Units::M => "m",
            Units::In => "in",
        })
    }
}

/// The file's axis that points up when the part stands on the fixture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UpAxis {
    PosX,
    NegX,
    PosY,
    NegY,
    #[default]
    PosZ,
    NegZ,
}

impl UpAxis {
    /// The shortest rotation that takes this axis to +z (DESIGN.md §2).
    pub fn rotation(self) -> Rotation3<f64> {
        use std::f64::consts::FRAC_PI_2;
        match self {
            UpAxis::PosZ => Rotation3::identity(),
            UpAxis::PosY => Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
            UpAxis::NegY => Rotation3::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2),
            UpAxis::PosX => Rotation3::from_axis_angle(&Vector3::y_axis(), -FRAC_PI_2),
            UpAxis::NegX => Rotation3::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
            UpAxis::NegZ => Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        }
    }
}

impl std::str::FromStr for UpAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "+x" | "x" => Ok(UpAxis::PosX),
            "-x" => Ok(UpAxis::NegX),
            "+y" | "y" => Ok(UpAxis::PosY),
            "-y" => Ok(UpAxis::NegY),
            "+z" | "z" => Ok(UpAxis::PosZ),
            "-z" => Ok(UpAxis::NegZ),
            _ => Err(format!("unknown up axis `{s}`: use +x, -x, +y, -y, +z or -z")),
        }
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UpAxis::PosX => "+x",
            UpAxis::NegX => "-x",
            UpAxis::PosY => "+y",
            UpAxis::NegY => "-y",
            UpAxis::PosZ => "+z",
            UpAxis::NegZ => "-z",
        })
    }
}

impl Serialize for UpAxis {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for UpAxis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// How to read a mesh file into the object frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshOptions {
    pub units: Units,
    pub up: UpAxis,
    /// Applied after the unit conversion.
    pub scale: f64,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            units: Units::Mm,
            up: UpAxis::PosZ,
            scale: 1.0,
        }
    }
}

/// Where a surface came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MeshInput {
    /// A mesh file (STL, OBJ or PLY).
    File(PathBuf),
    /// One of the built-in example parts (see [`crate::parts`]).
    Example(String),
}

impl fmt::Display for MeshInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshInput::File(p) => write!(f, "{}", p.display()),
            MeshInput::Example(n) => write!(f, "example:{n}"),
        }
    }
}

/// A mesh that could not be read, with the file it came from.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct MeshError {
    /// The mesh file (or `example:NAME`).
    pub path: String,
    pub problem: MeshProblem,
}

/// What is wrong with a mesh.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshProblem {
    #[error("cannot read the file ({0}); check the path and its permissions")]
    Unreadable(String),
    #[error("unknown mesh format `{0}`: viewplan reads .stl, .obj and .ply")]
    UnknownFormat(String),
    #[error(
        "truncated binary STL: the header announces {announced} triangles ({expected} bytes) but the file has {actual} bytes; re-export the mesh"
    )]
    TruncatedStl {
        announced: u64,
        expected: u64,
        actual: u64,
    },
    #[error("malformed {format} file: {detail}")]
    Malformed { format: &'static str, detail: String },
    #[error("face {face} refers to vertex {index}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange {
        face: usize,
        index: i64,
        vertices: usize,
    },
    #[error("vertex {vertex} has a NaN or infinite coordinate; repair the mesh before planning")]
    NonFinite { vertex: usize },
    #[error("the mesh has no faces")]
    Empty,
    #[error("all {0} faces are degenerate (zero area)")]
    AllDegenerate(usize),
    #[error("scale must be a positive finite number, got {0}")]
    BadScale(f64),
    #[error("unknown example `{0}`: built-in examples are {1}")]
    UnknownExample(String, String),
}

/// Where a surface came from and how it was read: enough to reproduce it.
#[derive(Clone, Debug, Serialize)]
pub struct MeshSource {
    /// File path, or `example:NAME` for a built-in part.
    pub path: String,
    pub units: Units,
    pub up: UpAxis,
    pub scale: f64,
    /// SHA-256 of the file's bytes (of the generated binary STL for built-in parts).
    pub sha256: String,
}

/// The part's surface elements in the object frame `O` (metres).
#[derive(Clone, Debug)]
pub struct Surface {
    pub source: MeshSource,
    pub vertices: Vec<Point3<f64>>,
    /// Non-degenerate triangles, wound counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    pub centroids: Vec<Point3<f64>>,
    pub normals: Vec<Vector3<f64>>,
    pub areas: Vec<f64>,
    /// Membership in the inspectable set `S` (DESIGN.md §3), per face.
    pub inspectable: Vec<bool>,
    /// Faces of the file dropped because they have (near) zero area.
    pub degenerate_dropped: usize,
    pub bbox_min: Point3<f64>,
    pub bbox_max: Point3<f64>,
}

/// Triangles straight from a parser, in file units, not yet checked.
#[derive(Clone, Debug, Default)]
pub struct RawMesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[i64; 3]>,
}

/// Fixture faces: normal within this angle of −z ...
const FIXTURE_NORMAL_DEG: f64 = 5.0;
/// ... and centroid within this height of the lowest point.
const FIXTURE_HEIGHT_M: f64 = 0.5e-3;

impl Surface {
    /// Reads a mesh file or builds a built-in example.
    pub fn load(input: &MeshInput, options: &MeshOptions) -> Result<Surface, MeshError> {
        match input {
            MeshInput::File(path) => Surface::load_file(path, options),
            MeshInput::Example(name) => {
                let err = |problem| MeshError {
                    path: format!("example:{name}"),
                    problem,
                };
                let raw = parts::example(name).ok_or_else(|| {
                    err(MeshProblem::UnknownExample(
                        name.clone(),
                        parts::EXAMPLES.join(", "),
                    ))
                })?;
                // Built-in parts are generated in millimetres, +z up.
                let opts = MeshOptions {
                    units: Units::Mm,
                    up: UpAxis::PosZ,
                    scale: options.scale,
                };
                let digest = hex_digest(&parts::to_binary_stl(&raw));
                Surface::from_raw(raw, &opts, format!("example:{name}"), digest)
            }
        }
    }

    /// Reads an STL (ASCII or binary), OBJ or PLY (ASCII or binary) file.
    pub fn load_file(path: &Path, options: &MeshOptions) -> Result<Surface, MeshError> {
        let name = path.display().to_string();
        let err = |problem| MeshError {
            path: name.clone(),
            problem,
        };
        let bytes = std::fs::read(path).map_err(|e| err(MeshProblem::Unreadable(e.to_string())))?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        let raw = match ext.as_str() {
            "stl" => parse_stl(&bytes),
            "obj" => parse_obj(&bytes),
            "ply" => parse_ply(&bytes),
            other => Err(MeshProblem::UnknownFormat(other.to_string())),
        }
        .map_err(err)?;
        Surface::from_raw(raw, options, name.clone(), hex_digest(&bytes))
    }

    /// Checks a parsed mesh and builds the surface elements in the object frame.
    pub fn from_raw(
        raw: RawMesh,
        options: &MeshOptions,
        path: String,
        sha256: String,
    ) -> Result<Surface, MeshError> {
        let err = |problem| MeshError {
            path: path.clone(),
            problem,
        };
        if !(options.scale.is_finite() && options.scale > 0.0) {
            return Err(err(MeshProblem::BadScale(options.scale)));
        }
        if raw.triangles.is_empty() {
            return Err(err(MeshProblem::Empty));
        }
        let nv = raw.vertices.len();
        for (face, t) in raw.triangles.iter().enumerate() {
            for &index in t {
                if index < 0 || index as usize >= nv {
                    return Err(err(MeshProblem::IndexOutOfRange {
                        face,
                        index,
                        vertices: nv,
                    }));
                }
            }
        }
        if let Some(vertex) = raw.vertices.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(err(MeshProblem::NonFinite { vertex }));
        }
        let rot = options.up.rotation();
        let k = options.units.metres() * options.scale;
        let vertices: Vec<Point3<f64>> = raw
            .vertices
            .iter()
            .map(|v| Point3::from(rot * Vector3::new(v[0], v[1], v[2]) * k))
            .collect();

        let mut bbox_min = Point3::from([f64::INFINITY; 3]);
        let mut bbox_max = Point3::from([f64::NEG_INFINITY; 3]);
        for t in &raw.triangles {
            for &i in t {
                let p = vertices[i as usize];
                bbox_min = bbox_min.inf(&p);
                bbox_max = bbox_max.sup(&p);
            }
        }
        let diag = (bbox_max - bbox_min).norm();
        // Relative threshold: a triangle whose area is below 1e-12 of the squared bounding-box
        // diagonal carries no surface and has no reliable normal.
        let min_double_area = 2e-12 * diag * diag;

        let mut triangles = Vec::with_capacity(raw.triangles.len());
        let mut centroids = Vec::with_capacity(raw.triangles.len());
        let mut normals = Vec::with_capacity(raw.triangles.len());
        let mut areas = Vec::with_capacity(raw.triangles.len());
        let mut degenerate = 0;
        for t in &raw.triangles {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let cross = (b - a).cross(&(c - a));
            let double_area = cross.norm();
            if double_area.is_nan()
                || double_area <= min_double_area
                || t[0] == t[1]
                || t[1] == t[2]
                || t[0] == t[2]
            {
                degenerate += 1;
                continue;
            }
            triangles.push(t.map(|i| i as u32));
            centroids.push(Point3::from((a.coords + b.coords + c.coords) / 3.0));
            normals.push(cross / double_area);
            areas.push(0.5 * double_area);
        }
        if triangles.is_empty() {
            return Err(err(MeshProblem::AllDegenerate(raw.triangles.len())));
        }
        let cos_fixture = FIXTURE_NORMAL_DEG.to_radians().cos();
        let inspectable = centroids
            .iter()
            .zip(&normals)
            .map(|(p, n)| !(-n.z >= cos_fixture && p.z - bbox_min.z <= FIXTURE_HEIGHT_M))
            .collect();
        Ok(Surface {
            source: MeshSource {
                path,
                units: options.units,
                up: options.up,
                scale: options.scale,
                sha256,
            },
            vertices,
            triangles,
            centroids,
            normals,
            areas,
            inspectable,
            degenerate_dropped: degenerate,
            bbox_min,
            bbox_max,
        })
    }

    /// Number of (non-degenerate) faces `M`.
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// Number of inspectable faces `|S|`.
    pub fn inspectable_count(&self) -> usize {
        self.inspectable.iter().filter(|&&b| b).count()
    }

    /// Area of the inspectable faces, m².
    pub fn inspectable_area(&self) -> f64 {
        self.areas
            .iter()
            .zip(&self.inspectable)
            .filter(|(_, &s)| s)
            .map(|(a, _)| a)
            .sum()
    }

    /// Length of the bounding-box diagonal, m.
    pub fn diagonal(&self) -> f64 {
        (self.bbox_max - self.bbox_min).norm()
    }

    /// Centre of the bounding box, object frame.
    pub fn bbox_center(&self) -> Point3<f64> {
        nalgebra::center(&self.bbox_min, &self.bbox_max)
    }

    /// The three corners of face `i`.
    pub fn triangle(&self, i: usize) -> [Point3<f64>; 3] {
        self.triangles[i].map(|v| self.vertices[v as usize])
    }
}

/// Lowercase hex SHA-256 of some bytes.
pub fn hex_digest(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

fn looks_like_ascii_stl(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(512)];
    let trimmed = head
        .iter()
        .skip_while(|b| b.is_ascii_whitespace())
        .copied()
        .collect::<Vec<_>>();
    trimmed.starts_with(b"solid")
        && std::str::from_utf8(head).is_ok_and(|s| s.contains("facet") || s.contains("endsolid"))
}

fn parse_stl(bytes: &[u8]) -> Result<RawMesh, MeshProblem> {
    let malformed = |d: String| MeshProblem::Malformed {
        format: "STL",
        detail: d,
    };
    if !looks_like_ascii_stl(bytes) {
        // Binary STL: an 80-byte header, a triangle count, then 50 bytes per triangle. The
        // size check catches truncated files before the parser reads past the end.
        if bytes.len() < 84 {
            return Err(MeshProblem::TruncatedStl {
                announced: 0,
                expected: 84,
                actual: bytes.len() as u64,
            });
        }
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        let expected = 84 + 50 * n;
        if (bytes.len() as u64) < expected {
            return Err(MeshProblem::TruncatedStl {
                announced: n,
                expected,
                actual: bytes.len() as u64,
            });
        }
    }
    let mut cursor = Cursor::new(bytes);
    let mesh = stl_io::read_stl(&mut cursor).map_err(|e| malformed(e.to_string()))?;
    Ok(RawMesh {
        vertices: mesh
            .vertices
            .iter()
            .map(|v| [v[0] as f64, v[1] as f64, v[2] as f64])
            .collect(),
        triangles: mesh.faces.iter().map(|f| f.vertices.map(|i| i as i64)).collect(),
    })
}

fn parse_obj(bytes: &[u8]) -> Result<RawMesh, MeshProblem> {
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

/// Checks every `f` line of an OBJ file: each index must name an existing vertex (OBJ indices
/// are 1-based, negative ones count back from the last vertex read so far).
fn obj_face_indices(text: &str) -> Result<(), MeshProblem> {
    let mut vertices: i64 = 0;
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
            Some("f") => {
                let items: Vec<&str> = it.collect();
                if items.len() < 3 {
                    return Err(MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: a face needs at least three vertices", lineno + 1),
                    });
                }
                for item in items {
                    let first = item.split('/').next().unwrap_or("");
                    let idx: i64 = first.parse().map_err(|_| MeshProblem::Malformed {
                        format: "OBJ",
                        detail: format!("line {}: `{item}` is not a vertex index", lineno + 1),
                    })?;
                    let resolved = if idx < 0 { vertices + idx } else { idx - 1 };
                    if idx == 0 || resolved < 0 || resolved >= vertices {
                        return Err(MeshProblem::IndexOutOfRange {
                            face,
                            index: idx,
                            vertices: vertices as usize,
                        });
                    }
                }
                face += 1;
            }
            _ => {}
        }
    }
    Ok(())
}

fn parse_ply(bytes: &[u8]) -> Result<RawMesh, MeshProblem> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    const TETRA_OBJ: &str = "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    #[test]
    fn reads_obj_in_mm_and_builds_elements() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "t.obj", TETRA_OBJ.as_bytes());
        let s = Surface::load_file(&p, &MeshOptions::default()).unwrap();
        assert_eq!(s.face_count(), 4);
        // The bottom face (z = 0, normal −z) lies on the fixture: not inspectable.
        let bottom = s.normals.iter().position(|n| (n.z + 1.0).abs() < 1e-12).unwrap();
        assert!(!s.inspectable[bottom]);
        assert_eq!(s.inspectable_count(), 3);
        assert!((s.areas[bottom] - 0.5 * 0.01 * 0.01).abs() < 1e-15);
        assert!((s.bbox_max.x - 0.01).abs() < 1e-12);
        assert_eq!(s.source.sha256.len(), 64);
    }

    #[test]
    fn up_axis_and_units() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "t.obj", TETRA_OBJ.as_bytes());
        let s = Surface::load_file(
            &p,
            &MeshOptions {
                units: Units::In,
                up: UpAxis::PosY,
                scale: 2.0,
            },
        )
        .unwrap();
        // File (0, 10, 0) in inches, y up, scale 2 → (0, 0, 0.508) m.
        assert!(s
            .vertices
            .iter()
            .any(|v| (v - Point3::new(0.0, 0.0, 0.508)).norm() < 1e-12));
        for (axis, file_up) in [
            (UpAxis::PosX, Vector3::x()),
            (UpAxis::NegX, -Vector3::x()),
            (UpAxis::PosY, Vector3::y()),
            (UpAxis::NegY, -Vector3::y()),
            (UpAxis::PosZ, Vector3::z()),
            (UpAxis::NegZ, -Vector3::z()),
        ] {
            assert!(
                (axis.rotation() * file_up - Vector3::z()).norm() < 1e-12,
                "{axis}"
            );
        }
    }

    #[test]
    fn reads_ascii_and_binary_stl_and_ply() {
        let dir = tempfile::tempdir().unwrap();
        let raw = parts::example("parallelepiped").unwrap();
        let bin = write(dir.path(), "p.stl", &parts::to_binary_stl(&raw));
        let s_bin = Surface::load_file(&bin, &MeshOptions::default()).unwrap();
        assert_eq!(s_bin.face_count(), raw.triangles.len());
        let ascii = write(dir.path(), "p2.stl", parts::to_ascii_stl(&raw).as_bytes());
        let s_ascii = Surface::load_file(&ascii, &MeshOptions::default()).unwrap();
        assert_eq!(s_ascii.face_count(), raw.triangles.len());
        let ply = write(dir.path(), "p.ply", parts::to_ascii_ply(&raw).as_bytes());
        let s_ply = Surface::load_file(&ply, &MeshOptions::default()).unwrap();
        assert_eq!(s_ply.face_count(), raw.triangles.len());
        let ply_bin = write(dir.path(), "pb.ply", &parts::to_binary_ply(&raw));
        let s_plyb = Surface::load_file(&ply_bin, &MeshOptions::default()).unwrap();
        assert_eq!(s_plyb.face_count(), raw.triangles.len());
        let total = |s: &Surface| s.areas.iter().sum::<f64>();
        // 100 × 60 × 40 mm box: 2·(6000 + 4000 + 2400) mm² = 0.0248 m².
        for s in [&s_bin, &s_ascii, &s_ply, &s_plyb] {
            assert!((total(s) - 0.0248).abs() < 1e-9, "{}", total(s));
        }
    }

    fn problem(name: &str, bytes: &[u8]) -> MeshProblem {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), name, bytes);
        let e = Surface::load_file(&p, &MeshOptions::default()).unwrap_err();
        assert!(e.to_string().contains(name), "error names the file: {e}");
        e.problem
    }

    #[test]
    fn truncated_binary_stl() {
        let raw = parts::example("parallelepiped").unwrap();
        let mut bytes = parts::to_binary_stl(&raw);
        bytes.truncate(bytes.len() - 30);
        assert!(matches!(
            problem("t.stl", &bytes),
            MeshProblem::TruncatedStl { .. }
        ));
        assert!(matches!(
            problem("t.stl", &bytes[..40]),
            MeshProblem::TruncatedStl { .. }
        ));
    }

    #[test]
    fn index_out_of_range() {
        let p = problem("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
        assert_eq!(
            p,
            MeshProblem::IndexOutOfRange {
                face: 0,
                index: 7,
                vertices: 3
            }
        );
        let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n";
        assert!(matches!(
            problem("t.ply", ply.as_bytes()),
            MeshProblem::IndexOutOfRange {
                face: 0,
                index: 5,
                ..
            }
        ));
    }

    #[test]
    fn non_finite_coordinates() {
        assert!(matches!(
            problem("t.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
            MeshProblem::NonFinite { vertex: 1 }
        ));
        // Binary PLY carries IEEE values, so a NaN gets through the parser and must be caught.
        let raw = RawMesh {
            vertices: vec![[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        assert!(matches!(
            problem("t.ply", &parts::to_binary_ply(&raw)),
            MeshProblem::NonFinite { vertex: 1 }
        ));
        // ASCII PLY's grammar has no `inf`: a malformed-file error naming the line.
        let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n";
        match problem("t.ply", ply.as_bytes()) {
            MeshProblem::Malformed { detail, .. } => assert!(detail.contains("Line 11"), "{detail}"),
            other => panic!("unexpected {other:?}"),
        }
        // Binary STL with an infinite coordinate.
        let raw = RawMesh {
            vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]],
            triangles: vec![[0, 1, 2]],
        };
        assert!(matches!(
            problem("t.stl", &parts::to_binary_stl(&raw)),
            MeshProblem::NonFinite { .. }
        ));
    }

    #[test]
    fn empty_and_degenerate_and_unreadable() {
        assert_eq!(problem("t.obj", b"v 0 0 0\n"), MeshProblem::Empty);
        assert_eq!(
            problem("t.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
            MeshProblem::AllDegenerate(1)
        );
        assert!(matches!(
            problem("t.xyz", b"hello"),
            MeshProblem::UnknownFormat(_)
        ));
        assert!(matches!(
            problem("t.ply", b"ply\nformat nonsense\n"),
            MeshProblem::Malformed { .. }
        ));
        let e = Surface::load_file(Path::new("/nonexistent/part.stl"), &MeshOptions::default()).unwrap_err();
        assert!(matches!(e.problem, MeshProblem::Unreadable(_)));
        assert!(e.to_string().contains("/nonexistent/part.stl"));
    }

    #[test]
    fn degenerate_faces_are_dropped_and_counted() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "t.obj",
            format!("{TETRA_OBJ}v 5 5 5\nf 1 1 2\nf 2 2 5\n").as_bytes(),
        );
        let s = Surface::load_file(&p, &MeshOptions::default()).unwrap();
        assert_eq!(s.face_count(), 4);
        assert_eq!(s.degenerate_dropped, 2);
    }

    #[test]
    fn shared_meshes_load_when_present() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes/classic/stanford_bunny.obj");
        if !p.exists() {
            eprintln!("skipped: {} is absent", p.display());
            return;
        }
        let s = Surface::load_file(
            &p,
            &MeshOptions {
                units: Units::M,
                up: UpAxis::PosY,
                scale: 1.0,
            },
        )
        .unwrap();
        assert!(s.face_count() > 60_000);
        let ext = s.bbox_max - s.bbox_min;
        assert!(ext.x > 0.1 && ext.x < 0.2, "bunny is ~0.155 m wide: {ext:?}");
    }
}
