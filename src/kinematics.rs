//! Kinematic chains (DESIGN.md §5, eqs. 1–3): fixed, revolute and prismatic joints with URDF
//! semantics, joint limits and velocities, forward kinematics of every link frame, URDF import,
//! and the least-squares inverse kinematics used for inspection poses.
//!
//! A [`Robot`] is the whole tree of links and joints. A [`Chain`] is the path from the root to
//! one tip link (the link that carries the object or the sensor): its actuated joints are the
//! planner's variables `q`, in root-to-tip order. Actuated joints off that path stay at zero.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::geometry::Pose;

/// The motion a joint allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    Fixed,
    Revolute,
    Prismatic,
}

/// One joint: `H_parent_child(q) = origin · motion(q)` (URDF semantics).
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    pub parent: usize,
    pub child: usize,
    /// The child frame at q = 0, in the parent link frame.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// `[lower, upper]`, metres or radians.
    pub limits: [f64; 2],
    /// Maximum speed, m/s or rad/s.
    pub velocity: f64,
}

impl Joint {
    /// `H_parent_child` at joint value `q`.
    pub fn transform(&self, q: f64) -> Pose {
        match self.kind {
            JointType::Fixed => self.origin,
            JointType::Revolute => self.origin * UnitQuaternion::from_axis_angle(&self.axis, q),
            JointType::Prismatic => self.origin * Translation3::from(self.axis.into_inner() * q),
        }
    }
}

/// Collision geometry of a link, in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Full extents x × y × z, centred on the origin.
    Box {
        size: Vector3<f64>,
    },
    /// About the z axis, centred on the origin.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// A mesh file (resolved path) and per-axis scale.
    Mesh {
        path: PathBuf,
        scale: Vector3<f64>,
    },
}

/// A piece of a link's collision geometry.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub geometry: Geometry,
    /// Shape frame in the link frame.
    pub origin: Pose,
}

#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    pub collision: Vec<LinkShape>,
}

/// A robot as a tree of links and joints; `joints` are ordered parent before child.
#[derive(Clone, Debug)]
pub struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub root: usize,
    /// The joint whose child each link is (None for the root).
    pub parent_joint: Vec<Option<usize>>,
}

/// A robot description that cannot be used, with where and how to fix it.
#[derive(Debug, thiserror::Error)]
#[error("{source_name}: {problem}")]
pub struct RobotError {
    pub source_name: String,
    pub problem: String,
}

