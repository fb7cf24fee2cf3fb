//! The inspection cell (DESIGN.md §5): the robot or stage, which of its links carries the
//! object (moving object, the default) or the sensor (moving sensor), the fixed pose of the
//! other, the object mount, the collision bodies and which of them occlude the view.
//!
//! The built-in default cell models the paper's stage — a linear axis (PI LS-180), a rotary
//! table (PI PRS-200) and a goniometer (PI WT-120) carrying the object in front of a fixed
//! sensor — and is used whenever no cell file is given. A cell file (TOML) may point to a URDF
//! for the robot; every number of the default cell can be overridden.
//!
//! Frames: `H_W_O(q) = H_W_B · h(q) · H_E_O` for a moving object, with the sensor fixed at
//! `H_W_C`; `H_W_C(q) = H_W_B · h(q) · H_E_C` for a moving sensor, with the object fixed at
//! `H_W_O`. Either way the planner works with `H_O_C(q) = H_W_O⁻¹ · H_W_C`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::math::Vector as PVec;
use parry3d::shape::SharedShape;
use serde::{Deserialize, Serialize};

use crate::collision::{CollisionBody, CollisionModel};
use crate::geometry::{frame_from_axes, Pose};
use crate::kinematics::{Chain, Geometry, Joint, JointType, Link, Robot};
use crate::surface::{MeshOptions, Surface, Units, UpAxis};
use crate::visibility::{Occluder, OccluderShape, TriangleBvh};

/// Which side moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Setup {
    /// The object rides on the robot's tip link; the sensor is fixed.
    MovingObject,
    /// The sensor rides on the robot's tip link; the object is fixed.
    MovingSensor,
}

/// What a body is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attach {
    World,
    Link(usize),
}

/// A solid of the cell besides the links' own collision geometry.
#[derive(Clone, Debug)]
pub struct CellBody {
    pub name: String,
    pub attach: Attach,
    /// Shape frame in the attached frame.
    pub origin: Pose,
    pub geometry: Geometry,
    /// Does it block the sensor's view (DESIGN.md §3, condition 4)?
    pub occluder: bool,
}

/// A cell as configured, before a part is placed in it.
#[derive(Clone, Debug)]
pub struct Cell {
    pub name: String,
    /// Where the cell came from (`built-in default stage` or a file path).
    pub source: String,
    pub setup: Setup,
    pub chain: Chain,
    /// `H_W_B`.
    pub base_in_world: Pose,
    /// Moving object: the object's placement frame in the tip link. Moving sensor: `H_E_C`.
    pub mount: Pose,
    /// Moving object: `H_W_C`. Moving sensor: the object's placement frame in the world.
    pub fixed: Pose,
    pub bodies: Vec<CellBody>,
    /// Links whose collision geometry does not occlude the view.
    pub non_occluding_links: Vec<usize>,
    /// Extra pairs (body or link names; `object` is the part) allowed to touch.
    pub allowed: Vec<(String, String)>,
    /// Bodies closer than this collide, metres.
    pub clearance: f64,
    /// Settle time after each move, seconds (DESIGN.md §7).
    pub settle_time: f64,
    /// Home configuration (start and end of the tour).
    pub home: Vec<f64>,
}

fn xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// A camera frame at `eye` looking at `target` with image-up `up` (camera `z` = viewing
/// direction, `y` = up made orthogonal, `x = y × z`).
pub fn look_at(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>) -> Result<Pose, String> {
    let z = target - eye;
    if z.norm() < 1e-9 {
        return Err("eye and target coincide".into());
    }
    let z = z.normalize();
    let y = up - z * up.dot(&z);
    if y.norm() < 1e-6 {
        return Err("up is parallel to the viewing direction".into());
    }
    let y = y.normalize();
    Ok(frame_from_axes(eye, y.cross(&z), y, z))
}

