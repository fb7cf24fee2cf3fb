//! The structured-light sensor (DESIGN.md §3): a pinhole camera with a depth of field, and a
//! projector with its own field of view and pose relative to the camera. Both must see a face
//! within the maximum incidence angle for it to be measured.
//!
//! The default is the paper's sensor, modelled on a Zivid One+ S. A TOML file overrides any
//! value; unknown keys are rejected with their name and line. Angles in files are `*_deg`
//! fields, lengths are metres.

use std::path::Path;

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::geometry::Pose;

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Camera {
    /// Pixels, width × height.
    pub resolution: [u32; 2],
    /// Full field of view, horizontal × vertical, radians.
    pub fov: [f64; 2],
}

/// The projector of a bistatic sensor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Projector {
    pub resolution: [u32; 2],
    /// Full field of view, horizontal × vertical, radians.
    pub fov: [f64; 2],
    /// Offset of the projector's centre along the camera's x axis, metres.
    pub baseline: f64,
    /// Rotation of the projector's z axis about the camera's y axis, radians (negative turns
    /// a projector on +x towards the optical axis).
    pub tilt: f64,
}

impl Projector {
    /// `H_C_P`: the projector frame in the camera frame.
    pub fn in_camera(&self) -> Pose {
        Pose::from_parts(
            Translation3::new(self.baseline, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.tilt),
        )
    }
}

/// A 3D sensor: camera, optional projector, depth of field and maximum incidence angle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensor {
    pub name: String,
    pub camera: Camera,
    /// `None` for a sensor that needs no separate illumination.
    pub projector: Option<Projector>,
    /// `[d_near, d_far]` along the camera z axis, metres.
    pub depth_of_field: [f64; 2],
    /// Largest angle between a face normal and the direction to the camera (and projector).
    pub max_incidence: f64,
}

impl Default for Sensor {
    fn default() -> Self {
        Sensor::zivid_one_plus_s()
    }
}

impl Sensor {
    /// The paper's sensor (DESIGN.md §3), modelled on a Zivid One+ S.
    pub fn zivid_one_plus_s() -> Sensor {
        Sensor {
            name: "zivid-one-plus-s (paper default)".into(),
            camera: Camera {
                resolution: [1920, 1200],
                fov: [38.70f64.to_radians(), 24.75f64.to_radians()],
            },
            projector: Some(Projector {
                resolution: [1140, 912],
                fov: [45.23f64.to_radians(), 24.75f64.to_radians()],
                baseline: 0.137,
                tilt: (-15.0f64).to_radians(),
            }),
            depth_of_field: [0.350, 0.700],
            max_incidence: 60f64.to_radians(),
        }
    }

    /// The standoff used when none is given: the middle of the depth of field.
    pub fn standoff(&self) -> f64 {
        0.5 * (self.depth_of_field[0] + self.depth_of_field[1])
    }

