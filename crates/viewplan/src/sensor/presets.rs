//! Built-in sensors, chosen by name (`--sensor NAME`), each value cited in docs/sensors.md.
//! A preset keeps its values as its source states them (degrees, metres), so that the TOML
//! it prints (`viewplan sensor show NAME --toml`) reads back to the very same sensor.

use std::fmt::Write as _;

use super::{Camera, Projector, Sensor};

/// A built-in sensor: its values as the source gives them, and the source.
#[derive(Clone, Copy, Debug)]
pub struct SensorPreset {
    pub name: &'static str,
    pub description: &'static str,
    /// Where each value comes from (docs/sensors.md has the full citation).
    pub source: &'static str,
    /// The name the sensor carries in plan.json.
    pub sensor_name: &'static str,
    pub camera_resolution: [u32; 2],
    pub camera_fov_deg: [f64; 2],
    pub projector: Option<ProjectorValues>,
    /// Metres.
    pub depth_of_field: [f64; 2],
    pub max_incidence_deg: f64,
}

/// A preset's projector, as its source gives it.
#[derive(Clone, Copy, Debug)]
pub struct ProjectorValues {
    pub resolution: [u32; 2],
    pub fov_deg: [f64; 2],
    /// Metres along the camera's x axis.
    pub baseline: f64,
    pub tilt_deg: f64,
}

/// The paper's sensor (design §3), modelled on a Zivid One+ S.
pub const ZIVID_ONE_PLUS_S: SensorPreset = SensorPreset {
    name: "zivid-one-plus-s",
    description: "the paper's sensor, modelled on a Zivid One+ S (the default)",
    source: "the paper's sensor model, docs/design.md §3; max incidence 60° is viewplan's choice",
    sensor_name: "zivid-one-plus-s (paper default)",
    camera_resolution: [1920, 1200],
    camera_fov_deg: [38.70, 24.75],
    projector: Some(ProjectorValues {
        resolution: [1140, 912],
        fov_deg: [45.23, 24.75],
        baseline: 0.137,
        tilt_deg: -15.0,
    }),
    depth_of_field: [0.350, 0.700],
    max_incidence_deg: 60.0,
};

/// Every built-in sensor. Others (Zivid 2+, Photoneo PhoXi) are left out until each of
/// their values can be cited to the maker's datasheet (docs/sensors.md).
pub const PRESETS: &[SensorPreset] = &[ZIVID_ONE_PLUS_S];

/// The preset of that name.
pub fn preset(name: &str) -> Option<&'static SensorPreset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The presets' names, comma-separated, for messages that list them.
pub fn preset_names() -> String {
    PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
}

impl SensorPreset {
    pub fn sensor(&self) -> Sensor {
        Sensor {
            name: self.sensor_name.into(),
            camera: Camera {
                resolution: self.camera_resolution,
                fov: self.camera_fov_deg.map(f64::to_radians),
            },
            projector: self.projector.map(|p| Projector {
                resolution: p.resolution,
                fov: p.fov_deg.map(f64::to_radians),
                baseline: p.baseline,
                tilt: p.tilt_deg.to_radians(),
            }),
            depth_of_field: self.depth_of_field,
            max_incidence: self.max_incidence_deg.to_radians(),
        }
    }

    /// A sensor file of every value (shortest round-trip decimals), to start a custom one
    /// from; read back with `--sensor FILE` it is this preset's sensor, bit for bit.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# {}: {}", self.name, self.description);
        let _ = writeln!(s, "# source: {}", self.source);
        let _ = writeln!(s, "name = {:?}", self.sensor_name);
        let _ = writeln!(s, "max_incidence_deg = {:?}", self.max_incidence_deg);
        let [w, h] = self.camera_resolution;
        let [fx, fy] = self.camera_fov_deg;
        let _ = writeln!(
            s,
            "\n[camera]\nresolution = [{w}, {h}]\nfov_deg = [{fx:?}, {fy:?}]"
        );
        match &self.projector {
            Some(p) => {
                let [w, h] = p.resolution;
                let [fx, fy] = p.fov_deg;
                let _ = writeln!(
                    s,
                    "\n[projector]\nenabled = true\nresolution = [{w}, {h}]\nfov_deg = [{fx:?}, {fy:?}]\nbaseline = {:?}\ntilt_deg = {:?}",
                    p.baseline, p.tilt_deg
                );
            }
            None => {
                let _ = writeln!(s, "\n[projector]\nenabled = false");
            }
        }
        let [near, far] = self.depth_of_field;
        let _ = writeln!(s, "\n[depth_of_field]\nnear = {near:?}\nfar = {far:?}");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_presets_toml_reads_back_to_the_same_sensor_bit_for_bit() {
        for p in PRESETS {
            let back = Sensor::from_toml_str(&p.to_toml()).unwrap();
            assert_eq!(back, p.sensor(), "{}", p.name);
            assert!(p.sensor().validate().is_ok());
        }
        assert_eq!(Sensor::default(), ZIVID_ONE_PLUS_S.sensor());
        assert!(preset("zivid-one-plus-s").is_some() && preset("kinect").is_none());
    }
}