impl Cell {
    /// The built-in default cell of DESIGN.md §5: linear_y (±0.10 m, 0.05 m/s) → rotary_yaw
    /// (±180°, 60°/s) → goniometer_pitch (±60° about x through (0, 0, 0.10), 10°/s) carrying
    /// the post and the object; the sensor fixed at (0, −0.525, 0.15) looking along +y.
    pub fn default_stage() -> Cell {
        let link = |name: &str| Link {
            name: name.into(),
            collision: Vec::new(),
        };
        let links = vec![
            link("base"),
            link("linear_carriage"),
            link("rotary_table"),
            link("goniometer"),
        ];
        let joints = vec![
            Joint {
                name: "linear_y".into(),
                kind: JointType::Prismatic,
                parent: 0,
                child: 1,
                origin: Pose::identity(),
                axis: Vector3::y_axis(),
                limits: [-0.10, 0.10],
                velocity: 0.05,
            },
            Joint {
                name: "rotary_yaw".into(),
                kind: JointType::Revolute,
                parent: 1,
                child: 2,
                origin: Pose::identity(),
                axis: Vector3::z_axis(),
                limits: [-std::f64::consts::PI, std::f64::consts::PI],
                velocity: 60f64.to_radians(),
            },
            Joint {
                name: "goniometer_pitch".into(),
                kind: JointType::Revolute,
                parent: 2,
                child: 3,
                origin: Pose::translation(0.0, 0.0, 0.10),
                axis: Vector3::x_axis(),
                limits: [-60f64.to_radians(), 60f64.to_radians()],
                velocity: 10f64.to_radians(),
            },
        ];
        let robot =
            Robot::new("default-stage (LS-180 + PRS-200 + WT-120)", links, joints).expect("valid stage");
        let chain = Chain::new(robot, "goniometer").expect("goniometer link");
        let body = |name: &str, attach, origin: Pose, geometry, occluder| CellBody {
            name: name.into(),
            attach,
            origin,
            geometry,
            occluder,
        };
        let bodies = vec![
            body(
                "rotary_table",
                Attach::Link(1),
                Pose::translation(0.0, 0.0, -0.025),
                Geometry::Cylinder {
                    radius: 0.10,
                    length: 0.05,
                },
                true,
            ),
            body(
                "goniometer_body",
                Attach::Link(2),
                Pose::translation(0.0, 0.0, 0.02),
                Geometry::Box {
                    size: Vector3::new(0.12, 0.12, 0.04),
                },
                true,
            ),
            body(
                "mounting_post",
                Attach::Link(3),
                Pose::translation(0.0, 0.0, -0.02),
                Geometry::Cylinder {
                    radius: 0.01,
                    length: 0.04,
                },
                true,
            ),
            // Not an occluder: both optical centres lie on its front face.
            body(
                "sensor_housing",
                Attach::World,
                Pose::translation(-0.0685, -0.61, 0.15),
                Geometry::Box {
                    size: Vector3::new(0.23, 0.17, 0.09),
                },
                false,
            ),
        ];
        let fixed = look_at(
            Point3::new(0.0, -0.525, 0.15),
            Point3::new(0.0, 0.0, 0.15),
            Vector3::z(),
        )
        .expect("sensor");
        Cell {
            name: "default".into(),
            source: "built-in default stage".into(),
            setup: Setup::MovingObject,
            chain,
            base_in_world: Pose::identity(),
            mount: Pose::identity(),
            fixed,
            bodies,
            non_occluding_links: Vec::new(),
            allowed: vec![
                ("object".into(), "mounting_post".into()),
                ("mounting_post".into(), "goniometer_body".into()),
            ],
            clearance: 0.001,
            settle_time: 0.5,
            home: vec![0.0; 3],
        }
    }

