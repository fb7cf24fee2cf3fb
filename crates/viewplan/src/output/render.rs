//! Pictures of the part rendered by ray casting on the visibility BVH: overviews from several
//! angles and each pose as the sensor sees it, as PNG.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::bitset::BitSet;
use crate::geometry::{viewing_frame, Pose};
use crate::surface::Surface;
use crate::visibility::Visibility;

/// An RGB image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// PNG bytes.
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("PNG header");
            w.write_image_data(&self.rgb).expect("PNG data");
        }
        out
    }
}

/// Renders the part by ray casting from `camera` (camera frame: z forward, y up, x to the
/// image's left) with the given full fields of view, colouring faces with `colors` under
/// headlight shading.
pub fn render(
    vis: &Visibility,
    surface: &Surface,
    colors: &[[u8; 3]],
    camera: &Pose,
    fov: [f64; 2],
    size: [u32; 2],
    background: [u8; 3],
) -> Image {
    let [w, h] = size;
    let (tx, ty) = ((0.5 * fov[0]).tan(), (0.5 * fov[1]).tan());
    let origin = Point3::from(camera.translation.vector);
    let rgb: Vec<u8> = (0..h)
        .into_par_iter()
        .flat_map_iter(|v| {
            (0..w).flat_map(move |u| {
                let x = -(2.0 * (u as f64 + 0.5) / w as f64 - 1.0) * tx;
                let y = -(2.0 * (v as f64 + 0.5) / h as f64 - 1.0) * ty;
                let dir = camera.rotation * Vector3::new(x, y, 1.0);
                match vis.bvh().closest_hit(&origin, &dir) {
                    Some((f, _)) => {
                        let shade = 0.35 + 0.65 * surface.normals[f].dot(&dir.normalize()).abs();
                        colors[f].map(|c| (c as f64 * shade).round().min(255.0) as u8)
                    }
                    None => background,
                }
            })
        })
        .collect();
    Image {
        width: w,
        height: h,
        rgb,
    }
}

/// Views of the whole part: three from above at 120° steps and one from below.
pub fn overview_cameras(surface: &Surface, fov: f64) -> Vec<(String, Pose)> {
    let c = surface.bbox_center();
    let dist = 0.5 * surface.diagonal() / (0.5 * fov).tan() * 1.15;
    [
        (30.0, 35.0, "front left, from above"),
        (150.0, 35.0, "back, from above"),
        (270.0, 35.0, "front right, from above"),
        (210.0, -40.0, "from below"),
    ]
    .iter()
    .map(|(az, el, name)| {
        let (a, e) = (f64::to_radians(*az), f64::to_radians(*el));
        let d = Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        (name.to_string(), viewing_frame(c + d * dist, -d))
    })
    .collect()
}

/// Colours for one pose's thumbnail: what it sees in green, the rest grey.
pub fn pose_colors(surface: &Surface, seen: &BitSet) -> Vec<[u8; 3]> {
    (0..surface.face_count())
        .map(|i| {
            if seen.get(i) {
                [60, 170, 90]
            } else if surface.inspectable[i] {
                [175, 175, 175]
            } else {
                [120, 120, 120]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::Sensor;
    use crate::test_support::example_surface;

    #[test]
    fn render_sees_the_part_in_the_middle() {
        let s = example_surface("gear");
        let vis = Visibility::new(&s, &Sensor::default());
        let colors = vec![[0, 200, 0]; s.face_count()];
        let cam = &overview_cameras(&s, 30f64.to_radians())[0].1;
        let img = render(
            &vis,
            &s,
            &colors,
            cam,
            [30f64.to_radians(); 2],
            [64, 64],
            [255, 255, 255],
        );
        let px = |u: usize, v: usize| &img.rgb[3 * (v * 64 + u)..3 * (v * 64 + u) + 3];
        assert_eq!(px(0, 0), &[255, 255, 255], "corner is background");
        assert!(px(32, 32)[1] > 50 && px(32, 32)[0] == 0, "centre shows the part");
        let png = img.png();
        assert_eq!(&png[1..4], b"PNG");
    }
}
