//! A cell with a part placed in it: the part's lowest point centred on the mount (moving
//! object) or on its fixed place (moving sensor), the collision model of links, bodies and the
//! part, and the occluders — everything as a function of the configuration `q`.

use std::sync::Arc;

use parry3d::math::Vector as PVec;
use parry3d::shape::SharedShape;

use super::{Attach, Cell, CellError, CellProblem, Setup};
use crate::collision::{self, ColliderError, CollisionBody, CollisionModel};
use crate::geometry::Pose;
use crate::kinematics::Chain;
use crate::shape::{PlacedShape, Shape, ShapeMesh};
use crate::surface::Surface;
use crate::visibility::{Occluder, OccluderShape};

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
    /// Occluding shapes: (frame, pose in frame, occluder, the shape it was built from).
    occluder_shapes: Vec<(Frame, Pose, Arc<OccluderShape>, Shape)>,
    /// The name of each occluder (its body, or `link#k` for a link's k-th shape).
    occluder_names: Vec<String>,
}

impl std::fmt::Debug for CellModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CellModel({})", self.cell.name)
    }
}

/// The collision shape (with the extra pose parry needs) and the occluder of a shape; a
/// mesh shape's file is read once for both.
fn body_shapes(shape: &Shape) -> Result<(SharedShape, Pose, Arc<OccluderShape>), ColliderError> {
    let mesh = match shape {
        Shape::Mesh { path, scale } => Some(ShapeMesh::load(path, scale)?),
        _ => None,
    };
    let (collider, extra) = collision::collider(shape, mesh.as_ref())?;
    let occluder = OccluderShape::of(shape, mesh.as_ref())?;
    Ok((collider, extra, Arc::new(occluder)))
}