    /// Reads a cell file. Relative paths in it (URDF, meshes) are relative to the file.
    pub fn from_toml_file(path: &Path) -> Result<Cell> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read the cell file", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Cell::from_toml_str(&text, dir, &path.display().to_string())
            .map_err(|e| anyhow!("{}: {e}", path.display()))
    }

    /// Parses cell TOML; `dir` resolves relative paths, `source` names the cell in messages.
    pub fn from_toml_str(text: &str, dir: &Path, source: &str) -> Result<Cell> {
        let f: CellFile = toml::from_str(text).map_err(|e| anyhow!("invalid cell file: {e}"))?;
        let mut cell = match &f.urdf {
            None => {
                if f.tip.is_some() {
                    bail!(
                        "key `tip`: only meaningful with `urdf` (the built-in stage's tip is `goniometer`)"
                    );
                }
                let mut c = Cell::default_stage();
                if f.default_bodies == Some(false) {
                    c.bodies.clear();
                    c.allowed.clear();
                }
                c
            }
            Some(u) => {
                if f.default_bodies.is_some() {
                    bail!("key `default_bodies`: only meaningful without `urdf`");
                }
                let path = dir.join(u);
                let robot = Robot::from_urdf_file(&path).map_err(|e| anyhow!("key `urdf`: {e}"))?;
                let tip = f.tip.clone().ok_or_else(|| {
                    anyhow!(
                        "key `tip` is missing: name the URDF link that carries the {}",
                        match f.setup {
                            Some(Setup::MovingSensor) => "sensor",
                            _ => "object",
                        }
                    )
                })?;
                let names: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
                let chain = Chain::new(robot, &tip).map_err(|_| {
                    anyhow!(
                        "key `tip`: link `{tip}` is not in the URDF; its links are {}",
                        names.join(", ")
                    )
                })?;
                if chain.dof() == 0 {
                    bail!("key `tip`: no actuated joint lies between the root and `{tip}`; choose a link the robot moves");
                }
                let dof = chain.dof();
                Cell {
                    name: chain.robot.name.clone(),
                    source: source.into(),
                    setup: Setup::MovingObject,
                    chain,
                    base_in_world: Pose::identity(),
                    mount: Pose::identity(),
                    fixed: Pose::identity(),
                    bodies: Vec::new(),
                    non_occluding_links: Vec::new(),
                    allowed: Vec::new(),
                    clearance: 0.001,
                    settle_time: 0.5,
                    home: vec![0.0; dof],
                }
            }
        };
        cell.source = source.into();
        if let Some(n) = f.name {
            cell.name = n;
        }
        if let Some(s) = f.setup {
            cell.setup = s;
        }
        if f.urdf.is_some() && cell.setup == Setup::MovingObject && f.sensor.is_none() {
            bail!("section [sensor] is missing: a moving-object cell needs the fixed sensor's pose (xyz + rpy_deg, or eye + target + up)");
        }
        if f.urdf.is_none() && cell.setup == Setup::MovingSensor {
            bail!("key `setup`: the built-in stage carries the object; a moving-sensor cell needs `urdf` and `tip`");
        }
        if let Some(c) = f.clearance {
            if !(c.is_finite() && c >= 0.0) {
                bail!("key `clearance`: must be a distance ≥ 0 in metres, got {c}");
            }
            cell.clearance = c;
        }
        if let Some(s) = f.settle_time {
            if !(s.is_finite() && s >= 0.0) {
                bail!("key `settle_time`: must be ≥ 0 seconds, got {s}");
            }
            cell.settle_time = s;
        }
        if let Some(b) = &f.base {
            cell.base_in_world = b.pose("base")?;
        }
        if let Some(m) = &f.mount {
            cell.mount = m.pose("mount")?;
        }
        match cell.setup {
            Setup::MovingObject => {
                if let Some(s) = &f.sensor {
                    cell.fixed = s.pose("sensor")?;
                }
                if f.object.is_some() {
                    bail!(
                        "section [object]: for a moving-object cell the object's place on the tip is [mount]"
                    );
                }
            }
            Setup::MovingSensor => {
                if f.sensor.is_some() {
                    bail!(
                        "section [sensor]: for a moving-sensor cell the sensor's place on the tip is [mount]"
                    );
                }
                cell.fixed = f
                    .object
                    .as_ref()
                    .ok_or_else(|| {
                        anyhow!(
                            "section [object] is missing: where the part stands in the world (xyz + rpy_deg)"
                        )
                    })?
                    .pose("object")?;
            }
        }
        // Joint overrides.
        for (name, jf) in f.joints.iter().flatten() {
            let j = cell.chain.robot.joint_index(name).ok_or_else(|| {
                anyhow!(
                    "joints.{name}: no such joint; the chain's joints are {}",
                    cell.chain.joint_names().join(", ")
                )
            })?;
            let joint = &mut cell.chain.robot.joints[j];
            let angular = joint.kind == JointType::Revolute;
            let pick = |si: Option<f64>, deg: Option<f64>, key: &str| -> Result<Option<f64>> {
                match (si, deg) {
                    (Some(_), Some(_)) => bail!("joints.{name}: give `{key}` or `{key}_deg`, not both"),
                    (Some(v), None) => Ok(Some(v)),
                    (None, Some(d)) if angular => Ok(Some(d.to_radians())),
                    (None, Some(_)) => bail!("joints.{name}: `{key}_deg` is for revolute joints; a prismatic joint takes metres in `{key}`"),
                    (None, None) => Ok(None),
                }
            };
            if let Some(v) = pick(jf.lower, jf.lower_deg, "lower")? {
                joint.limits[0] = v;
            }
            if let Some(v) = pick(jf.upper, jf.upper_deg, "upper")? {
                joint.limits[1] = v;
            }
            if let Some(v) = pick(jf.velocity, jf.velocity_deg, "velocity")? {
                if !(v > 0.0 && v.is_finite()) {
                    bail!("joints.{name}.velocity: must be a positive speed, got {v}");
                }
                joint.velocity = v;
            }
            let [lo, hi] = joint.limits;
            if !(lo.is_finite() && hi.is_finite()) {
                bail!("joints.{name}: limits must be finite numbers");
            }
            if lo > hi {
                bail!("joints.{name}: lower limit {lo} is above upper limit {hi}; swap them");
            }
        }
        // Home configuration.
        let names = cell.chain.joint_names();
        for (map, deg) in [(&f.home, false), (&f.home_deg, true)] {
            for (name, v) in map.iter().flatten() {
                let k = names.iter().position(|n| n == name).ok_or_else(|| {
                    anyhow!(
                        "{}.{name}: no such joint in the chain; its joints are {}",
                        if deg { "home_deg" } else { "home" },
                        names.join(", ")
                    )
                })?;
                cell.home[k] = if deg { v.to_radians() } else { *v };
            }
        }
        if !cell.chain.within_limits(&cell.home) {
            bail!(
                "home: {:?} lies outside the joint limits; move it inside",
                cell.home
            );
        }
        for [a, b] in f.allowed_collisions.iter().flatten() {
            cell.allowed.push((a.clone(), b.clone()));
        }
        for (k, b) in f.body.iter().flatten().enumerate() {
            cell.bodies.push(b.to_body(k, &cell.chain.robot, dir)?);
        }
        for name in f.non_occluding_links.iter().flatten() {
            let l = cell
                .chain
                .robot
                .link_index(name)
                .ok_or_else(|| anyhow!("non_occluding_links: no link `{name}` in the robot"))?;
            cell.non_occluding_links.push(l);
        }
        let known: Vec<String> = cell
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .chain(cell.chain.robot.links.iter().map(|l| l.name.clone()))
            .chain(["object".to_string(), "world".to_string()])
            .collect();
        for (a, b) in &cell.allowed {
            for n in [a, b] {
                if !known.contains(n) {
                    bail!("allowed_collisions: `{n}` is neither a body, a link, `object` nor `world`");
                }
            }
        }
        Ok(cell)
    }

    /// A readable summary of the resolved cell.
    pub fn describe(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "cell: {} ({})", self.name, self.source);
        let _ = writeln!(s, "setup: {:?}", self.setup);
        let _ = writeln!(
            s,
            "robot: {} (tip link `{}`)",
            self.chain.robot.name, self.chain.robot.links[self.chain.tip].name
        );
        let _ = writeln!(s, "joints (base to tip):");
        for (k, &j) in self.chain.active.iter().enumerate() {
            let joint = &self.chain.robot.joints[j];
            let (unit, f) = if joint.kind == JointType::Revolute {
                ("°", 180.0 / std::f64::consts::PI)
            } else {
                (" m", 1.0)
            };
            let _ = writeln!(
                s,
                "  {:<20} {:<9} axis {:>5.2} {:>5.2} {:>5.2}  limits {:>8.3}{unit} … {:>8.3}{unit}  speed {:.3}{unit}/s  home {:.3}{unit}",
                joint.name,
                format!("{:?}", joint.kind).to_lowercase(),
                joint.axis.x,
                joint.axis.y,
                joint.axis.z,
                joint.limits[0] * f,
                joint.limits[1] * f,
                joint.velocity * f,
                self.home[k] * f
            );
        }
        let p = |pose: &Pose| {
            let t = pose.translation.vector;
            let q = crate::geometry::quaternion_wxyz(pose);
            format!(
                "xyz [{:.4}, {:.4}, {:.4}] m, quaternion [w, x, y, z] [{:.4}, {:.4}, {:.4}, {:.4}]",
                t.x, t.y, t.z, q[0], q[1], q[2], q[3]
            )
        };
        let _ = writeln!(s, "base in world: {}", p(&self.base_in_world));
        match self.setup {
            Setup::MovingObject => {
                let _ = writeln!(
                    s,
                    "object mount on tip: {} (part's lowest point centred here)",
                    p(&self.mount)
                );
                let _ = writeln!(s, "sensor in world: {}", p(&self.fixed));
            }
            Setup::MovingSensor => {
                let _ = writeln!(s, "sensor on tip: {}", p(&self.mount));
                let _ = writeln!(
                    s,
                    "object placement in world: {} (part's lowest point centred here)",
                    p(&self.fixed)
                );
            }
        }
        let _ = writeln!(s, "bodies:");
        for b in &self.bodies {
            let at = match b.attach {
                Attach::World => "world".to_string(),
                Attach::Link(l) => self.chain.robot.links[l].name.clone(),
            };
            let _ = writeln!(
                s,
                "  {:<18} on {:<16} {:?} at {}{}",
                b.name,
                at,
                b.geometry,
                p(&b.origin),
                if b.occluder { "" } else { " (not an occluder)" }
            );
        }
        let nlink: usize = self.chain.robot.links.iter().map(|l| l.collision.len()).sum();
        let _ = writeln!(s, "link collision shapes from the robot description: {nlink}");
        let _ = writeln!(s, "allowed contacts: adjacent links, {:?}", self.allowed);
        let _ = writeln!(
            s,
            "clearance: {} m, settle time: {} s",
            self.clearance, self.settle_time
        );
        s
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CellFile {
    name: Option<String>,
    setup: Option<Setup>,
    urdf: Option<PathBuf>,
    tip: Option<String>,
    clearance: Option<f64>,
    settle_time: Option<f64>,
    default_bodies: Option<bool>,
    base: Option<PoseFile>,
    mount: Option<PoseFile>,
    sensor: Option<PoseFile>,
    object: Option<PoseFile>,
    home: Option<BTreeMap<String, f64>>,
    home_deg: Option<BTreeMap<String, f64>>,
    joints: Option<BTreeMap<String, JointFile>>,
    allowed_collisions: Option<Vec<[String; 2]>>,
    non_occluding_links: Option<Vec<String>>,
    body: Option<Vec<BodyFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    xyz: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    eye: Option<[f64; 3]>,
    target: Option<[f64; 3]>,
    up: Option<[f64; 3]>,
}

