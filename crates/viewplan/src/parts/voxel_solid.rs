//! Solids built from equal cubic voxels, some with a round through-hole: the parallelepiped
//! and the L-bracket. Shared edge sampling keeps the boundary closed.

use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::{PI, TAU};

use super::builder::Builder;
use crate::mesh::RawMesh;

/// A solid made of equal cubic voxels (cells of a grid), some with a round through-hole along one axis. Every
/// cell face is sampled the same way along its edges (`m` segments), so faces of
/// neighbouring cells always share their edge vertices and the boundary is closed.
pub(crate) struct VoxelSolid {
    pub(crate) size: f64,
    pub(crate) segments: usize,
    pub(crate) circle: usize,
    pub(crate) cells: BTreeSet<[i32; 3]>,
    pub(crate) holes: BTreeMap<[i32; 3], (usize, f64)>,
}

impl VoxelSolid {
    pub(crate) fn mesh(&self) -> RawMesh {
        let mut b = Builder::new();
        let m = self.segments as i64;
        let step = self.size / m as f64;
        for &c in &self.cells {
            for axis in 0..3 {
                for sign in [-1i32, 1] {
                    let mut nb = c;
                    nb[axis] += sign;
                    if self.cells.contains(&nb) {
                        continue;
                    }
                    let hole = self.holes.get(&c).filter(|(a, _)| *a == axis).map(|h| h.1);
                    self.face(&mut b, c, axis, sign, hole, m, step);
                }
            }
            if let Some(&(axis, r)) = self.holes.get(&c) {
                let lo = self.circle_loop(&mut b, c, axis, -1, r);
                let hi = self.circle_loop(&mut b, c, axis, 1, r);
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let n = self.circle;
                let lo_ids: Vec<u32> = lo.iter().map(|p| p.0).collect();
                let hi_ids: Vec<u32> = hi.iter().map(|p| p.0).collect();
                b.strip(&lo_ids, &hi_ids, |k| {
                    let t = lo[k].1 + PI / n as f64;
                    let mut o = [0.0; 3];
                    o[u] = -t.cos();
                    o[v] = -t.sin();
                    o
                });
            }
        }
        b.finish()
    }

    fn face_center(&self, c: [i32; 3], axis: usize, sign: i32) -> [f64; 3] {
        let mut f = [0.0; 3];
        for k in 0..3 {
            f[k] = (c[k] as f64 + 0.5) * self.size;
        }
        f[axis] += sign as f64 * 0.5 * self.size;
        f
    }

    fn circle_loop(&self, b: &mut Builder, c: [i32; 3], axis: usize, sign: i32, r: f64) -> Vec<(u32, f64)> {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let f = self.face_center(c, axis, sign);
        (0..self.circle)
            .map(|j| {
                let t = -0.75 * PI + TAU * j as f64 / self.circle as f64;
                let mut p = f;
                p[u] += r * t.cos();
                p[v] += r * t.sin();
                (b.vertex(p), t)
            })
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn face(
        &self,
        b: &mut Builder,
        c: [i32; 3],
        axis: usize,
        sign: i32,
        hole: Option<f64>,
        m: i64,
        step: f64,
    ) {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let f = self.face_center(c, axis, sign);
        let mut normal = [0.0; 3];
        normal[axis] = sign as f64;
        // Boundary counter-clockwise in (u, v), from the (−,−) corner, in grid steps.
        let mut grid: Vec<(i64, i64)> = Vec::new();
        for k in 0..m {
            grid.push((k, 0));
        }
        for k in 0..m {
            grid.push((m, k));
        }
        for k in 0..m {
            grid.push((m - k, m));
        }
        for k in 0..m {
            grid.push((0, m - k));
        }
        let h = 0.5 * self.size;
        let mut prev = -PI;
        let boundary: Vec<(u32, f64)> = grid
            .iter()
            .map(|&(gu, gv)| {
                let du = gu as f64 * step - h;
                let dv = gv as f64 * step - h;
                let mut p = f;
                p[u] += du;
                p[v] += dv;
                let mut t = dv.atan2(du);
                while t < prev - 1e-12 {
                    t += TAU;
                }
                prev = t;
                (b.vertex(p), t)
            })
            .collect();
        match hole {
            None => {
                let centre = b.vertex(f);
                let n = boundary.len();
                for k in 0..n {
                    b.triangle(centre, boundary[k].0, boundary[(k + 1) % n].0, normal);
                }
            }
            Some(r) => {
                let circle = self.circle_loop(b, c, axis, sign, r);
                b.zipper(&boundary, &circle, normal);
            }
        }
    }
}
