//! An involute spur gear with a bore (module 3, 30 teeth by default).

use std::f64::consts::{PI, TAU};

use super::builder::Builder;
use crate::mesh::RawMesh;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::assert_closed_oriented;

    #[test]
    fn gear_outline_lies_on_the_involute_of_the_base_circle() {
        let p = GearParams::default();
        let o = gear_outline(&p);
        let z = p.teeth as f64;
        // Textbook values for m = 3, z = 30, α = 20°: pitch radius 45, tip 48, root 41.25,
        // base circle r_b = 45·cos 20° = 42.286 mm.
        let alpha = 20f64.to_radians();
        let rb = 45.0 * alpha.cos();
        let r: Vec<f64> = o.iter().map(|(x, y, _)| x.hypot(*y)).collect();
        let rmax = r.iter().cloned().fold(f64::MIN, f64::max);
        let rmin = r.iter().cloned().fold(f64::MAX, f64::min);
        assert!((rmax - 48.0).abs() < 1e-9, "tip radius r_p + m");
        assert!((rmin - 41.25).abs() < 1e-9, "root radius r_p − 1.25 m");
        // Angles strictly increase (the outline is star-shaped about the axis).
        for w in o.windows(2) {
            assert!(w[1].2 > w[0].2);
        }
        // Every flank point (base circle ≤ r < tip) must lie on the involute unwound from the
        // base circle, computed here from its parametric form rather than from the polar
        // `inv α = tan α − α` the generator uses: the involute starting at angle θ0 is
        // r_b·(cos(θ0 + t) + t·sin(θ0 + t), sin(θ0 + t) − t·cos(θ0 + t)) for a left flank
        // (unwinding counter-clockwise) and the mirror image for a right flank. A standard
        // tooth is π/(2z) + inv α thick (half angle) at the base circle, so the left flank of
        // the tooth centred at c starts at θ0 = c − π/(2z) − (tan α − α).
        let pitch = TAU / z;
        let mut flank_points = 0;
        let mut on_base_circle = 0;
        for (&(x, y, theta), &ri) in o.iter().zip(&r) {
            if ri < rb - 1e-9 || ri > 48.0 - 1e-9 {
                continue;
            }
            flank_points += 1;
            if (ri - rb).abs() < 1e-9 {
                on_base_circle += 1;
            }
            let k = (theta / pitch - 0.5).round();
            let c = pitch * (k + 0.5);
            let t = ((ri / rb).powi(2) - 1.0).max(0.0).sqrt();
            let half_base = PI / (2.0 * z) + (alpha.tan() - alpha);
            let (px, py) = if theta < c {
                let a = c - half_base;
                (
                    rb * ((a + t).cos() + t * (a + t).sin()),
                    rb * ((a + t).sin() - t * (a + t).cos()),
                )
            } else {
                let a = c + half_base;
                (
                    rb * ((a - t).cos() - t * (a - t).sin()),
                    rb * ((a - t).sin() + t * (a - t).cos()),
                )
            };
            assert!(
                (px - x).hypot(py - y) < 1e-9,
                "flank point ({x}, {y}) at r = {ri} is off the involute: expected ({px}, {py})"
            );
        }
        // Each tooth has `flank_samples` points per flank below the tip, and both flanks start
        // on the base circle (the root circle lies inside it for z = 30).
        assert_eq!(flank_points, 2 * p.teeth * p.flank_samples);
        assert_eq!(on_base_circle, 2 * p.teeth);
        // Known involute point: at the pitch circle the tooth is half the circular pitch
        // (π·m/2) thick, i.e. its flanks lie π/(2z) either side of the tooth centre there.
        let tp = alpha.tan();
        let a = pitch * 0.5 - PI / (2.0 * z) - (alpha.tan() - alpha);
        let (px, py) = (
            rb * ((a + tp).cos() + tp * (a + tp).sin()),
            rb * ((a + tp).sin() - tp * (a + tp).cos()),
        );
        assert!((px.hypot(py) - 45.0).abs() < 1e-9);
        assert!((py.atan2(px) - (pitch * 0.5 - PI / (2.0 * z))).abs() < 1e-12);
        assert_closed_oriented("gear", &spur_gear(&p));
    }
}