impl PoseFile {
    fn pose(&self, key: &str) -> Result<Pose> {
        let finite = |v: &[f64; 3], k: &str| -> Result<()> {
            if v.iter().all(|c| c.is_finite()) {
                Ok(())
            } else {
                bail!("[{key}].{k}: values must be finite numbers")
            }
        };
        if let Some(eye) = self.eye {
            if self.xyz.is_some() || self.rpy.is_some() || self.rpy_deg.is_some() {
                bail!("[{key}]: give either eye + target + up or xyz + rpy, not both");
            }
            let target = self
                .target
                .ok_or_else(|| anyhow!("[{key}]: `eye` needs `target`"))?;
            let up = self.up.unwrap_or([0.0, 0.0, 1.0]);
            finite(&eye, "eye")?;
            finite(&target, "target")?;
            return look_at(Point3::from(eye), Point3::from(target), Vector3::from(up))
                .map_err(|e| anyhow!("[{key}]: {e}"));
        }
        if self.target.is_some() || self.up.is_some() {
            bail!("[{key}]: `target` and `up` go with `eye`");
        }
        let xyz = self.xyz.unwrap_or([0.0; 3]);
        finite(&xyz, "xyz")?;
        let rpy = match (self.rpy, self.rpy_deg) {
            (Some(_), Some(_)) => bail!("[{key}]: give `rpy` (radians) or `rpy_deg`, not both"),
            (Some(r), None) => r,
            (None, Some(d)) => d.map(f64::to_radians),
            (None, None) => [0.0; 3],
        };
        finite(&rpy, "rpy")?;
        Ok(xyz_rpy(xyz, rpy))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointFile {
    lower: Option<f64>,
    upper: Option<f64>,
    lower_deg: Option<f64>,
    upper_deg: Option<f64>,
    velocity: Option<f64>,
    velocity_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderFile {
    radius: f64,
    length: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyFile {
    name: String,
    link: Option<String>,
    #[serde(rename = "box")]
    cuboid: Option<[f64; 3]>,
    cylinder: Option<CylinderFile>,
    sphere: Option<f64>,
    mesh: Option<PathBuf>,
    scale: Option<[f64; 3]>,
    xyz: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    occluder: Option<bool>,
}

impl BodyFile {
    fn to_body(&self, k: usize, robot: &Robot, dir: &Path) -> Result<CellBody> {
        let key = format!("body[{k}] (`{}`)", self.name);
        let attach = match self.link.as_deref() {
            None | Some("world") => Attach::World,
            Some(l) => Attach::Link(
                robot
                    .link_index(l)
                    .ok_or_else(|| anyhow!("{key}.link: no link `{l}` in the robot"))?,
            ),
        };
        let shapes = [
            self.cuboid.is_some(),
            self.cylinder.is_some(),
            self.sphere.is_some(),
            self.mesh.is_some(),
        ];
        if shapes.iter().filter(|&&b| b).count() != 1 {
            bail!("{key}: give exactly one shape: box = [x, y, z], cylinder = {{ radius, length }}, sphere = r or mesh = \"file\"");
        }
        let positive = |v: f64, what: &str| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bail!("{key}.{what}: must be a positive length in metres, got {v}")
            }
        };
        let geometry = if let Some(b) = self.cuboid {
            for v in b {
                positive(v, "box")?;
            }
            Geometry::Box {
                size: Vector3::from(b),
            }
        } else if let Some(c) = &self.cylinder {
            positive(c.radius, "cylinder.radius")?;
            positive(c.length, "cylinder.length")?;
            Geometry::Cylinder {
                radius: c.radius,
                length: c.length,
            }
        } else if let Some(r) = self.sphere {
            positive(r, "sphere")?;
            Geometry::Sphere { radius: r }
        } else {
            let m = self.mesh.as_ref().expect("checked above");
            let path = dir.join(m);
            if !path.exists() {
                bail!(
                    "{key}.mesh: {} does not exist (paths are relative to the cell file)",
                    path.display()
                );
            }
            Geometry::Mesh {
                path,
                scale: Vector3::from(self.scale.unwrap_or([1.0; 3])),
            }
        };
        let origin = PoseFile {
            xyz: self.xyz,
            rpy: self.rpy,
            rpy_deg: self.rpy_deg,
            eye: None,
            target: None,
            up: None,
        }
        .pose(&key)?;
        Ok(CellBody {
            name: self.name.clone(),
            attach,
            origin,
            geometry,
            occluder: self.occluder.unwrap_or(true),
        })
    }
}

/// Where a collision body's frame comes from.
#[derive(Clone, Copy, Debug)]
enum Frame {
    World,
    Link(usize),
    Object,
}

/// A cell with a part placed in it: poses, occluders and collisions as functions of `q`.
pub struct CellModel {
    pub cell: Cell,
    /// Moving object: `H_E_O`. Moving sensor: `H_W_O`.
    pub object_mount: Pose,
    collision: CollisionModel,
    /// Per collision body: its frame and the shape's pose in it.
    body_frames: Vec<(Frame, Pose)>,
    /// Occluding shapes: (frame, pose in frame, shape, geometry it was built from).
    occluder_shapes: Vec<(Frame, Pose, Arc<OccluderShape>, Geometry)>,
}

impl std::fmt::Debug for CellModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CellModel({})", self.cell.name)
    }
}