impl CellModel {
    /// Places `surface` in the cell: its lowest point centred (bounding-box centre over the
    /// mount's z axis) on the mount (moving object) or on the fixed placement (moving sensor),
    /// and builds the collision model (bodies, link geometry, the part) and the occluders.
    pub fn new(cell: Cell, surface: &Surface) -> Result<CellModel, CellError> {
        let err = |problem| CellError {
            source_name: cell.source.clone(),
            problem,
        };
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
        let mut occluder_names = Vec::new();
        let group_of = |f: Frame| match f {
            Frame::World => 0,
            Frame::Link(l) => 1 + l,
            Frame::Object => object_group,
        };
        for (l, link) in robot.links.iter().enumerate() {
            for (k, shape) in link.collision.iter().enumerate() {
                let (s, extra, occ) = body_shapes(&shape.shape).map_err(|source| {
                    err(CellProblem::Shape {
                        owner: format!("link `{}`", link.name),
                        source: Box::new(source),
                    })
                })?;
                bodies.push(CollisionBody {
                    name: format!("{}#{k}", link.name),
                    group: group_of(Frame::Link(l)),
                    shape: s,
                });
                body_frames.push((Frame::Link(l), shape.origin * extra));
                let on_sensor_tip = cell.setup == Setup::MovingSensor && l == cell.chain.tip;
                if !on_sensor_tip && !cell.non_occluding_links.contains(&l) {
                    occluder_shapes.push((Frame::Link(l), shape.origin, occ, shape.shape.clone()));
                    occluder_names.push(format!("{}#{k}", link.name));
                }
            }
        }
        for b in &cell.bodies {
            let frame = match b.attach {
                Attach::World => Frame::World,
                Attach::Link(l) => Frame::Link(l),
            };
            let (s, extra, occ) = body_shapes(&b.shape).map_err(|source| {
                err(CellProblem::Shape {
                    owner: format!("body `{}`", b.name),
                    source: Box::new(source),
                })
            })?;
            bodies.push(CollisionBody {
                name: b.name.clone(),
                group: group_of(frame),
                shape: s,
            });
            body_frames.push((frame, b.origin * extra));
            if b.occluder {
                occluder_shapes.push((frame, b.origin, occ, b.shape.clone()));
                occluder_names.push(b.name.clone());
            }
        }
        let verts: Vec<PVec> = surface
            .vertices
            .iter()
            .map(|p| PVec::new(p.x as f32, p.y as f32, p.z as f32))
            .collect();
        let object_shape = SharedShape::trimesh(verts, surface.triangles.clone()).map_err(|e| {
            err(CellProblem::PartMesh {
                part: surface.source.path.clone(),
                problem: format!("{e:?}"),
            })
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
            occluder_names,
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

    /// Each occluder's shape frame in the object frame at configuration `q`.
    fn occluder_poses(&self, q: &[f64]) -> Vec<Pose> {
        let (links, object) = self.frame_poses(q);
        let to_object = object.inverse();
        self.occluder_shapes
            .iter()
            .map(|(f, origin, _, _)| to_object * Self::frame_pose(*f, &links, &object) * origin)
            .collect()
    }

    /// The cell's occluders placed in the object frame at configuration `q`.
    pub fn occluders(&self, q: &[f64]) -> Vec<Occluder> {
        self.occluder_shapes
            .iter()
            .zip(self.occluder_poses(q))
            .map(|((_, _, shape, _), pose)| Occluder::new(shape.clone(), pose))
            .collect()
    }

    /// The names of the occluders, in the order [`occluders`](Self::occluders) places them.
    pub fn occluder_names(&self) -> &[String] {
        &self.occluder_names
    }

    /// The occluders at `q` as shapes placed in the object frame, so that a plan's coverage
    /// can be re-checked from the plan file alone.
    pub fn placed_occluder_shapes(&self, q: &[f64]) -> Vec<PlacedShape> {
        self.occluder_shapes
            .iter()
            .zip(self.occluder_poses(q))
            .map(|((_, _, _, shape), pose)| PlacedShape::new(shape.clone(), &pose))
            .collect()
    }

    /// Per collision body, what carries it and how far from that frame's origin it reaches:
    /// `(Some(link), r)` for a body moving with `link` (the part counts as riding on the tip
    /// in a moving-object cell) inside a ball of radius `r` metres about the link frame's
    /// origin; `(None, r)` for a body fixed in the world. The bound of design §8b on how far
    /// a body point can travel during a move is built from these.
    pub fn body_reach(&self) -> Vec<(Option<usize>, f64)> {
        self.body_frames
            .iter()
            .zip(&self.collision.bodies)
            .map(|((frame, origin), body)| {
                let ball = body.shape.compute_local_bounding_sphere();
                let c = ball.center();
                let centre = nalgebra::Point3::new(c.x as f64, c.y as f64, c.z as f64);
                let carried = |link: usize, offset: &Pose| {
                    let r = (offset * origin * centre).coords.norm() + ball.radius() as f64;
                    (Some(link), r)
                };
                match frame {
                    Frame::World => (None, (origin * centre).coords.norm() + ball.radius() as f64),
                    Frame::Link(l) => carried(*l, &Pose::identity()),
                    Frame::Object => match self.cell.setup {
                        Setup::MovingObject => carried(self.cell.chain.tip, &self.object_mount),
                        Setup::MovingSensor => (None, 0.0),
                    },
                }
            })
            .collect()
    }

    /// The pairs of bodies that could come closer than the clearance on a move starting at
    /// `q` along which each body travels at most `travel` metres ([`body_reach`](Self::body_reach)
    /// order); see [`CollisionModel::pairs_within_reach`].
    pub fn pairs_within_reach(&self, q: &[f64], travel: &[f64]) -> Vec<(usize, usize)> {
        self.collision.pairs_within_reach(&self.body_poses(q), travel)
    }

    /// Conservative advancement at `q` over `pairs` (design §8b,
    /// [`CollisionModel::safe_advance`]): `travel` holds each body's travel per unit of
    /// progress. The safe progress step, or the colliding pair by name.
    pub fn safe_advance(
        &self,
        q: &[f64],
        pairs: &[(usize, usize)],
        travel: &[f64],
        min_step: f64,
        max_step: f64,
    ) -> Result<f64, (String, String)> {
        self.collision
            .safe_advance(&self.body_poses(q), pairs, travel, min_step, max_step)
            .map_err(|(a, b)| {
                (
                    self.collision.bodies[a].name.clone(),
                    self.collision.bodies[b].name.clone(),
                )
            })
    }

    fn body_poses(&self, q: &[f64]) -> Vec<Pose> {
        let (links, object) = self.frame_poses(q);
        self.body_frames
            .iter()
            .map(|(f, origin)| Self::frame_pose(*f, &links, &object) * origin)
            .collect()
    }

    /// The first pair of bodies closer than the clearance at `q`, by name.
    pub fn collision(&self, q: &[f64]) -> Option<(String, String)> {
        self.collision.first_collision(&self.body_poses(q)).map(|(a, b)| {
            (
                self.collision.bodies[a].name.clone(),
                self.collision.bodies[b].name.clone(),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface;
    use nalgebra::{Point3, Vector3};

    fn gear() -> Surface {
        example_surface("gear")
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
        let bar = Surface::from_raw(raw, &Default::default(), "bar".into(), String::new()).unwrap();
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
}
