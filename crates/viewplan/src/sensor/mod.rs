//! The structured-light sensor (design §3): a pinhole camera with a depth of field, and a
//! projector with its own field of view and pose relative to the camera. Both must see a face
//! within the maximum incidence angle for it to be measured.
//!
//! The default is the paper's sensor, modelled on a Zivid One+ S. A built-in preset
//! (`presets`) is chosen by name; a TOML file (`file`) overrides any value.

mod file;
mod presets;

pub use presets::{preset, preset_names, ProjectorValues, SensorPreset, PRESETS};

use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::geometry::{degrees_for_display, Pose};

/// A sensor description that cannot be used, with the file it came from.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {problem}")]
pub struct SensorError {
    /// The sensor file.
    pub file: String,
    pub problem: SensorProblem,
}

/// What is wrong with a sensor description.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum SensorProblem {
    #[error("cannot read the sensor file ({0})")]
    Unreadable(String),
    #[error("invalid sensor file: {0}")]
    Syntax(String),
    #[error("{key}: {problem}")]
    Value { key: &'static str, problem: String },
}

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Pixels, width × height.
    pub resolution: [u32; 2],
    /// Full field of view, horizontal × vertical, radians.
    pub fov: [f64; 2],
}

/// The projector of a bistatic sensor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// The paper's sensor (design §3), modelled on a Zivid One+ S.
    pub fn zivid_one_plus_s() -> Sensor {
        presets::ZIVID_ONE_PLUS_S.sensor()
    }

    /// The standoff used when none is given: the middle of the depth of field.
    pub fn standoff(&self) -> f64 {
        0.5 * (self.depth_of_field[0] + self.depth_of_field[1])
    }
}

/// The largest pixel count along an image axis a sensor file may give (sensors have a few
/// thousand; the count sizes the report's image of the view).
pub const MAX_RESOLUTION: u32 = 100_000;

impl Sensor {
    /// Checks that the values describe a usable sensor.
    pub fn validate(&self) -> Result<(), SensorProblem> {
        let [near, far] = self.depth_of_field;
        if !(near.is_finite() && far.is_finite() && near > 0.0 && near < far) {
            return Err(SensorProblem::Value {
                key: "depth_of_field",
                problem: format!("need 0 < near < far (metres), got near = {near}, far = {far}"),
            });
        }
        // Angles are checked and reported in degrees, as the sensor file writes them.
        let fov_problem = |f: [f64; 2]| {
            let deg = f.map(degrees_for_display);
            (!f.iter()
                .all(|a| a.is_finite() && *a > 0.0 && *a < std::f64::consts::PI))
            .then(|| {
                format!(
                    "each angle must lie strictly between 0 and 180 degrees, got [{}, {}]",
                    deg[0], deg[1]
                )
            })
        };
        let resolution_problem = |r: [u32; 2]| {
            (r.iter().any(|&p| p == 0 || p > MAX_RESOLUTION)).then(|| {
                format!(
                    "each count must lie in 1..={MAX_RESOLUTION} pixels, got [{}, {}]",
                    r[0], r[1]
                )
            })
        };
        let checks = [
            ("camera.fov_deg", fov_problem(self.camera.fov)),
            ("camera.resolution", resolution_problem(self.camera.resolution)),
            (
                "projector.fov_deg",
                self.projector.as_ref().and_then(|p| fov_problem(p.fov)),
            ),
            (
                "projector.resolution",
                self.projector
                    .as_ref()
                    .and_then(|p| resolution_problem(p.resolution)),
            ),
        ];
        if let Some((key, problem)) = checks.into_iter().find_map(|(k, p)| p.map(|p| (k, p))) {
            return Err(SensorProblem::Value { key, problem });
        }
        if let Some(p) = &self.projector {
            if !(p.baseline.is_finite() && p.tilt.is_finite()) {
                return Err(SensorProblem::Value {
                    key: "projector",
                    problem: format!(
                        "baseline and tilt_deg must be finite, got baseline = {} m, tilt_deg = {}",
                        p.baseline,
                        degrees_for_display(p.tilt)
                    ),
                });
            }
        }
        if !(self.max_incidence > 0.0 && self.max_incidence <= std::f64::consts::FRAC_PI_2) {
            return Err(SensorProblem::Value {
                key: "max_incidence_deg",
                problem: format!(
                    "must lie in (0, 90] degrees, got {}",
                    degrees_for_display(self.max_incidence)
                ),
            });
        }
        Ok(())
    }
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
}