/// A mesh file's vertices (metres, scaled) and triangles.
/// A mesh as vertices and triangles.
type MeshData = (Vec<Point3<f64>>, Vec<[u32; 3]>);

fn load_mesh(path: &Path, scale: &Vector3<f64>) -> Result<MeshData> {
    let s = Surface::load_file(
        path,
        &MeshOptions {
            units: Units::M,
            up: UpAxis::PosZ,
            scale: 1.0,
        },
    )?;
    let v = s
        .vertices
        .iter()
        .map(|p| Point3::new(p.x * scale.x, p.y * scale.y, p.z * scale.z))
        .collect();
    Ok((v, s.triangles.clone()))
}

fn pvec(p: &Point3<f64>) -> PVec {
    PVec::new(p.x as f32, p.y as f32, p.z as f32)
}

/// parry's cylinders run along y; ours (and URDF's) along z.
fn z_to_y() -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    )
}

/// Collision shape (with the extra pose parry needs) and occluder shape of a geometry.
pub fn shapes_of(g: &Geometry) -> Result<(SharedShape, Pose, Arc<OccluderShape>)> {
    Ok(match g {
        Geometry::Box { size } => (
            SharedShape::cuboid(0.5 * size.x as f32, 0.5 * size.y as f32, 0.5 * size.z as f32),
            Pose::identity(),
            Arc::new(OccluderShape::Cuboid {
                half_extents: size * 0.5,
            }),
        ),
        Geometry::Cylinder { radius, length } => (
            SharedShape::cylinder(0.5 * *length as f32, *radius as f32),
            z_to_y(),
            Arc::new(OccluderShape::Cylinder {
                radius: *radius,
                half_height: 0.5 * length,
            }),
        ),
        Geometry::Sphere { radius } => (
            SharedShape::ball(*radius as f32),
            Pose::identity(),
            Arc::new(OccluderShape::Sphere { radius: *radius }),
        ),
        Geometry::Mesh { path, scale } => {
            let (v, t) = load_mesh(path, scale)?;
            let hull =
                SharedShape::convex_hull(&v.iter().map(pvec).collect::<Vec<_>>()).ok_or_else(|| {
                    anyhow!(
                        "{}: cannot build a convex hull of this mesh (flat or degenerate)",
                        path.display()
                    )
                })?;
            let corners: Vec<[Point3<f64>; 3]> = t.iter().map(|tri| tri.map(|i| v[i as usize])).collect();
            (
                hull,
                Pose::identity(),
                Arc::new(OccluderShape::Mesh(TriangleBvh::new(&corners))),
            )
        }
    })
}

