//! CAD input: a STEP file (ISO 10303-21; AP203, AP214, AP242) read as a boundary
//! representation and tessellated into triangles that remember the CAD face they came from,
//! so that coverage can be stated per CAD face ("face #12, cylindrical, 97 % covered").
//!
//! The reader is truck-stepio (over the ruststep parser) and the tessellation truck-meshalgo's
//! robust triangulation, both pure Rust. What this module adds:
//! - `exchange_file`: the file split into its statements, each parsed on its own, so that
//!   one entity the parser cannot read (AP242's PMI presentation, e.g. an empty list in a
//!   `COMPLEX_TRIANGULATED_SURFACE_SET`) costs that entity, named in a warning, not the file;
//! - `length_unit`: the file's own length unit, so the part needs no `--units`;
//! - `tessellation`: every shell tessellated as a whole (shared edges, no cracks), each
//!   triangle tagged with its CAD face, faces that fail named in a warning.

mod cad_faces;
mod exchange_file;
mod length_unit;
mod tessellation;

pub use cad_faces::{CadFace, CadFaces};
pub use length_unit::LengthUnit;

use crate::mesh::{MeshProblem, RawMesh};

/// A CAD part tessellated: triangles in millimetres, the CAD face of each, and what the
/// reader noticed (in `mesh.warnings`).
#[derive(Clone, Debug)]
pub struct CadPart {
    /// Vertices in millimetres (converted from the file's unit), triangles wound
    /// counter-clockwise seen from outside the solid.
    pub mesh: RawMesh,
    pub faces: CadFaces,
    /// The file's length unit.
    pub unit: LengthUnit,
}

/// The finest tolerance handed to truck, in the file's unit: ten times its geometric
/// resolution (`truck_base::tolerance::TOLERANCE`, 1e-6), below which it asserts.
const MIN_TOLERANCE_IN_FILE_UNITS: f64 = 1e-5;

/// Reads and tessellates a STEP file's text. `tolerance` is the chordal tolerance in metres:
/// no point of a tessellated face lies farther than about this from the CAD surface.
pub fn read_step(text: &str, tolerance: f64) -> Result<CadPart, MeshProblem> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(MeshProblem::BadTolerance(tolerance));
    }
    let file = exchange_file::ExchangeFile::parse(text)?;
    let mut warnings = file.warnings();
    let (unit, note) = length_unit::of_file(&file);
    warnings.extend(note);
    // truck works in the file's unit; the tolerance follows it, and truck asserts it is well
    // above its own geometric resolution.
    let tolerance_in_file = tolerance / unit.metres();
    if tolerance_in_file < MIN_TOLERANCE_IN_FILE_UNITS {
        return Err(MeshProblem::ToleranceBelowReader {
            tolerance,
            unit: unit.name(),
            minimum: MIN_TOLERANCE_IN_FILE_UNITS * unit.metres(),
        });
    }
    // truck asserts on geometry it cannot handle rather than returning an error; a file is
    // input, so such a file becomes an error here instead of ending the program.
    let t = std::panic::catch_unwind(|| tessellation::tessellate(&file, tolerance_in_file)).map_err(
        |panic| {
            let text = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "an internal assertion".into());
            MeshProblem::ReaderFailed(text)
        },
    )??;
    warnings.extend(t.warnings);
    let mm = unit.metres() * 1e3;
    Ok(CadPart {
        mesh: RawMesh {
            vertices: t.vertices.iter().map(|v| v.map(|c| c * mm)).collect(),
            triangles: t.triangles,
            warnings,
        },
        faces: t.faces,
        unit,
    })
}

/// Whether a file name's extension is STEP's.
pub fn is_step_extension(extension: &str) -> bool {
    matches!(extension.to_ascii_lowercase().as_str(), "stp" | "step" | "p21")
}