impl Robot {
    /// Builds a robot from links and joints (in any order), checking the tree.
    pub fn new(name: &str, links: Vec<Link>, joints: Vec<Joint>) -> Result<Robot, String> {
        let n = links.len();
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        for (j, joint) in joints.iter().enumerate() {
            if let Some(other) = parent_joint[joint.child] {
                return Err(format!(
                    "link `{}` is the child of two joints (`{}` and `{}`); a robot must be a tree",
                    links[joint.child].name, joints[other].name, joint.name
                ));
            }
            parent_joint[joint.child] = Some(j);
            if joint.limits[0] > joint.limits[1] {
                return Err(format!(
                    "joint `{}`: lower limit {} is above upper limit {}; swap them",
                    joint.name, joint.limits[0], joint.limits[1]
                ));
            }
            if !(joint.limits.iter().all(|v| v.is_finite())) {
                return Err(format!("joint `{}`: limits must be finite numbers", joint.name));
            }
        }
        let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(format!(
                "a robot needs exactly one root link (a link that is no joint's child), found {}: {}",
                roots.len(),
                names.join(", ")
            ));
        }
        let root = roots[0];
        // Order joints parent before child (breadth first from the root); detects cycles.
        let mut order = Vec::with_capacity(joints.len());
        let mut frontier = vec![root];
        while let Some(l) = frontier.pop() {
            for (j, joint) in joints.iter().enumerate() {
                if joint.parent == l {
                    order.push(j);
                    frontier.push(joint.child);
                }
            }
            if order.len() > joints.len() {
                return Err("the joints form a cycle".into());
            }
        }
        if order.len() != joints.len() {
            return Err("some joints are not connected to the root link (a cycle or a detached part)".into());
        }
        let mut remap = vec![0; joints.len()];
        for (new, &old) in order.iter().enumerate() {
            remap[old] = new;
        }
        let joints: Vec<Joint> = order.iter().map(|&j| joints[j].clone()).collect();
        let parent_joint = parent_joint.iter().map(|p| p.map(|j| remap[j])).collect();
        Ok(Robot {
            name: name.into(),
            links,
            joints,
            root,
            parent_joint,
        })
    }

    /// Reads a URDF file; mesh paths are resolved relative to the file's folder.
    pub fn from_urdf_file(path: &Path) -> Result<Robot, RobotError> {
        let err = |problem: String| RobotError {
            source_name: path.display().to_string(),
            problem,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read the URDF ({e})")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Robot::from_urdf_str(&text, dir).map_err(err)
    }

    /// Parses URDF text; `base_dir` resolves relative mesh paths.
    pub fn from_urdf_str(text: &str, base_dir: &Path) -> Result<Robot, String> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| format!("invalid URDF: {e}"))?;
        let index: HashMap<&str, usize> = urdf
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let pose = |p: &urdf_rs::Pose| -> Pose {
            Pose::from_parts(
                Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
                UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
            )
        };
        let mut links = Vec::new();
        for l in &urdf.links {
            let mut collision = Vec::new();
            for c in &l.collision {
                let geometry = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => Geometry::Box {
                        size: Vector3::new(size[0], size[1], size[2]),
                    },
                    urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Capsule { radius, length } => {
                        // A capsule's cylinder part plus caps fit in a cylinder of the full length.
                        Geometry::Cylinder {
                            radius: *radius,
                            length: length + 2.0 * radius,
                        }
                    }
                    urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        let f = filename.strip_prefix("file://").unwrap_or(filename);
                        if f.starts_with("package://") {
                            return Err(format!(
                                "link `{}`: mesh `{filename}` uses a ROS package path; rewrite it relative to the URDF file",
                                l.name
                            ));
                        }
                        let path = if Path::new(f).is_absolute() {
                            PathBuf::from(f)
                        } else {
                            base_dir.join(f)
                        };
                        if !path.exists() {
                            return Err(format!(
                                "link `{}`: mesh file {} does not exist (paths are relative to the URDF's folder)",
                                l.name,
                                path.display()
                            ));
                        }
                        let s = scale
                            .as_ref()
                            .map(|s| Vector3::new(s[0], s[1], s[2]))
                            .unwrap_or(Vector3::repeat(1.0));
                        Geometry::Mesh { path, scale: s }
                    }
                };
                collision.push(LinkShape {
                    geometry,
                    origin: pose(&c.origin),
                });
            }
            links.push(Link {
                name: l.name.clone(),
                collision,
            });
        }
        let mut joints = Vec::new();
        for j in &urdf.joints {
            let find = |name: &str, role: &str| {
                index.get(name).copied().ok_or_else(|| {
                    format!(
                        "joint `{}`: {role} link `{name}` is not defined; add a <link name=\"{name}\"/>",
                        j.name
                    )
                })
            };
            let parent = find(&j.parent.link, "parent")?;
            let child = find(&j.child.link, "child")?;
            let (kind, limits) = match j.joint_type {
                urdf_rs::JointType::Fixed => (JointType::Fixed, [0.0, 0.0]),
                urdf_rs::JointType::Revolute => (JointType::Revolute, [j.limit.lower, j.limit.upper]),
                urdf_rs::JointType::Continuous => {
                    (JointType::Revolute, [-std::f64::consts::PI, std::f64::consts::PI])
                }
                urdf_rs::JointType::Prismatic => (JointType::Prismatic, [j.limit.lower, j.limit.upper]),
                ref other => {
                    return Err(format!(
                        "joint `{}`: type {other:?} is not supported; use fixed, revolute, continuous or prismatic",
                        j.name
                    ))
                }
            };
            let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            if kind != JointType::Fixed && a.norm() <= 1e-9 {
                return Err(format!("joint `{}`: the axis must not be zero", j.name));
            }
            let axis = if a.norm() > 1e-9 {
                Unit::new_normalize(a)
            } else {
                Vector3::x_axis()
            };
            let velocity = if j.limit.velocity > 0.0 {
                j.limit.velocity
            } else {
                1.0
            };
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent,
                child,
                origin: pose(&j.origin),
                axis,
                limits,
                velocity,
            });
        }
        Robot::new(&urdf.name, links, joints)
    }

    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Joints from the root to `link`, in root-to-tip order.
    pub fn path_to(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.parent_joint[l] {
            path.push(j);
            l = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// `H_root_link` for every link, given a value for every joint (fixed ones ignored).
    pub fn link_poses(&self, joint_values: &[f64]) -> Vec<Pose> {
        let mut poses = vec![Pose::identity(); self.links.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            poses[joint.child] = poses[joint.parent] * joint.transform(joint_values[j]);
        }
        poses
    }
}

/// The planner's view of a robot: the actuated joints from the root to one tip link.
#[derive(Clone, Debug)]
pub struct Chain {
    pub robot: Robot,
    pub tip: usize,
    /// Indices into `robot.joints` of the actuated joints on the root→tip path.
    pub active: Vec<usize>,
    path: Vec<usize>,
}

impl Chain {
    /// The chain to the link named `tip`.
    pub fn new(robot: Robot, tip: &str) -> Result<Chain, String> {
        let t = robot
            .link_index(tip)
            .ok_or_else(|| format!("link `{tip}` is not in robot `{}`", robot.name))?;
        let path = robot.path_to(t);
        let active: Vec<usize> = path
            .iter()
            .copied()
            .filter(|&j| robot.joints[j].kind != JointType::Fixed)
            .collect();
        Ok(Chain {
            robot,
            tip: t,
            active,
            path,
        })
    }

    /// Number of variables.
    pub fn dof(&self) -> usize {
        self.active.len()
    }

    pub fn joint_names(&self) -> Vec<String> {
        self.active
            .iter()
            .map(|&j| self.robot.joints[j].name.clone())
            .collect()
    }

    /// `[q_lo, q_hi]` per variable.
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.active.iter().map(|&j| self.robot.joints[j].limits).collect()
    }

    pub fn velocities(&self) -> Vec<f64> {
        self.active
            .iter()
            .map(|&j| self.robot.joints[j].velocity)
            .collect()
    }

    /// True when every value lies inside its limits (to 1e-9).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(self.limits())
            .all(|(v, [lo, hi])| *v >= lo - 1e-9 && *v <= hi + 1e-9)
    }

    /// The box projection `clamp(q, q_lo, q_hi)`.
    pub fn clamp(&self, q: &[f64]) -> Vec<f64> {
        q.iter()
            .zip(self.limits())
            .map(|(v, [lo, hi])| v.clamp(lo, hi))
            .collect()
    }

    /// A value for every robot joint: `q` on the active joints, zero elsewhere.
    pub fn full_values(&self, q: &[f64]) -> Vec<f64> {
        let mut all = vec![0.0; self.robot.joints.len()];
        for (k, &j) in self.active.iter().enumerate() {
            all[j] = q[k];
        }
        all
    }

    /// `h(q)`: the tip link in the robot's root frame (eqs. 1–3).
    pub fn tip_pose(&self, q: &[f64]) -> Pose {
        let mut k = 0;
        let mut h = Pose::identity();
        for &j in &self.path {
            let joint = &self.robot.joints[j];
            let v = if joint.kind == JointType::Fixed {
                0.0
            } else {
                k += 1;
                q[k - 1]
            };
            h *= joint.transform(v);
        }
        h
    }

    /// Every link frame in the root frame.
    pub fn link_poses(&self, q: &[f64]) -> Vec<Pose> {
        self.robot.link_poses(&self.full_values(q))
    }
}