impl CellModel {
    /// Places `surface` in the cell: its lowest point centred (bounding-box centre over the
    /// mount's z axis) on the mount (moving object) or on the fixed placement (moving sensor),
    /// and builds the collision model (bodies, link geometry, the part) and the occluders.
    pub fn new(cell: Cell, surface: &Surface) -> Result<CellModel> {
        let c = surface.bbox_center();
        let seat = Pose::translation(-c.x, -c.y, -surface.bbox_min.z);
        let object_mount = match cell.setup {
            Setup::MovingObject => cell.mount * seat,
            Setup::MovingSensor => cell.fixed * seat,
        };
        let robot = &cell.chain.robot;
        let n_links = robot.links.len();
        // Groups: 0 world, 1 + l for link l, 1 + n_links for the part.
        let object_group = 1 + n_links;
        let mut bodies = Vec::new();
        let mut body_frames = Vec::new();
        let mut occluder_shapes = Vec::new();
        let group_of = |f: Frame| match f {
            Frame::World => 0,
            Frame::Link(l) => 1 + l,
            Frame::Object => object_group,
        };
        for (l, link) in robot.links.iter().enumerate() {
            for (k, shape) in link.collision.iter().enumerate() {
                let (s, extra, occ) =
                    shapes_of(&shape.geometry).with_context(|| format!("link `{}`", link.name))?;
                bodies.push(CollisionBody {
                    name: format!("{}#{k}", link.name),
                    group: group_of(Frame::Link(l)),
                    shape: s,
                });
                body_frames.push((Frame::Link(l), shape.origin * extra));
                let on_sensor_tip = cell.setup == Setup::MovingSensor && l == cell.chain.tip;
                if !on_sensor_tip && !cell.non_occluding_links.contains(&l) {
                    occluder_shapes.push((Frame::Link(l), shape.origin, occ, shape.geometry.clone()));
                }
            }
        }
        for b in &cell.bodies {
            let frame = match b.attach {
                Attach::World => Frame::World,
                Attach::Link(l) => Frame::Link(l),
            };
            let (s, extra, occ) = shapes_of(&b.geometry).with_context(|| format!("body `{}`", b.name))?;
            bodies.push(CollisionBody {
                name: b.name.clone(),
                group: group_of(frame),
                shape: s,
            });
            body_frames.push((frame, b.origin * extra));
            if b.occluder {
                occluder_shapes.push((frame, b.origin, occ, b.geometry.clone()));
            }
        }
        let verts: Vec<PVec> = surface.vertices.iter().map(pvec).collect();
        let object_shape = SharedShape::trimesh(verts, surface.triangles.clone()).map_err(|e| {
            anyhow!(
                "{}: cannot build the part's collision mesh ({e:?})",
                surface.source.path
            )
        })?;
        bodies.push(CollisionBody {
            name: "object".into(),
            group: object_group,
            shape: object_shape,
        });
        body_frames.push((Frame::Object, Pose::identity()));

        let mut collision = CollisionModel::new(bodies, cell.clearance);
        // Links joined by a joint may touch; so may the root and the world, and the part and
        // what carries it.
        collision.allow_groups(0, 1 + robot.root);
        for j in &robot.joints {
            collision.allow_groups(1 + j.parent, 1 + j.child);
        }
        match cell.setup {
            Setup::MovingObject => collision.allow_groups(object_group, 1 + cell.chain.tip),
            Setup::MovingSensor => collision.allow_groups(object_group, 0),
        }
        for (a, b) in &cell.allowed {
            let groups_or_bodies = |n: &str| -> (Option<usize>, Option<usize>) {
                if n == "world" {
                    (Some(0), None)
                } else if let Some(l) = robot.link_index(n) {
                    (Some(1 + l), None)
                } else {
                    (None, collision.body_index(n))
                }
            };
            let (ga, ba) = groups_or_bodies(a);
            let (gb, bb) = groups_or_bodies(b);
            let bodies_in = |g: Option<usize>, b: Option<usize>| -> Vec<usize> {
                match (g, b) {
                    (Some(g), _) => (0..collision.bodies.len())
                        .filter(|&i| collision.bodies[i].group == g)
                        .collect(),
                    (None, Some(b)) => vec![b],
                    _ => vec![],
                }
            };
            let (xs, ys) = (bodies_in(ga, ba), bodies_in(gb, bb));
            for &x in &xs {
                for &y in &ys {
                    collision.allow_bodies(x, y);
                }
            }
        }
        Ok(CellModel {
            cell,
            object_mount,
            collision,
            body_frames,
            occluder_shapes,
        })
    }

    pub fn chain(&self) -> &Chain {
        &self.cell.chain
    }

    /// `H_W_O(q)`.
    pub fn object_in_world(&self, q: &[f64]) -> Pose {
        match self.cell.setup {
            Setup::MovingObject => self.cell.base_in_world * self.cell.chain.tip_pose(q) * self.object_mount,
            Setup::MovingSensor => self.object_mount,
        }
    }

