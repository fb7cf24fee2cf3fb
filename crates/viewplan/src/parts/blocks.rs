//! The two block parts: a parallelepiped on a 10 mm grid and an L-bracket with six holes.

use std::collections::{BTreeMap, BTreeSet};

use super::voxel_solid::VoxelSolid;
use crate::mesh::RawMesh;

/// A box `x × y × z` mm on z = 0, centred on the z axis, faces subdivided on a 10 mm grid.
pub fn parallelepiped(x: f64, y: f64, z: f64) -> RawMesh {
    let size = 10.0;
    let (nx, ny, nz) = (
        (x / size).round() as i32,
        (y / size).round() as i32,
        (z / size).round() as i32,
    );
    let mut cells = BTreeSet::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                cells.insert([i, j, k]);
            }
        }
    }
    let solid = VoxelSolid {
        size,
        segments: 2,
        circle: 16,
        cells,
        holes: BTreeMap::new(),
    };
    let mut mesh = solid.mesh();
    // Scale each axis to the exact size (for sizes that are not multiples of the grid) and
    // centre on the z axis.
    let s = [
        x / (nx as f64 * size),
        y / (ny as f64 * size),
        z / (nz as f64 * size),
    ];
    for v in &mut mesh.vertices {
        v[0] = v[0] * s[0] - 0.5 * x;
        v[1] = v[1] * s[1] - 0.5 * y;
        v[2] *= s[2];
    }
    mesh
}

/// A block 120 × 80 × 40 mm (on z = 0, centred on the z axis) with a square pocket 30 × 30 mm,
/// 10 mm deep, in its top (x from −10 to 20 mm, y from −10 to 20 mm): a stage that cannot
/// look straight down sees the pocket's floor only from oblique views that clear its rim, and
/// a camera looking along any outer face's normal never does — a part for the adaptive
/// candidates of the global method. Faces on a 10 mm grid.
pub fn pocket_block() -> RawMesh {
    let (nx, ny, nz) = (12, 8, 4);
    let mut cells = BTreeSet::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let pocket = (5..8).contains(&i) && (3..6).contains(&j) && k == 3;
                if !pocket {
                    cells.insert([i, j, k]);
                }
            }
        }
    }
    let solid = VoxelSolid {
        size: 10.0,
        segments: 2,
        circle: 16,
        cells,
        holes: BTreeMap::new(),
    };
    let mut mesh = solid.mesh();
    for v in &mut mesh.vertices {
        v[0] -= 60.0;
        v[1] -= 40.0;
    }
    mesh
}

/// An L-bracket of 8 mm plate: a base 80 × 40 mm with four Ø5.5 mm holes and an upright
/// 40 × 72 mm (above the base) with two Ø5.5 mm holes.
pub fn l_bracket() -> RawMesh {
    let mut cells = BTreeSet::new();
    for x in 0..10 {
        for y in 0..5 {
            cells.insert([x, y, 0]);
        }
    }
    for y in 0..5 {
        for z in 1..10 {
            cells.insert([0, y, z]);
        }
    }
    let r = 2.75;
    let mut holes = BTreeMap::new();
    for x in [4, 8] {
        for y in [1, 3] {
            holes.insert([x, y, 0], (2usize, r));
        }
    }
    for y in [1, 3] {
        holes.insert([0, y, 6], (0usize, r));
    }
    let solid = VoxelSolid {
        size: 8.0,
        segments: 2,
        circle: 16,
        cells,
        holes,
    };
    let mut mesh = solid.mesh();
    for v in &mut mesh.vertices {
        v[0] -= 40.0;
        v[1] -= 20.0;
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::assert_closed_oriented;
    use std::f64::consts::TAU;

    #[test]
    fn parallelepiped_volume_and_extent() {
        let m = parallelepiped(100.0, 60.0, 40.0);
        let vol = assert_closed_oriented("box", &m);
        assert!((vol - 240_000.0).abs() < 1e-6);
        let xmax = m.vertices.iter().map(|v| v[0]).fold(f64::MIN, f64::max);
        assert!((xmax - 50.0).abs() < 1e-9);
    }

    #[test]
    fn bracket_volume_accounts_for_holes() {
        let m = l_bracket();
        let vol = assert_closed_oriented("bracket", &m);
        // 10·5 + 5·9 cells of 8³ mm³, minus six 16-gon holes through 8 mm.
        let polygon_area = 0.5 * 16.0 * 2.75f64.powi(2) * (TAU / 16.0).sin();
        let expect = 95.0 * 512.0 - 6.0 * polygon_area * 8.0;
        assert!((vol - expect).abs() < 1e-6, "{vol} vs {expect}");
    }
}