/// Options of the Levenberg–Marquardt fit.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Stop when the cost falls below this.
    pub cost_tolerance: f64,
    /// Stop when a step changes no variable by more than this.
    pub step_tolerance: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 200,
            cost_tolerance: 1e-20,
            step_tolerance: 1e-13,
        }
    }
}

/// Minimises `½‖r(q)‖²` by Levenberg–Marquardt from `start`, with a forward-difference
/// Jacobian; where `bounds` is given, each step is projected onto the box (projected LM), so
/// every iterate stays inside it. Deterministic. Returns `(q, cost)`.
///
/// Written here rather than taken from the `levenberg-marquardt` crate because the bounded
/// variant (projection after every step) is what the feasibility check needs, and the crate
/// has no bounds; the cost is a handful of residuals over ≤ 10 variables.
pub fn levenberg_marquardt(
    residuals: &dyn Fn(&[f64]) -> DVector<f64>,
    start: &[f64],
    bounds: Option<&[[f64; 2]]>,
    options: &LmOptions,
) -> (Vec<f64>, f64) {
    let n = start.len();
    let project = |q: &mut [f64]| {
        if let Some(b) = bounds {
            for (v, [lo, hi]) in q.iter_mut().zip(b) {
                *v = v.clamp(*lo, *hi);
            }
        }
    };
    let mut q = start.to_vec();
    project(&mut q);
    let mut r = residuals(&q);
    let mut cost = 0.5 * r.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..options.max_iterations {
        if cost < options.cost_tolerance {
            break;
        }
        // Forward-difference Jacobian; the step goes inward at an upper bound so the probe
        // stays inside the box.
        let mut jac = DMatrix::zeros(r.len(), n);
        for k in 0..n {
            let h = 1e-7 * (1.0 + q[k].abs());
            let mut qk = q.clone();
            let at_upper = bounds.is_some_and(|b| qk[k] + h > b[k][1]);
            let step = if at_upper { -h } else { h };
            qk[k] += step;
            let rk = residuals(&qk);
            jac.set_column(k, &((rk - &r) / step));
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[(k, k)] += lambda * (jtj[(k, k)] + 1e-12);
            }
            let Some(delta) = a.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let mut cand: Vec<f64> = q.iter().zip(delta.iter()).map(|(a, b)| a + b).collect();
            project(&mut cand);
            let rc = residuals(&cand);
            let cc = 0.5 * rc.norm_squared();
            if cc < cost {
                let moved = cand
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                q = cand;
                r = rc;
                cost = cc;
                lambda = (lambda * 0.3).max(1e-12);
                improved = moved > options.step_tolerance;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (q, cost)
}

/// What an inspection pose must achieve (DESIGN.md §5): look along `heading` at `point`
/// (object frame) from `standoff` metres; roll about the optical axis is free.
#[derive(Clone, Copy, Debug)]
pub struct ViewTarget {
    pub point: nalgebra::Point3<f64>,
    pub heading: Unit<Vector3<f64>>,
    pub standoff: f64,
}

impl ViewTarget {
    /// The target of a camera pose: its axis, and the point `standoff` ahead on it.
    pub fn of_pose(camera_in_object: &Pose, standoff: f64) -> ViewTarget {
        let z = camera_in_object.rotation * Vector3::z_axis();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        ViewTarget {
            point: c + z.into_inner() * standoff,
            heading: z,
            standoff,
        }
    }

    /// The seven residuals of the inspection IK: the viewing-direction error weighted by the
    /// standoff (3, ≈ radians × metres), the point's offset from the achieved optical axis
    /// (3, metres) and its depth error against the standoff (1, metres).
    pub fn residuals(&self, camera_in_object: &Pose) -> [f64; 7] {
        let z = camera_in_object.rotation * Vector3::z();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        let v = self.point - c;
        let depth = v.dot(&z);
        let off = v - z * depth;
        let dir = (z - self.heading.into_inner()) * self.standoff;
        [dir.x, dir.y, dir.z, off.x, off.y, off.z, depth - self.standoff]
    }
}

/// An IK solution for a [`ViewTarget`].
#[derive(Clone, Debug, Serialize)]
pub struct ViewFit {
    pub q: Vec<f64>,
    /// `½‖r‖²` of the residuals above.
    pub cost: f64,
    /// Angle between the achieved and the wanted viewing direction, radians.
    pub direction_error: f64,
    /// Distance of the target point from the achieved optical axis, metres.
    pub axis_offset: f64,
    /// Achieved depth of the target point minus the standoff, metres.
    pub depth_error: f64,
    /// Achieved camera centre minus the wanted one (`point − standoff·heading`), metres.
    pub position_error: f64,
}

impl ViewFit {
    pub fn evaluate(q: Vec<f64>, camera_in_object: &Pose, target: &ViewTarget) -> ViewFit {
        let r = target.residuals(camera_in_object);
        let z = camera_in_object.rotation * Vector3::z();
        let c = nalgebra::Point3::from(camera_in_object.translation.vector);
        let wanted = target.point - target.heading.into_inner() * target.standoff;
        ViewFit {
            q,
            cost: 0.5 * r.iter().map(|x| x * x).sum::<f64>(),
            direction_error: crate::geometry::angle_between(&z, &target.heading),
            axis_offset: (r[3] * r[3] + r[4] * r[4] + r[5] * r[5]).sqrt(),
            depth_error: r[6],
            position_error: (c - wanted).norm(),
        }
    }
}

/// Deterministic IK seeds: the given extra seeds (e.g. home), the limit-box centre, its
/// corners (all of them up to 4 DOF, else 16 chosen by a seeded generator), and `random`
/// seeded points in the box.
pub fn ik_seeds(limits: &[[f64; 2]], extra: &[Vec<f64>], random: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::{Rng, SeedableRng};
    let n = limits.len();
    let mut seeds: Vec<Vec<f64>> = extra.to_vec();
    seeds.push(limits.iter().map(|[lo, hi]| 0.5 * (lo + hi)).collect());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    // Corners pulled 10 % inward: a seed exactly on a bound has a one-sided Jacobian.
    let corner = |bits: u64| -> Vec<f64> {
        (0..n)
            .map(|k| {
                let [lo, hi] = limits[k];
                let t = if bits >> k & 1 == 1 { 0.9 } else { 0.1 };
                lo + t * (hi - lo)
            })
            .collect()
    };
    if n <= 4 {
        for bits in 0..(1u64 << n) {
            seeds.push(corner(bits));
        }
    } else {
        for _ in 0..16 {
            seeds.push(corner(rng.random::<u64>()));
        }
    }
    for _ in 0..random {
        seeds.push(
            limits
                .iter()
                .map(|[lo, hi]| if hi > lo { rng.random_range(*lo..*hi) } else { *lo })
                .collect(),
        );
    }
    seeds
}

/// Fits `q` so that `camera_in_object(q)` achieves `target`, by Levenberg–Marquardt from each
/// seed; `bounds` keeps every iterate inside the limits. Returns one fit per seed, best
/// (lowest cost) first, ties broken by seed order.
pub fn fit_view(
    camera_in_object: &dyn Fn(&[f64]) -> Pose,
    target: &ViewTarget,
    seeds: &[Vec<f64>],
    bounds: Option<&[[f64; 2]]>,
) -> Vec<ViewFit> {
    let res = |q: &[f64]| DVector::from_row_slice(&target.residuals(&camera_in_object(q)));
    let mut fits: Vec<ViewFit> = seeds
        .iter()
        .map(|s| {
            let (q, _) = levenberg_marquardt(&res, s, bounds, &LmOptions::default());
            let pose = camera_in_object(&q);
            ViewFit::evaluate(q, &pose, target)
        })
        .collect();
    fits.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    fits
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared(rel: &str) -> Option<PathBuf> {
        crate::bench::shared_path(rel)
    }

    #[test]
    fn ur5_tool0_at_zero_matches_reference() {
        let Some(p) = shared("robots/ur5/ur5.urdf") else {
            eprintln!("skipped: ../shared/robots/ur5 is absent");
            return;
        };
        let robot = Robot::from_urdf_file(&p).unwrap();
        let chain = Chain::new(robot, "tool0").unwrap();
        assert_eq!(chain.dof(), 6);
        let h = chain.tip_pose(&[0.0; 6]);
        let t = h.translation.vector;
        assert!((t - Vector3::new(0.817, 0.191, -0.006)).norm() < 1e-3, "{t:?}");
        // The base → tool0 chain of link poses agrees with the tip pose.
        let all = chain.link_poses(&[0.1, -0.5, 0.7, 0.2, 0.3, -0.4]);
        let tip = chain.tip_pose(&[0.1, -0.5, 0.7, 0.2, 0.3, -0.4]);
        assert!(
            (all[chain.tip].to_homogeneous() - tip.to_homogeneous())
                .abs()
                .max()
                < 1e-12
        );
    }

    #[test]
    fn xbc_stage_from_urdf() {
        let Some(p) = shared("robots/synthetic_stage/xbc_stage.urdf") else {
            eprintln!("skipped: ../shared/robots/synthetic_stage is absent");
            return;
        };
        let robot = Robot::from_urdf_file(&p).unwrap();
        let chain = Chain::new(robot, "part_mount").unwrap();
        assert_eq!(chain.joint_names(), ["x_axis", "tilt_b", "rot_c"]);
        // part_mount is 0.40 m above the floor at q = 0, on the tilt axis: tilting moves
        // nothing, the linear axis moves it along x.
        let h = chain.tip_pose(&[0.0, 0.0, 0.0]);
        assert!((h.translation.vector - Vector3::new(0.0, 0.0, 0.4)).norm() < 1e-12);
        let h = chain.tip_pose(&[0.2, 0.5, 1.0]);
        assert!((h.translation.vector - Vector3::new(0.2, 0.0, 0.4)).norm() < 1e-12);
        // Tilt b about y then c about the tilted z: the mount's z axis is (sin b, 0, cos b).
        let z = h.rotation * Vector3::z();
        assert!((z - Vector3::new(0.5f64.sin(), 0.0, 0.5f64.cos())).norm() < 1e-12);
        // The file states ±0.785398 rad (±45°).
        let [lo, hi] = chain.limits()[1];
        assert!((lo + 45f64.to_radians()).abs() < 1e-6 && (hi - 45f64.to_radians()).abs() < 1e-6);
    }

    const TWO_LINKS: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="LO" upper="HI" velocity="1" effort="1"/></joint></robot>"#;

    #[test]
    fn malformed_urdfs_give_clear_errors() {
        let dir = Path::new(".");
        let lohi = TWO_LINKS.replace("LO", "1").replace("HI", "-1");
        let e = Robot::from_urdf_str(&lohi, dir).unwrap_err();
        assert!(e.contains("lower limit") && e.contains("`j`"), "{e}");
        let missing = TWO_LINKS
            .replace("LO", "-1")
            .replace("HI", "1")
            .replace(r#"<link name="b"/>"#, "");
        let e = Robot::from_urdf_str(&missing, dir).unwrap_err();
        assert!(e.contains("child link `b` is not defined"), "{e}");
        let bad_type = TWO_LINKS
            .replace("LO", "-1")
            .replace("HI", "1")
            .replace("revolute", "planar");
        let e = Robot::from_urdf_str(&bad_type, dir).unwrap_err();
        assert!(e.contains("not supported"), "{e}");
        let unknown = TWO_LINKS
            .replace("LO", "-1")
            .replace("HI", "1")
            .replace("revolute", "twisty");
        assert!(Robot::from_urdf_str(&unknown, dir).is_err());
        let e = Robot::from_urdf_str("<robot", dir).unwrap_err();
        assert!(e.contains("invalid URDF"), "{e}");
        let mesh = r#"<robot name="r"><link name="a"><collision><geometry><mesh filename="nope.stl"/></geometry></collision></link></robot>"#;
        let e = Robot::from_urdf_str(mesh, dir).unwrap_err();
        assert!(e.contains("does not exist"), "{e}");
    }

    #[test]
    fn lm_solves_a_bounded_quadratic() {
        // r(q) = q − (2, −3): unbounded optimum at (2, −3); in [0,1]² the projection (1, 0).
        let res = |q: &[f64]| DVector::from_vec(vec![q[0] - 2.0, q[1] + 3.0]);
        let (q, c) = levenberg_marquardt(&res, &[0.5, 0.5], None, &LmOptions::default());
        assert!((q[0] - 2.0).abs() < 1e-8 && (q[1] + 3.0).abs() < 1e-8 && c < 1e-15);
        let (q, _) = levenberg_marquardt(
            &res,
            &[0.5, 0.5],
            Some(&[[0.0, 1.0], [0.0, 1.0]]),
            &LmOptions::default(),
        );
        assert!((q[0] - 1.0).abs() < 1e-12 && q[1].abs() < 1e-12, "{q:?}");
    }

    #[test]
    fn ur5_ik_round_trip() {
        use rand::{Rng, SeedableRng};
        let Some(p) = shared("robots/ur5/ur5.urdf") else {
            eprintln!("skipped: ../shared/robots/ur5 is absent");
            return;
        };
        let chain = Chain::new(Robot::from_urdf_file(&p).unwrap(), "tool0").unwrap();
        // The camera is tool0 itself here; 6 DOF give the full freedom (roll is free anyway).
        let fk = |q: &[f64]| chain.tip_pose(q);
        let limits = chain.limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut solved = 0;
        for trial in 0..10 {
            let q: Vec<f64> = (0..6).map(|_| rng.random_range(-1.5..1.5)).collect();
            let pose = fk(&q);
            let target = ViewTarget::of_pose(&pose, 0.4);
            let seeds = ik_seeds(&limits, &[vec![0.0, -1.57, 1.57, -1.57, -1.57, 0.0]], 16, trial);
            let best = &fit_view(&fk, &target, &seeds, Some(&limits))[0];
            assert!(
                best.direction_error.to_degrees() < 0.01,
                "trial {trial}: {best:?}"
            );
            assert!(best.position_error < 1e-6, "trial {trial}: {best:?}");
            assert!(chain.within_limits(&best.q));
            solved += 1;
        }
        assert_eq!(solved, 10);
    }
}