    /// `H_W_C(q)`.
    pub fn camera_in_world(&self, q: &[f64]) -> Pose {
        match self.cell.setup {
            Setup::MovingObject => self.cell.fixed,
            Setup::MovingSensor => self.cell.base_in_world * self.cell.chain.tip_pose(q) * self.cell.mount,
        }
    }

    /// `H_O_C(q) = H_W_O⁻¹ · H_W_C`: the camera in the object frame.
    pub fn camera_in_object(&self, q: &[f64]) -> Pose {
        self.object_in_world(q).inverse() * self.camera_in_world(q)
    }

    fn frame_poses(&self, q: &[f64]) -> (Vec<Pose>, Pose) {
        let links: Vec<Pose> = self
            .cell
            .chain
            .link_poses(q)
            .iter()
            .map(|p| self.cell.base_in_world * p)
            .collect();
        (links, self.object_in_world(q))
    }

    fn frame_pose(f: Frame, links: &[Pose], object: &Pose) -> Pose {
        match f {
            Frame::World => Pose::identity(),
            Frame::Link(l) => links[l],
            Frame::Object => *object,
        }
    }

    /// The cell's occluders placed in the object frame at configuration `q`.
    pub fn occluders(&self, q: &[f64]) -> Vec<Occluder> {
        let (links, object) = self.frame_poses(q);
        let to_object = object.inverse();
        self.occluder_shapes
            .iter()
            .map(|(f, origin, shape, _)| {
                Occluder::new(
                    shape.clone(),
                    to_object * Self::frame_pose(*f, &links, &object) * origin,
                )
            })
            .collect()
    }

    /// The occluders at `q` as geometry descriptions with their poses in the object frame,
    /// so that a plan's coverage can be re-checked from the plan file alone.
    pub fn placed_occluder_geometry(&self, q: &[f64]) -> Vec<(Geometry, Pose)> {
        let (links, object) = self.frame_poses(q);
        let to_object = object.inverse();
        self.occluder_shapes
            .iter()
            .map(|(f, origin, _, g)| {
                (
                    g.clone(),
                    to_object * Self::frame_pose(*f, &links, &object) * origin,
                )
            })
            .collect()
    }

    /// The first pair of bodies closer than the clearance at `q`, by name.
    pub fn collision(&self, q: &[f64]) -> Option<(String, String)> {
        let (links, object) = self.frame_poses(q);
        let poses: Vec<Pose> = self
            .body_frames
            .iter()
            .map(|(f, origin)| Self::frame_pose(*f, &links, &object) * origin)
            .collect();
        self.collision.first_collision(&poses).map(|(a, b)| {
            (
                self.collision.bodies[a].name.clone(),
                self.collision.bodies[b].name.clone(),
            )
        })
    }

