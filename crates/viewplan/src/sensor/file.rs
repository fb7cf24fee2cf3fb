//! Sensor files (TOML): every key overrides the default sensor's value; unknown keys are
//! rejected with their name and line. Angles are `*_deg` fields, lengths metres.

use std::path::Path;

use serde::Deserialize;

use super::{Sensor, SensorError, SensorProblem};

impl Sensor {
    /// Reads a sensor file: every key overrides the default's value.
    pub fn from_toml_file(path: &Path) -> Result<Sensor, SensorError> {
        let err = |problem| SensorError {
            file: path.display().to_string(),
            problem,
        };
        let text = crate::text_file::read_bounded(path, crate::text_file::MAX_CONFIG_BYTES, "sensor file")
            .map_err(|e| err(SensorProblem::Unreadable(e)))?;
        Sensor::from_toml_str(&text).map_err(err)
    }

    /// A built-in preset by name, or else a sensor file: what `--sensor` takes.
    pub fn from_name_or_file(text: &str) -> Result<Sensor, SensorError> {
        let path = Path::new(text);
        if let Some(p) = super::preset(text) {
            if !path.is_file() {
                return Ok(p.sensor());
            }
        }
        if !path.exists() && !text.contains(['/', '.']) {
            return Err(SensorError {
                file: text.to_string(),
                problem: SensorProblem::Unreadable(format!(
                    "no such file, and no built-in sensor of that name: the presets are {} (`viewplan sensor list`)",
                    super::preset_names()
                )),
            });
        }
        Sensor::from_toml_file(path)
    }

    /// Parses sensor TOML over the default sensor.
    pub fn from_toml_str(text: &str) -> Result<Sensor, SensorProblem> {
        let file: SensorFile = toml::from_str(text).map_err(|e| SensorProblem::Syntax(e.to_string()))?;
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
                // The default sensor's projector, where a file turns one on.
                let mut proj = s.projector.clone().unwrap_or_else(|| {
                    super::presets::ZIVID_ONE_PLUS_S
                        .sensor()
                        .projector
                        .expect("the default sensor has a projector")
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
    fn toml_overrides_and_rejects_unknown_keys() {
        let s = Sensor::from_toml_str("max_incidence_deg = 45\n[depth_of_field]\nnear = 0.3\n").unwrap();
        assert!((s.max_incidence.to_degrees() - 45.0).abs() < 1e-12);
        assert_eq!(s.depth_of_field, [0.3, 0.7]);
        let msg = |text: &str| Sensor::from_toml_str(text).unwrap_err().to_string();
        let e = msg("[camera]\nresolution = [640, 480]\nfocal = 3\n");
        assert!(e.contains("focal") && e.contains("line 3"), "{e}");
        let e = msg("[depth_of_field]\nnear = 0.8\n");
        assert!(e.contains("near < far"), "{e}");
        let e = msg("[depth_of_field]\nnear = 0.8\nfar = 0.5\n");
        assert!(e.contains("near = 0.8") && e.contains("far = 0.5"), "{e}");
        let e = msg("[camera]\nfov_deg = [180, 30]\n");
        assert!(
            e.contains("camera.fov_deg") && e.contains("[180, 30]") && e.contains("180 degrees"),
            "{e}"
        );
        let e = msg("[projector]\nfov_deg = [40, 200]\n");
        assert!(e.contains("projector.fov_deg") && e.contains("200"), "{e}");
        let e = msg("[camera]\nresolution = [0, 1200]\n");
        assert!(e.contains("camera.resolution") && e.contains("[0, 1200]"), "{e}");
        let e = msg("max_incidence_deg = 95\n");
        assert!(e.contains("(0, 90] degrees, got 95"), "{e}");
        let s = Sensor::from_toml_str("[projector]\nenabled = false\n").unwrap();
        assert!(s.projector.is_none());
    }
}
