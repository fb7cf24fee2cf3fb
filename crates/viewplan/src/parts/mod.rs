//! Built-in example parts, generated here (no data files): a parallelepiped, an involute spur
//! gear, a Hirth coupling ring and an L-bracket with holes. Each is a closed, consistently
//! oriented triangle mesh in millimetres with +z up, standing on z = 0.

mod blob;
mod blocks;
mod builder;
mod gear;
mod hirth;
mod voxel_solid;

pub use blob::dense_blob;
pub use blocks::{l_bracket, parallelepiped, pocket_block};
pub use gear::{gear_outline, spur_gear, GearParams};
pub use hirth::{hirth_ring, HirthParams};

use crate::mesh::RawMesh;

/// Names accepted by `--example`.
pub const EXAMPLES: &[&str] = &["parallelepiped", "gear", "hirth", "bracket"];

/// The named example part, in millimetres.
pub fn example(name: &str) -> Option<RawMesh> {
    Some(match name {
        "parallelepiped" => parallelepiped(100.0, 60.0, 40.0),
        "gear" => spur_gear(&GearParams::default()),
        "hirth" => hirth_ring(&HirthParams::default()),
        "bracket" => l_bracket(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::assert_closed_oriented;

    #[test]
    fn every_example_is_watertight_and_outward() {
        for name in EXAMPLES {
            let m = example(name).unwrap();
            assert_closed_oriented(name, &m);
            let zmin = m.vertices.iter().map(|v| v[2]).fold(f64::INFINITY, f64::min);
            assert!(zmin.abs() < 1e-9, "{name} stands on z = 0");
        }
        assert!(example("teapot").is_none());
        assert_closed_oriented("pocket block", &pocket_block());
    }
}