    /// Joint speeds per variable.
    pub fn velocities(&self) -> Vec<f64> {
        self.cell.chain.velocities()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::MeshInput;

    fn gear() -> Surface {
        Surface::load(&MeshInput::Example("gear".into()), &MeshOptions::default()).unwrap()
    }

    fn assert_pose(a: &Pose, b: &Pose, tol: f64) {
        let d = (a.to_homogeneous() - b.to_homogeneous()).abs().max();
        assert!(d < tol, "poses differ by {d}:\n{a}\n{b}");
    }

    #[test]
    fn default_stage_fk_by_hand() {
        let cell = Cell::default_stage();
        let chain = &cell.chain;
        assert_eq!(
            chain.joint_names(),
            ["linear_y", "rotary_yaw", "goniometer_pitch"]
        );
        // q = 0: the goniometer frame sits 0.10 m up the rotary axis.
        assert_pose(
            &chain.tip_pose(&[0.0, 0.0, 0.0]),
            &Pose::translation(0.0, 0.0, 0.10),
            1e-15,
        );
        // Linear 0.05 m: everything moves along +y.
        assert_pose(
            &chain.tip_pose(&[0.05, 0.0, 0.0]),
            &Pose::translation(0.0, 0.05, 0.10),
            1e-15,
        );
        // Yaw 90°: the pitch axis (x) turns to +y; the frame's x → y, y → −x.
        let h = chain.tip_pose(&[0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        let expect = nalgebra::Matrix4::new(
            0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
        // Pitch 30° about x at (0, 0, 0.1) with linear 0.02: y → (0, c, s), z → (0, −s, c).
        let (s, c) = (0.5, 3f64.sqrt() / 2.0);
        let h = chain.tip_pose(&[0.02, 0.0, 30f64.to_radians()]);
        let expect = nalgebra::Matrix4::new(
            1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.02, 0.0, s, c, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
        // Yaw 90° then pitch 30°: pitch axis is world +y; z → (s, 0, c) ... x = (0,1,0),
        // y = Rz(90)·(0, c, s) = (−c, 0, s), z = Rz(90)·(0, −s, c) = (s, 0, c).
        let h = chain.tip_pose(&[0.0, std::f64::consts::FRAC_PI_2, 30f64.to_radians()]);
        let expect = nalgebra::Matrix4::new(
            0.0, -c, s, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, s, c, 0.10, 0.0, 0.0, 0.0, 1.0,
        );
        assert!((h.to_homogeneous() - expect).abs().max() < 1e-15);
    }

    #[test]
    fn default_sensor_pose_and_object_mount() {
        let model = CellModel::new(Cell::default_stage(), &gear()).unwrap();
        let c = model.camera_in_world(&[0.0; 3]);
        assert!((c.translation.vector - Vector3::new(0.0, -0.525, 0.15)).norm() < 1e-15);
        let r = c.rotation.to_rotation_matrix();
        assert!((r * Vector3::z() - Vector3::y()).norm() < 1e-15, "looks along +y");
        assert!(
            (r * Vector3::y() - Vector3::z()).norm() < 1e-15,
            "image up is world +z"
        );
        assert!(
            (r * Vector3::x() + Vector3::x()).norm() < 1e-15,
            "camera x is world −x"
        );
        // The part's lowest point sits at z = 0.10 on the post, centred over the axis.
        let o = model.object_in_world(&[0.0; 3]);
        let s = gear();
        let low = o * Point3::new(s.bbox_center().x, s.bbox_center().y, s.bbox_min.z);
        assert!((low - Point3::new(0.0, 0.0, 0.10)).norm() < 1e-12);
    }

    #[test]
    fn swinging_into_the_housing_collides() {
        // A long bar (0.6 m along y) on the stage: at yaw 0 it reaches y = −0.3 … not the
        // housing (front face at y = −0.525); moved by linear −0.1 and made longer, it does.
        let raw = crate::parts::parallelepiped(40.0, 1000.0, 40.0);
        let bar = Surface::from_raw(raw, &MeshOptions::default(), "bar".into(), String::new()).unwrap();
        let model = CellModel::new(Cell::default_stage(), &bar).unwrap();
        // Along y, the bar's half-length 0.5 m plus the carriage's −0.1 m reaches y = −0.6,
        // inside the housing (y ∈ [−0.695, −0.525], z ∈ [0.105, 0.195]; the bar spans z 0.10–0.14).
        let hit = model.collision(&[-0.1, 0.0, 0.0]);
        assert!(hit.is_some());
        let (a, b) = hit.unwrap();
        assert!(
            [a.as_str(), b.as_str()].contains(&"sensor_housing")
                && [a.as_str(), b.as_str()].contains(&"object"),
            "{a} {b}"
        );
        // Turned 90° the bar lies along x: free.
        assert_eq!(model.collision(&[-0.1, std::f64::consts::FRAC_PI_2, 0.0]), None);
        // The gear at home is free, and its seat on the post is allowed.
        let g = CellModel::new(Cell::default_stage(), &gear()).unwrap();
        assert_eq!(g.collision(&[0.0; 3]), None);
    }

    #[test]
    fn cell_files_errors_name_the_key() {
        let dir = Path::new(".");
        let e = Cell::from_toml_str("clearence = 0.002\n", dir, "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("clearence") && e.contains("line 1"), "{e}");
        let e = Cell::from_toml_str("[joints.linear_y]\nlower = 0.2\nupper = 0.1\n", dir, "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("joints.linear_y") && e.contains("swap"), "{e}");
        let e = Cell::from_toml_str("[joints.elbow]\nlower = 0.0\n", dir, "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("joints.elbow: no such joint"), "{e}");
        let e = Cell::from_toml_str(
            "urdf = \"nope.urdf\"\ntip = \"x\"\n[sensor]\nxyz=[0,0,0]\n",
            dir,
            "c.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("key `urdf`") && e.contains("cannot read"), "{e}");
        let e = Cell::from_toml_str(
            "[joints.goniometer_pitch]\nlower_deg = -45\nupper_deg = 45\nvelocity = 0.5\n",
            dir,
            "c",
        )
        .unwrap();
        assert!((e.chain.limits()[2][1] - 45f64.to_radians()).abs() < 1e-15);
        let e = Cell::from_toml_str("[[body]]\nname = \"plate\"\nbox = [0.1, 0.1, -0.01]\n", dir, "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("body[0]") && e.contains("positive"), "{e}");
        let e = Cell::from_toml_str("allowed_collisions = [[\"object\", \"ghost\"]]\n", dir, "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("ghost"), "{e}");
        let e = Cell::from_toml_str("[home]\nlinear_y = 0.5\n", dir, "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside the joint limits"), "{e}");
    }

    #[test]
    fn urdf_cell_with_missing_tip_and_parent() {
        let dir = tempfile::tempdir().unwrap();
        let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
          <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;
        std::fs::write(dir.path().join("r.urdf"), urdf).unwrap();
        let base = "urdf = \"r.urdf\"\n[sensor]\neye = [0, -0.5, 0]\ntarget = [0, 0, 0]\n";
        let e = Cell::from_toml_str(base, dir.path(), "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`tip` is missing"), "{e}");
        let e = Cell::from_toml_str(&format!("tip = \"zz\"\n{base}"), dir.path(), "c")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("link `zz` is not in the URDF") && e.contains("a, b"),
            "{e}"
        );
        let ok = Cell::from_toml_str(&format!("tip = \"b\"\n{base}"), dir.path(), "c").unwrap();
        assert_eq!(ok.chain.dof(), 1);
        let bad = urdf.replace(r#"<parent link="a"/>"#, r#"<parent link="q"/>"#);
        std::fs::write(dir.path().join("r.urdf"), bad).unwrap();
        let e = Cell::from_toml_str(&format!("tip = \"b\"\n{base}"), dir.path(), "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("parent link `q` is not defined"), "{e}");
    }
}
