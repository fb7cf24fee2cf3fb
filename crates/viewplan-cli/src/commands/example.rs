//! `viewplan example`: writes a built-in part as a mesh file.

use std::path::Path;

use anyhow::{bail, Context, Result};
use viewplan::mesh::write::{to_binary_ply, to_binary_stl};
use viewplan::output::write_atomic;
use viewplan::parts::{example, EXAMPLES};

pub fn run(name: &str, out: &Path) -> Result<()> {
    let raw = example(name).with_context(|| {
        format!(
            "unknown example `{name}`: built-in examples are {}",
            EXAMPLES.join(", ")
        )
    })?;
    let bytes = match out.extension().and_then(|e| e.to_str()) {
        Some("stl") => to_binary_stl(&raw),
        Some("ply") => to_binary_ply(&raw),
        _ => bail!("{}: use a .stl or .ply file name", out.display()),
    };
    write_atomic(out, &bytes)?;
    println!(
        "wrote {} ({} triangles, millimetres, +z up)",
        out.display(),
        raw.triangles.len()
    );
    Ok(())
}