    /// Reads a sensor file: every key overrides the default's value.
    pub fn from_toml_file(path: &Path) -> anyhow::Result<Sensor> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("{}: cannot read the sensor file ({e})", path.display()))?;
        Sensor::from_toml_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// Parses sensor TOML over the default sensor.
    pub fn from_toml_str(text: &str) -> Result<Sensor, String> {
        let file: SensorFile = toml::from_str(text).map_err(|e| format!("invalid sensor file: {e}"))?;
        let mut s = Sensor::default();
        if let Some(n) = file.name {
            s.name = n;
        }
        if let Some(c) = file.camera {
            if let Some(r) = c.resolution {
                s.camera.resolution = r;
            }
            if let Some(f) = c.fov_deg {
                s.camera.fov = f.map(f64::to_radians);
            }
        }
        if let Some(d) = file.depth_of_field {
            if let Some(n) = d.near {
                s.depth_of_field[0] = n;
            }
            if let Some(f) = d.far {
                s.depth_of_field[1] = f;
            }
        }
        if let Some(a) = file.max_incidence_deg {
            s.max_incidence = a.to_radians();
        }
        if let Some(p) = file.projector {
            if p.enabled == Some(false) {
                s.projector = None;
            } else {
                let mut proj = s.projector.clone().unwrap_or(Projector {
                    resolution: [1140, 912],
                    fov: [45.23f64.to_radians(), 24.75f64.to_radians()],
                    baseline: 0.137,
                    tilt: (-15.0f64).to_radians(),
                });
                if let Some(r) = p.resolution {
                    proj.resolution = r;
                }
                if let Some(f) = p.fov_deg {
                    proj.fov = f.map(f64::to_radians);
                }
                if let Some(b) = p.baseline {
                    proj.baseline = b;
                }
                if let Some(t) = p.tilt_deg {
                    proj.tilt = t.to_radians();
                }
                s.projector = Some(proj);
            }
        }
        s.validate()?;
        Ok(s)
    }

    /// Checks that the values describe a usable sensor.
    pub fn validate(&self) -> Result<(), String> {
        let [near, far] = self.depth_of_field;
        if !(near.is_finite() && far.is_finite() && near > 0.0 && near < far) {
            return Err(format!(
                "depth_of_field: need 0 < near < far (metres), got near = {near}, far = {far}"
            ));
        }
        let fov_ok = |f: [f64; 2]| {
            f.iter()
                .all(|a| a.is_finite() && *a > 0.0 && *a < std::f64::consts::PI)
        };
        if !fov_ok(self.camera.fov) {
            return Err("camera.fov_deg: each angle must lie strictly between 0 and 180".into());
        }
        if let Some(p) = &self.projector {
            if !fov_ok(p.fov) {
                return Err("projector.fov_deg: each angle must lie strictly between 0 and 180".into());
            }
            if !(p.baseline.is_finite() && p.tilt.is_finite()) {
                return Err("projector: baseline and tilt_deg must be finite".into());
            }
        }
        if !(self.max_incidence > 0.0 && self.max_incidence <= std::f64::consts::FRAC_PI_2) {
            return Err("max_incidence_deg must lie in (0, 90]".into());
        }
        Ok(())
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorFile {
    name: Option<String>,
    camera: Option<CameraFile>,
    projector: Option<ProjectorFile>,
    depth_of_field: Option<DepthFile>,
    max_incidence_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    resolution: Option<[u32; 2]>,
    fov_deg: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProjectorFile {
    enabled: Option<bool>,
    resolution: Option<[u32; 2]>,
    fov_deg: Option<[f64; 2]>,
    baseline: Option<f64>,
    tilt_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DepthFile {
    near: Option<f64>,
    far: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_papers_sensor() {
        let s = Sensor::default();
        assert_eq!(s.camera.resolution, [1920, 1200]);
        assert!((s.camera.fov[0].to_degrees() - 38.70).abs() < 1e-12);
        assert!((s.camera.fov[1].to_degrees() - 24.75).abs() < 1e-12);
        assert_eq!(s.depth_of_field, [0.35, 0.70]);
        let p = s.projector.as_ref().unwrap();
        assert_eq!(p.resolution, [1140, 912]);
        assert!((p.fov[0].to_degrees() - 45.23).abs() < 1e-12);
        // The projector sits at +137 mm on camera x and looks towards the optical axis.
        let h = p.in_camera();
        assert!((h.translation.vector - Vector3::new(0.137, 0.0, 0.0)).norm() < 1e-15);
        let z = h.rotation * Vector3::z();
        assert!(z.x < 0.0 && (z.x + 15f64.to_radians().sin()).abs() < 1e-12);
        assert!((s.standoff() - 0.525).abs() < 1e-12);
    }

    #[test]
    fn toml_overrides_and_rejects_unknown_keys() {
        let s = Sensor::from_toml_str("max_incidence_deg = 45\n[depth_of_field]\nnear = 0.3\n").unwrap();
        assert!((s.max_incidence.to_degrees() - 45.0).abs() < 1e-12);
        assert_eq!(s.depth_of_field, [0.3, 0.7]);
        let e = Sensor::from_toml_str("[camera]\nresolution = [640, 480]\nfocal = 3\n").unwrap_err();
        assert!(e.contains("focal") && e.contains("line 3"), "{e}");
        let e = Sensor::from_toml_str("[depth_of_field]\nnear = 0.8\n").unwrap_err();
        assert!(e.contains("near < far"), "{e}");
        let s = Sensor::from_toml_str("[projector]\nenabled = false\n").unwrap();
        assert!(s.projector.is_none());
    }
}
