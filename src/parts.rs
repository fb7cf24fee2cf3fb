//! Built-in example parts, generated here (no data files): a parallelepiped, an involute spur
//! gear, a Hirth coupling ring and an L-bracket with holes. Each is a closed, consistently
//! oriented triangle mesh in millimetres with +z up, standing on z = 0.
//!
//! Also the mesh writers (binary/ASCII STL, ASCII/binary PLY) used for exports and tests.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::f64::consts::{PI, TAU};

use crate::surface::RawMesh;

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

/// Collects welded vertices and outward-oriented triangles.
struct Builder {
    vertices: Vec<[f64; 3]>,
    index: HashMap<[i64; 3], u32>,
    triangles: Vec<[i64; 3]>,
}

impl Builder {
    fn new() -> Self {
        Builder {
            vertices: Vec::new(),
            index: HashMap::new(),
            triangles: Vec::new(),
        }
    }

    /// The vertex at `p`, shared with any vertex already within 1e-6 mm of it, so that faces
    /// built separately meet edge to edge.
    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        let key = p.map(|c| (c * 1e6).round() as i64);
        let next = self.vertices.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.vertices.push(p);
            next
        })
    }

    /// Adds triangle (a, b, c) wound so that its normal points along `outward`.
    fn triangle(&mut self, a: u32, b: u32, c: u32, outward: [f64; 3]) {
        if a == b || b == c || a == c {
            return;
        }
        let [pa, pb, pc] = [a, b, c].map(|i| self.vertices[i as usize]);
        let e1 = sub(pb, pa);
        let e2 = sub(pc, pa);
        let n = cross(e1, e2);
        if dot(n, outward) >= 0.0 {
            self.triangles.push([a as i64, b as i64, c as i64]);
        } else {
            self.triangles.push([a as i64, c as i64, b as i64]);
        }
    }

    /// Triangulates the planar ring between two closed loops that are star-shaped about a
    /// common centre, each given with its polar angles (non-decreasing, spanning one turn from
    /// nearly the same start), by merging the loops in angle order.
    fn zipper(&mut self, outer: &[(u32, f64)], inner: &[(u32, f64)], normal: [f64; 3]) {
        let (na, nb) = (outer.len(), inner.len());
        let ang_a = |i: usize| outer[i % na].1 + TAU * (i / na) as f64;
        let ang_b = |j: usize| inner[j % nb].1 + TAU * (j / nb) as f64;
        // A candidate triangle is usable only if it is wound along `normal`; where the outer
        // loop runs radially (a gear flank below its base circle) the angle rule alone would
        // pick a folded triangle.
        let positive = |b: &Builder, p: u32, q: u32, r: u32| {
            let [pa, pb, pc] = [p, q, r].map(|k| b.vertices[k as usize]);
            dot(cross(sub(pb, pa), sub(pc, pa)), normal) > 0.0
        };
        let (mut i, mut j) = (0, 0);
        while i < na || j < nb {
            let by_angle = j == nb || (i < na && ang_a(i + 1) <= ang_b(j + 1));
            let ok_outer = i < na && positive(self, outer[i % na].0, outer[(i + 1) % na].0, inner[j % nb].0);
            let ok_inner = j < nb && positive(self, outer[i % na].0, inner[(j + 1) % nb].0, inner[j % nb].0);
            let advance_outer = if ok_outer != ok_inner { ok_outer } else { by_angle };
            if advance_outer {
                self.triangle(outer[i % na].0, outer[(i + 1) % na].0, inner[j % nb].0, normal);
                i += 1;
            } else {
                self.triangle(outer[i % na].0, inner[(j + 1) % nb].0, inner[j % nb].0, normal);
                j += 1;
            }
        }
    }

    /// Quads between two loops of equal length (a wall), as two triangles each, with the
    /// outward direction of each quad given by `outward(k)`.
    fn strip(&mut self, a: &[u32], b: &[u32], outward: impl Fn(usize) -> [f64; 3]) {
        let n = a.len();
        for k in 0..n {
            let k1 = (k + 1) % n;
            let o = outward(k);
            self.triangle(a[k], a[k1], b[k1], o);
            self.triangle(a[k], b[k1], b[k], o);
        }
    }

    fn finish(self) -> RawMesh {
        RawMesh {
            vertices: self.vertices,
            triangles: self.triangles,
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A solid made of equal cubic cells, some with a round through-hole along one axis. Every
/// cell face is sampled the same way along its edges (`m` segments), so faces of
/// neighbouring cells always share their edge vertices and the boundary is closed.
struct CellSolid {
    size: f64,
    segments: usize,
    circle: usize,
    cells: BTreeSet<[i32; 3]>,
    holes: BTreeMap<[i32; 3], (usize, f64)>,
}

impl CellSolid {
    fn mesh(&self) -> RawMesh {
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
    let solid = CellSolid {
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
    let solid = CellSolid {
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

/// Involute spur gear parameters (millimetres, degrees).
#[derive(Clone, Debug)]
pub struct GearParams {
    pub module: f64,
    pub teeth: usize,
    pub face_width: f64,
    pub bore: f64,
    pub pressure_angle_deg: f64,
    /// Samples along each involute flank.
    pub flank_samples: usize,
}

impl Default for GearParams {
    fn default() -> Self {
        GearParams {
            module: 3.0,
            teeth: 30,
            face_width: 12.0,
            bore: 20.0,
            pressure_angle_deg: 20.0,
            flank_samples: 8,
        }
    }
}

fn involute(alpha: f64) -> f64 {
    alpha.tan() - alpha
}

/// The gear's outline in the xy plane: (x, y, polar angle), counter-clockwise from angle 0
/// (the middle of a tooth gap). Standard full-depth teeth: addendum `m`, dedendum `1.25 m`,
/// involute flanks from the base circle (radial below it), circular tip and root arcs.
pub fn gear_outline(p: &GearParams) -> Vec<(f64, f64, f64)> {
    let z = p.teeth as f64;
    let rp = 0.5 * p.module * z;
    let ra = rp + p.module;
    let rf = rp - 1.25 * p.module;
    let alpha = p.pressure_angle_deg.to_radians();
    let rb = rp * alpha.cos();
    // Half the tooth's angular thickness at radius r (r ≥ r_b).
    let half = |r: f64| PI / (2.0 * z) + involute(alpha) - involute((rb / r).min(1.0).acos());
    let pitch = TAU / z;
    let mut pts: Vec<(f64, f64)> = Vec::new(); // (r, θ)
    let arc = |pts: &mut Vec<(f64, f64)>, r: f64, t0: f64, t1: f64, n: usize| {
        for k in 0..n {
            pts.push((r, t0 + (t1 - t0) * k as f64 / n as f64));
        }
    };
    let r_start = rf.max(rb);
    let flank_r = |s: usize| r_start + (ra - r_start) * s as f64 / p.flank_samples as f64;
    for k in 0..p.teeth {
        let c = pitch * (k as f64 + 0.5);
        let (t0, t1) = (pitch * k as f64, pitch * (k as f64 + 1.0));
        let (left, right) = (c - half(r_start), c + half(r_start));
        // Below the base circle the flank runs straight to the root circle, leaning slightly
        // into the gap (as a root fillet does) so the outline's angle strictly increases.
        let lean = if rf < rb { 0.2 * (left - t0) } else { 0.0 };
        arc(&mut pts, rf, t0, left - lean, 3);
        if rf < rb {
            pts.push((rf, left - lean));
        }
        for s in 0..p.flank_samples {
            let r = flank_r(s);
            pts.push((r, c - half(r)));
        }
        arc(&mut pts, ra, c - half(ra), c + half(ra), 4);
        for s in (0..=p.flank_samples).rev() {
            let r = flank_r(s);
            pts.push((r, c + half(r)));
        }
        if rf < rb {
            pts.push((rf, right + lean));
        }
        let foot = if rf < rb { right + lean } else { right };
        // Root arc from the right flank's foot to the next gap middle (both ends excluded:
        // the foot is already in, the gap middle starts the next tooth).
        for j in 1..3 {
            pts.push((rf, foot + (t1 - foot) * j as f64 / 3.0));
        }
    }
    pts.into_iter()
        .map(|(r, t)| (r * t.cos(), r * t.sin(), t))
        .collect()
}

/// An involute spur gear with a bore, standing on z = 0, axis along z.
pub fn spur_gear(p: &GearParams) -> RawMesh {
    let outline = gear_outline(p);
    let mut b = Builder::new();
    let nb = 64;
    let rb = 0.5 * p.bore;
    let h = p.face_width;
    // Each end face is split at a circle between the bore and the root: from there out to
    // the outline, one quad per outline edge between the same two rays (convex, since the
    // outline's angle strictly increases); inside it, a ring between two circles.
    let rm = 0.5 * (rb + (0.5 * p.module * p.teeth as f64 - 1.25 * p.module));
    let mut rings = Vec::new();
    for (z, normal) in [(0.0, [0.0, 0.0, -1.0]), (h, [0.0, 0.0, 1.0])] {
        let outer: Vec<(u32, f64)> = outline
            .iter()
            .map(|&(x, y, t)| (b.vertex([x, y, z]), t))
            .collect();
        let middle: Vec<(u32, f64)> = outline
            .iter()
            .map(|&(_, _, t)| (b.vertex([rm * t.cos(), rm * t.sin(), z]), t))
            .collect();
        let inner: Vec<(u32, f64)> = (0..nb)
            .map(|k| {
                let t = TAU * (k as f64 + 0.5) / nb as f64;
                (b.vertex([rb * t.cos(), rb * t.sin(), z]), t)
            })
            .collect();
        let mid_ids: Vec<u32> = middle.iter().map(|p| p.0).collect();
        let out_ids: Vec<u32> = outer.iter().map(|p| p.0).collect();
        b.strip(&mid_ids, &out_ids, |_| normal);
        b.zipper(&middle, &inner, normal);
        rings.push((outer, inner));
    }
    let (bottom, top) = (&rings[0], &rings[1]);
    let ob: Vec<u32> = bottom.0.iter().map(|p| p.0).collect();
    let ot: Vec<u32> = top.0.iter().map(|p| p.0).collect();
    let n = outline.len();
    b.strip(&ob, &ot, |k| {
        let (x0, y0, _) = outline[k];
        let (x1, y1, _) = outline[(k + 1) % n];
        [y1 - y0, -(x1 - x0), 0.0]
    });
    let ib: Vec<u32> = bottom.1.iter().map(|p| p.0).collect();
    let it: Vec<u32> = top.1.iter().map(|p| p.0).collect();
    b.strip(&ib, &it, |k| {
        let t = TAU * (k as f64 + 1.0) / nb as f64;
        [-t.cos(), -t.sin(), 0.0]
    });
    b.finish()
}

/// Hirth coupling ring parameters (millimetres, degrees).
#[derive(Clone, Debug)]
pub struct HirthParams {
    pub teeth: usize,
    pub outer_diameter: f64,
    pub inner_diameter: f64,
    /// Included angle of a tooth's profile.
    pub tooth_angle_deg: f64,
    /// Height of the ring below the tooth valleys.
    pub base_height: f64,
}

impl Default for HirthParams {
    fn default() -> Self {
        HirthParams {
            teeth: 36,
            outer_diameter: 100.0,
            inner_diameter: 40.0,
            tooth_angle_deg: 60.0,
            base_height: 10.0,
        }
    }
}

/// A Hirth ring: an annulus whose top face carries radial teeth. The teeth converge on the
/// axis, as a true Hirth coupling's do: at radius r the profile is a triangle wave of pitch
/// 2πr/n and included angle γ, so its height is πr / (n·tan(γ/2)).
pub fn hirth_ring(p: &HirthParams) -> RawMesh {
    let n = p.teeth;
    let per_flank = 3;
    let na = 2 * n * per_flank;
    let (ri, ro) = (0.5 * p.inner_diameter, 0.5 * p.outer_diameter);
    let g = PI / (n as f64 * (0.5 * p.tooth_angle_deg.to_radians()).tan());
    // g(θ): 0 in the valleys (θ = 2πk/n), 1 on the ridges, linear in θ between.
    let shape = |k: usize| {
        let f = (k % (2 * per_flank)) as f64 / per_flank as f64; // 0..2
        if f <= 1.0 {
            f
        } else {
            2.0 - f
        }
    };
    let theta = |k: usize| TAU * k as f64 / na as f64;
    let top_z = |r: f64, k: usize| p.base_height + r * g * shape(k);
    let mut b = Builder::new();
    let rings = 4;
    let radii: Vec<f64> = (0..=rings)
        .map(|i| ri + (ro - ri) * i as f64 / rings as f64)
        .collect();
    let grid: Vec<Vec<u32>> = radii
        .iter()
        .map(|&r| {
            (0..na)
                .map(|k| {
                    let t = theta(k);
                    b.vertex([r * t.cos(), r * t.sin(), top_z(r, k)])
                })
                .collect()
        })
        .collect();
    for i in 0..rings {
        for k in 0..na {
            let k1 = (k + 1) % na;
            let up = [0.0, 0.0, 1.0];
            b.triangle(grid[i][k], grid[i + 1][k], grid[i + 1][k1], up);
            b.triangle(grid[i][k], grid[i + 1][k1], grid[i][k1], up);
        }
    }
    let circle = |b: &mut Builder, r: f64| -> Vec<u32> {
        (0..na)
            .map(|k| {
                let t = theta(k);
                b.vertex([r * t.cos(), r * t.sin(), 0.0])
            })
            .collect()
    };
    let bot_o = circle(&mut b, ro);
    let bot_i = circle(&mut b, ri);
    let mid = |k: usize| theta(k) + PI / na as f64;
    b.strip(&bot_o, &grid[rings], |k| [mid(k).cos(), mid(k).sin(), 0.0]);
    b.strip(&bot_i, &grid[0], |k| [-mid(k).cos(), -mid(k).sin(), 0.0]);
    b.strip(&bot_i, &bot_o, |_| [0.0, 0.0, -1.0]);
    b.finish()
}

fn face_normal(m: &RawMesh, t: &[i64; 3]) -> [f32; 3] {
    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
    let n = cross(sub(b, a), sub(c, a));
    let l = dot(n, n).sqrt().max(1e-300);
    n.map(|x| (x / l) as f32)
}

/// Binary STL bytes of a mesh.
pub fn to_binary_stl(m: &RawMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * m.triangles.len());
    let mut header = [0u8; 80];
    let tag = b"viewplan binary STL";
    header[..tag.len()].copy_from_slice(tag);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
    for t in &m.triangles {
        for c in face_normal(m, t) {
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
        let n = face_normal(m, t);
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

/// Binary (little-endian) PLY bytes of a mesh.
pub fn to_binary_ply(m: &RawMesh) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.vertices.len(),
        m.triangles.len()
    )
    .into_bytes();
    for v in &m.vertices {
        for c in v {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    for t in &m.triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}

/// A dense closed test body (no data file needed): an icosphere of radius 80 mm subdivided
/// `levels` times (20·4^levels triangles) with radial bumps that make it occlude itself,
/// standing on z = 0. Used by the visibility benchmark when the shared rabbit is absent.
pub fn dense_blob(levels: u32) -> RawMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<[f64; 3]> = vec![
        [-1., t, 0.],
        [1., t, 0.],
        [-1., -t, 0.],
        [1., -t, 0.],
        [0., -1., t],
        [0., 1., t],
        [0., -1., -t],
        [0., 1., -t],
        [t, 0., -1.],
        [t, 0., 1.],
        [-t, 0., -1.],
        [-t, 0., 1.],
    ];
    let mut faces: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let norm = |v: [f64; 3]| {
        let l = dot(v, v).sqrt();
        v.map(|c| c / l)
    };
    for v in &mut verts {
        *v = norm(*v);
    }
    for _ in 0..levels {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        for f in &faces {
            let mut m = [0usize; 3];
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                m[k] = *mid.entry(key).or_insert_with(|| {
                    let p = norm([
                        0.5 * (verts[a][0] + verts[b][0]),
                        0.5 * (verts[a][1] + verts[b][1]),
                        0.5 * (verts[a][2] + verts[b][2]),
                    ]);
                    verts.push(p);
                    verts.len() - 1
                });
            }
            next.push([f[0], m[0], m[2]]);
            next.push([f[1], m[1], m[0]]);
            next.push([f[2], m[2], m[1]]);
            next.push([m[0], m[1], m[2]]);
        }
        faces = next;
    }
    let r = 80.0;
    let vertices: Vec<[f64; 3]> = verts
        .iter()
        .map(|v| {
            let bump = 1.0 + 0.25 * (5.0 * v[0]).sin() * (4.0 * v[1]).sin() * (3.0 * v[2] + 1.0).cos();
            [r * bump * v[0], r * bump * v[1], r * bump * v[2]]
        })
        .collect();
    let zmin = vertices.iter().map(|v| v[2]).fold(f64::INFINITY, f64::min);
    RawMesh {
        vertices: vertices.iter().map(|v| [v[0], v[1], v[2] - zmin]).collect(),
        triangles: faces
            .iter()
            .map(|f| [f[0] as i64, f[1] as i64, f[2] as i64])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed and consistently oriented: every directed edge appears once and its reverse
    /// once; the enclosed volume (divergence theorem) is positive, so normals point out.
    fn assert_closed_oriented(name: &str, m: &RawMesh) -> f64 {
        let mut edges: HashMap<(i64, i64), usize> = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(
                n, 1,
                "{name}: directed edge {a}->{b} used {n} times (inconsistent winding)"
            );
            assert_eq!(
                edges.get(&(b, a)),
                Some(&1),
                "{name}: edge {a}->{b} has no twin (hole)"
            );
        }
        let vol: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.vertices[i as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum();
        assert!(
            vol > 0.0,
            "{name}: volume {vol} must be positive (outward normals)"
        );
        // No degenerate triangles.
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            let n = cross(sub(b, a), sub(c, a));
            assert!(dot(n, n).sqrt() > 1e-9, "{name}: degenerate triangle");
        }
        vol
    }

    #[test]
    fn every_example_is_watertight_and_outward() {
        for name in EXAMPLES {
            let m = example(name).unwrap();
            assert_closed_oriented(name, &m);
            let zmin = m.vertices.iter().map(|v| v[2]).fold(f64::INFINITY, f64::min);
            assert!(zmin.abs() < 1e-9, "{name} stands on z = 0");
        }
    }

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

    #[test]
    fn gear_outline_has_involute_teeth() {
        let p = GearParams::default();
        let o = gear_outline(&p);
        let r: Vec<f64> = o.iter().map(|(x, y, _)| (x * x + y * y).sqrt()).collect();
        let rmax = r.iter().cloned().fold(f64::MIN, f64::max);
        let rmin = r.iter().cloned().fold(f64::MAX, f64::min);
        assert!((rmax - 48.0).abs() < 1e-9, "tip radius r_p + m");
        assert!((rmin - 41.25).abs() < 1e-9, "root radius r_p − 1.25 m");
        // Angles strictly increase (the outline is star-shaped about the axis).
        for w in o.windows(2) {
            assert!(w[1].2 > w[0].2);
        }
        // On the involute, the tooth's angular thickness at the pitch circle is π/z.
        let rb = 45.0 * 20f64.to_radians().cos();
        let half = PI / 60.0 + involute(20f64.to_radians()) - involute((rb / 45.0).acos());
        assert!((2.0 * half - PI / 30.0).abs() < 1e-12);
        let m = spur_gear(&p);
        assert_closed_oriented("gear", &m);
    }

    #[test]
    fn hirth_tooth_height_grows_with_radius() {
        let p = HirthParams::default();
        let m = hirth_ring(&p);
        assert_closed_oriented("hirth", &m);
        let zmax = m.vertices.iter().map(|v| v[2]).fold(f64::MIN, f64::max);
        let expect = 10.0 + PI * 50.0 / (36.0 * 30f64.to_radians().tan());
        assert!((zmax - expect).abs() < 1e-9);
    }
}
