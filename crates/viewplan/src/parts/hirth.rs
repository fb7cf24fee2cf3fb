//! A Hirth coupling ring: radial teeth that converge on the axis.

use std::f64::consts::{PI, TAU};

use super::builder::Builder;
use crate::mesh::RawMesh;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::assert_closed_oriented;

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
