//! Collision checking (design §5): the object against the sensor housing, the stage links
//! and the cell bodies, and the robot against itself, with allowed pairs. Two bodies collide
//! when they come closer than the clearance (touching is a collision).
//!
//! Narrow phase is parry3d's `closest_points` with the clearance as margin. Primitive shapes
//! stay primitives; link meshes are replaced by their convex hulls (conservative, and the
//! shape class parry handles against everything); the part itself is a triangle mesh.

use std::collections::HashSet;

use parry3d::math::{Pose as PPose, Vector as PVec};
use parry3d::query::{closest_points, ClosestPoints};
use parry3d::shape::SharedShape;

use crate::geometry::Pose;
use crate::mesh_distance::{gilbert_bound, MeshDistance, Stop};

mod collider;
mod mesh_hull;

use collider::to_f64;
pub use collider::{collider, to_parry, ColliderError};
use mesh_hull::MeshHull;

/// A solid in the collision model.
#[derive(Clone)]
pub struct CollisionBody {
    pub name: String,
    /// Which group (link) the body moves with; bodies of the same group never collide.
    pub group: usize,
    pub shape: SharedShape,
}

impl std::fmt::Debug for CollisionBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CollisionBody({}, group {})", self.name, self.group)
    }
}

/// A set of bodies with the pairs of groups that may touch.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub bodies: Vec<CollisionBody>,
    allowed_groups: HashSet<(usize, usize)>,
    allowed_bodies: HashSet<(usize, usize)>,
    /// Minimum distance between checked bodies, metres.
    pub clearance: f64,
    /// Per triangle-mesh body (the part), its hull's points, for lower bounds on its
    /// distances ([`CollisionModel::hull_lower_bound`]).
    hulls: Vec<Option<MeshHull>>,
    /// Per triangle-mesh body, a box hierarchy over its triangles for distances to convex
    /// bodies ([`MeshDistance`]).
    mesh_searches: Vec<Option<MeshDistance>>,
}

/// Steps of the iteration behind [`CollisionModel::hull_lower_bound`]: enough for its
/// certificate to come within micrometres of the distance between bodies a few centimetres
/// apart; each step costs one pass over the hull's points.
const GILBERT_STEPS: usize = 32;

/// How far beyond the clearance (metres) a lower bound on a pair's distance must be for the
/// pair to be skipped without parry's exact query: far more than the f32 rounding of
/// positions within a few metres (~1e-7 m) and of GJK's last digits (the move check allows
/// 1e-6 m for those).
const APART_SLACK: f64 = 1e-5;

/// Distance between two balls' surfaces (negative when they overlap).
fn sphere_gap(a: &(nalgebra::Point3<f64>, f64), b: &(nalgebra::Point3<f64>, f64)) -> f64 {
    (a.0 - b.0).norm() - a.1 - b.1
}

fn ordered<T: Ord + Copy>(a: T, b: T) -> (T, T) {
    (a.min(b), a.max(b))
}

impl CollisionModel {
    pub fn new(bodies: Vec<CollisionBody>, clearance: f64) -> Self {
        let hulls = bodies
            .iter()
            .map(|b| b.shape.as_trimesh().map(MeshHull::of))
            .collect();
        let mesh_searches = bodies
            .iter()
            .map(|b| b.shape.as_trimesh().map(MeshDistance::of))
            .collect();
        CollisionModel {
            hulls,
            mesh_searches,
            bodies,
            allowed_groups: HashSet::new(),
            allowed_bodies: HashSet::new(),
            clearance,
        }
    }

    /// Groups `a` and `b` may touch (e.g. links joined by a joint).
    pub fn allow_groups(&mut self, a: usize, b: usize) {
        self.allowed_groups.insert(ordered(a, b));
    }

    /// Bodies `a` and `b` may touch.
    pub fn allow_bodies(&mut self, a: usize, b: usize) {
        self.allowed_bodies.insert(ordered(a, b));
    }

    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Is the pair checked at all?
    pub fn checked(&self, a: usize, b: usize) -> bool {
        let (ga, gb) = (self.bodies[a].group, self.bodies[b].group);
        ga != gb
            && !self.allowed_groups.contains(&ordered(ga, gb))
            && !self.allowed_bodies.contains(&ordered(a, b))
    }

    /// The checked pairs that could come closer than the clearance during a move, given each
    /// body's pose at its start and how far each can travel during it (`travel`, metres):
    /// those whose bounding spheres are not kept apart by more than the clearance plus the
    /// travel of both (design §8b). The others need no check anywhere on the move.
    pub fn pairs_within_reach(&self, poses: &[Pose], travel: &[f64]) -> Vec<(usize, usize)> {
        let spheres = self.spheres(poses);
        let mut pairs = Vec::new();
        for a in 0..self.bodies.len() {
            for b in a + 1..self.bodies.len() {
                if self.checked(a, b)
                    && sphere_gap(&spheres[a], &spheres[b]) <= self.clearance + travel[a] + travel[b]
                {
                    pairs.push((a, b));
                }
            }
        }
        pairs
    }

    /// Each body's bounding sphere (centre, radius) at `poses`.
    fn spheres(&self, poses: &[Pose]) -> Vec<(nalgebra::Point3<f64>, f64)> {
        poses
            .iter()
            .zip(&self.bodies)
            .map(|(p, b)| {
                let s = b.shape.compute_local_bounding_sphere();
                let c = s.center();
                (
                    p * nalgebra::Point3::new(c.x as f64, c.y as f64, c.z as f64),
                    s.radius() as f64,
                )
            })
            .collect()
    }

    /// Design §8b, conservative advancement over `pairs`: given each body's pose and how far
    /// each can travel per unit of a move's progress (`travel`, metres), the largest
    /// progress step over which no pair can come closer than the clearance —
    /// `min over pairs of (d − clearance) / (travel_a + travel_b)` — or the first pair that
    /// is already closer. Steps are refined only between `min_step` (the caller steps at
    /// least that far anyway) and `max_step` (what is left of the move). Bounding spheres
    /// give a lower bound on `d` first; the exact distance is computed only where that bound
    /// does not already settle it.
    pub fn safe_advance(
        &self,
        poses: &[Pose],
        pairs: &[(usize, usize)],
        travel: &[f64],
        min_step: f64,
        max_step: f64,
    ) -> Result<f64, (usize, usize)> {
        let spheres = self.spheres(poses);
        let c = self.clearance;
        let mut best = f64::INFINITY;
        for &(a, b) in pairs {
            let rate = travel[a] + travel[b];
            // A lower bound `d` on the distance settles the pair when it is beyond the
            // clearance by the pose check's slack (`certainly_apart`, so that the two agree on
            // every checked sample) and its step reaches as far as matters.
            let settled = |d: f64, best: f64| {
                d > c + APART_SLACK
                    && (rate == 0.0 || (d - c) / rate >= best.min(max_step) || best <= min_step)
            };
            let step = |d: f64| if rate > 0.0 { (d - c) / rate } else { f64::INFINITY };
            // The spheres alone may prove this pair free for as far as it matters.
            let mut lower = sphere_gap(&spheres[a], &spheres[b]);
            if settled(lower, best) {
                best = best.min(step(lower));
                continue;
            }
            let (pa, pb) = (to_parry(&poses[a]), to_parry(&poses[b]));
            // A bound that settles the pair with a step no shorter than the best so far
            // leaves the result as it is, whatever more of Gilbert's steps would add.
            let leaves_best = |d: f64| settled(d, best) && step(d) >= best;
            if let Some(d) = self.hull_lower_bound(poses, &spheres, a, b, &Stop::When(&leaves_best)) {
                if settled(d, best) {
                    best = best.min(step(d));
                    continue;
                }
                lower = lower.max(d);
            }
            // The mesh's certified bound settles the pair as the pose check does
            // (`certainly_apart`): beyond the clearance, free for the step it allows.
            if let Some(d) = self.mesh_lower_bound(&pa, a, &pb, b) {
                if d > c + APART_SLACK {
                    best = best.min(step(d));
                    continue;
                }
            }
            // The verdict is the pose check's own: a sample passes here exactly when it passes
            // `first_collision` (the bounds above are the ones `certainly_apart` uses). parry's
            // distance and its closest points can disagree by far more than their last digits
            // (a UR5 forearm hull 2.3 mm or more from the sensor housing by a certified bound:
            // `distance` 3.2 mm, `closest_points` within the 1 mm clearance), so a large
            // distance alone does not pass a pair the pose check would refuse.
            let apart = lower > c + APART_SLACK;
            if !apart && self.pair_collides(&pa, a, &pb, b) {
                return Err((a, b));
            }
            let d = parry3d::query::distance(&pa, &*self.bodies[a].shape.0, &pb, &*self.bodies[b].shape.0);
            match d {
                Ok(d) => best = best.min(step((d.distance as f64).max(lower).max(c))),
                // A pair parry cannot measure: a collision (never silently pass it).
                Err(_) => return Err((a, b)),
            }
        }
        Ok(best)
    }

    /// The first checked pair closer than the clearance, given each body's pose in a common
    /// frame; `None` when the configuration is collision-free.
    pub fn first_collision(&self, poses: &[Pose]) -> Option<(usize, usize)> {
        let pp: Vec<PPose> = poses.iter().map(to_parry).collect();
        let spheres = self.spheres(poses);
        for a in 0..self.bodies.len() {
            for b in a + 1..self.bodies.len() {
                if self.checked(a, b)
                    && !self.certainly_apart(poses, &spheres, a, b)
                    && self.pair_collides(&pp[a], a, &pp[b], b)
                {
                    return Some((a, b));
                }
            }
        }
        None
    }

    /// True only when bodies `a` and `b` are certainly farther apart than the clearance by
    /// more than [`APART_SLACK`]: their bounding spheres are, or the bodies' supports (a
    /// triangle-mesh body's hull points, a convex shape's support map) say so, or (nearer)
    /// the certified bound of a mesh's triangles' hierarchy ([`MeshDistance`]). Such a pair is
    /// one `pair_collides` calls free — but for parry's GJK answering 0 for a body
    /// millimetres from a flat face (see `mesh_distance`), or its closest points calling two
    /// convex hulls 2.3 mm apart closer than 1 mm (see `safe_advance`), which this corrects;
    /// on a 69 000-face part it replaces a search of the part's triangles by a few hundred dot
    /// products (refinement on the rabbit: 1.8 of 5.7 ms per evaluation went to that search).
    fn certainly_apart(
        &self,
        poses: &[Pose],
        spheres: &[(nalgebra::Point3<f64>, f64)],
        a: usize,
        b: usize,
    ) -> bool {
        let beyond = self.clearance + APART_SLACK;
        sphere_gap(&spheres[a], &spheres[b]) > beyond
            || self
                .hull_lower_bound(poses, spheres, a, b, &Stop::Above(beyond))
                .is_some_and(|d| d > beyond)
            || self.mesh_farther_than(&to_parry(&poses[a]), a, &to_parry(&poses[b]), b, beyond)
    }

    /// A lower bound on the distance between bodies `a` and `b` at `poses`, from the bodies'
    /// support points alone: a triangle mesh's hull points (see [`MeshHull`]) or a convex
    /// shape's own support map. For two convex shapes it corrects parry's `closest_points`,
    /// which can call a pair within the clearance that is certainly farther (see
    /// `safe_advance`).
    ///
    /// Gilbert's iteration (Frank–Wolfe with exact line search) for the point `x` of the
    /// Minkowski difference `A − B` nearest the origin; at each step the support `w` of
    /// `A − B` against `x` certifies `distance ≥ x·w / |x|` (no point of `A − B` lies below
    /// that plane). The bound is the best certificate met, valid however early the
    /// iteration stops (`mesh_distance::gilbert_bound`; at least 0). `None` when a body has
    /// no support map (a compound or a triangle mesh without hull).
    fn hull_lower_bound(
        &self,
        poses: &[Pose],
        spheres: &[(nalgebra::Point3<f64>, f64)],
        a: usize,
        b: usize,
        stop: &Stop,
    ) -> Option<f64> {
        // Both bodies need a support map: a mesh's hull points, or parry's for a convex shape.
        let has_support =
            |k: usize| self.hulls[k].is_some() || self.bodies[k].shape.as_support_map().is_some();
        if !(has_support(a) && has_support(b)) {
            return None;
        }
        let support = |k: usize, d: &nalgebra::Vector3<f64>| -> nalgebra::Vector3<f64> {
            match (&self.hulls[k], self.bodies[k].shape.as_support_map()) {
                (Some(h), _) => h.support(&poses[k], d),
                (None, Some(map)) => to_f64(&map.support_point(
                    &to_parry(&poses[k]),
                    PVec::new(d.x as f32, d.y as f32, d.z as f32),
                )),
                (None, None) => unreachable!("checked above"),
            }
        };
        Some(gilbert_bound(
            &spheres[a].0.coords,
            &spheres[b].0.coords,
            &|d| support(a, d),
            &|d| support(b, d),
            GILBERT_STEPS,
            stop,
        ))
    }

    /// A certified lower bound on the distance between the part's mesh and a convex body
    /// (bodies `a` and `b` at `pa` and `pb`, one of each), from the mesh's hierarchy
    /// ([`MeshDistance`]); `None` for other pairs.
    fn mesh_lower_bound(&self, pa: &PPose, a: usize, pb: &PPose, b: usize) -> Option<f64> {
        let (sa, sb) = (&*self.bodies[a].shape.0, &*self.bodies[b].shape.0);
        match (&self.mesh_searches[a], &self.mesh_searches[b]) {
            (Some(search), None) => search.lower_bound(pa, sb, pb),
            (None, Some(search)) => search.lower_bound(pb, sa, pa),
            _ => None,
        }
    }

    /// Does the mesh's certified bound prove bodies `a` and `b` (the part's mesh and a convex
    /// body, one of each) farther apart than `distance`? The answer of
    /// [`mesh_lower_bound`](Self::mesh_lower_bound), from a search that opens no box beyond
    /// `distance` ([`MeshDistance::farther_than`]). False for other pairs.
    fn mesh_farther_than(&self, pa: &PPose, a: usize, pb: &PPose, b: usize, distance: f64) -> bool {
        let (sa, sb) = (&*self.bodies[a].shape.0, &*self.bodies[b].shape.0);
        match (&self.mesh_searches[a], &self.mesh_searches[b]) {
            (Some(search), None) => search.farther_than(pa, sb, pb, distance),
            (None, Some(search)) => search.farther_than(pb, sa, pa, distance),
            _ => false,
        }
    }

    /// Are bodies `a` and `b` at these poses closer than the clearance? The one verdict of
    /// both the pose check and the move check.
    fn pair_collides(&self, pa: &PPose, a: usize, pb: &PPose, b: usize) -> bool {
        let margin = self.clearance as f32;
        let (sa, sb) = (&*self.bodies[a].shape.0, &*self.bodies[b].shape.0);
        // Two convex shapes: their GJK distance. parry's closest points with a margin can call
        // such a pair within it when it is certainly not (a UR5 forearm hull 2.3 mm or more
        // from the sensor housing by a certified bound, 3.2 mm by the distance, "within 1 mm"
        // by the closest points), and the move check steps by the distance.
        if sa.as_support_map().is_some() && sb.as_support_map().is_some() {
            return !matches!(parry3d::query::distance(pa, sa, pb, sb), Ok(d) if d.distance > margin);
        }
        match closest_points(pa, sa, pb, sb, margin) {
            Ok(ClosestPoints::Disjoint) => false,
            Ok(_) => true,
            // parry has no query for this pair of shape classes: fall back to the distance
            // query, and failing that, report a collision (never silently pass an unchecked
            // pair).
            Err(_) => !matches!(parry3d::query::distance(pa, sa, pb, sb), Ok(d) if d.distance > margin),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Shape, ShapeMesh};
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn cylinder_collider_runs_along_z() {
        // A cylinder 0.2 m long about z: a ball 0.15 m up the z axis is clear of its side,
        // one 0.09 m up is inside it.
        let (cyl, extra) = collider(
            &Shape::Cylinder {
                radius: 0.01,
                length: 0.2,
            },
            None,
        )
        .unwrap();
        let ball = SharedShape::ball(0.001);
        let bodies = vec![
            CollisionBody {
                name: "cylinder".into(),
                group: 0,
                shape: cyl,
            },
            CollisionBody {
                name: "ball".into(),
                group: 1,
                shape: ball,
            },
        ];
        let m = CollisionModel::new(bodies, 0.0);
        let at = |z: f64| vec![extra, Pose::translation(0.0, 0.0, z)];
        assert!(m.first_collision(&at(0.09)).is_some());
        assert!(m.first_collision(&at(0.15)).is_none());
        let flat = ShapeMesh {
            vertices: vec![nalgebra::Point3::origin(); 4],
            triangles: vec![[0, 1, 2]],
        };
        let e = collider(
            &Shape::Mesh {
                path: "flat.stl".into(),
                scale: [1.0; 3],
            },
            Some(&flat),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("flat.stl") && e.to_string().contains("convex hull"),
            "{e}"
        );
    }

    #[test]
    fn clearance_counts_as_collision() {
        let cube = SharedShape::cuboid(0.05, 0.05, 0.05);
        let bodies = vec![
            CollisionBody {
                name: "a".into(),
                group: 0,
                shape: cube.clone(),
            },
            CollisionBody {
                name: "b".into(),
                group: 1,
                shape: cube,
            },
        ];
        let m = CollisionModel::new(bodies, 0.001);
        let at = |x: f64| vec![Pose::identity(), Pose::translation(x, 0.0, 0.0)];
        assert!(m.first_collision(&at(0.0995)).is_some(), "overlapping");
        assert!(
            m.first_collision(&at(0.1005)).is_some(),
            "0.5 mm apart: inside the clearance"
        );
        assert!(m.first_collision(&at(0.1015)).is_none(), "1.5 mm apart: free");
        let mut m2 = m.clone();
        m2.allow_groups(0, 1);
        assert!(m2.first_collision(&at(0.0)).is_none(), "allowed pair");
    }

    #[test]
    fn convex_pairs_collide_by_their_distance_and_the_move_check_agrees() {
        // A ball against a box, at random poses across the clearance: the verdict is the
        // exact ball–box distance's (away from f32 rounding at the clearance). A convex hull
        // of random points against the box: the move check's verdict at a sample is the pose
        // check's, the property that failed when parry's closest points and its distance
        // disagreed.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let half = [0.03, 0.02, 0.01];
        let points: Vec<PVec> = (0..40)
            .map(|_| {
                PVec::new(
                    rng.random_range(-0.02..0.02f32),
                    rng.random_range(-0.05..0.05f32),
                    rng.random_range(-0.01..0.01f32),
                )
            })
            .collect();
        let hull = SharedShape::convex_hull(&points).unwrap();
        let ball = 0.015;
        let clearance = 0.001;
        let model = |shape: SharedShape| {
            let bodies = vec![
                CollisionBody {
                    name: "box".into(),
                    group: 0,
                    shape: SharedShape::cuboid(half[0] as f32, half[1] as f32, half[2] as f32),
                },
                CollisionBody {
                    name: "other".into(),
                    group: 1,
                    shape,
                },
            ];
            CollisionModel::new(bodies, clearance)
        };
        let (with_ball, with_hull) = (model(SharedShape::ball(ball as f32)), model(hull));
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..2000 {
            let t = Vector3::new(
                rng.random_range(-0.06..0.06),
                rng.random_range(-0.06..0.06),
                rng.random_range(-0.05..0.05),
            );
            let rot = UnitQuaternion::from_scaled_axis(Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ));
            let poses = vec![Pose::identity(), Pose::from_parts(Translation3::from(t), rot)];
            let outside: f64 = (0..3)
                .map(|k| (t[k].abs() - half[k]).max(0.0).powi(2))
                .sum::<f64>()
                .sqrt();
            let exact = outside - ball;
            let verdict = with_ball.first_collision(&poses).is_some();
            if (exact - clearance).abs() > 1e-5 {
                assert_eq!(verdict, exact <= clearance, "ball at {t:?}: distance {exact}");
                if verdict {
                    hits += 1;
                } else {
                    misses += 1;
                }
            }
            for m in [&with_ball, &with_hull] {
                let advance = m.safe_advance(&poses, &[(0, 1)], &[0.1, 0.1], 0.01, 1.0);
                assert_eq!(advance.is_err(), m.first_collision(&poses).is_some(), "at {t:?}");
            }
        }
        assert!(hits > 100 && misses > 100, "{hits} collisions, {misses} free");
    }

    #[test]
    fn skipped_pairs_are_the_pairs_parry_calls_free() {
        // The gear as a triangle mesh against a small box, placed at random around it and at
        // distances across the clearance: the verdict with the sphere and hull prefilters is
        // the exact query's at every placement, and both verdicts occur.
        use rand::{Rng, SeedableRng};
        let s = crate::test_support::example_surface("gear");
        let verts: Vec<PVec> = s
            .vertices
            .iter()
            .map(|p| PVec::new(p.x as f32, p.y as f32, p.z as f32))
            .collect();
        let gear = SharedShape::trimesh(verts, s.triangles.clone()).unwrap();
        let bodies = vec![
            CollisionBody {
                name: "gear".into(),
                group: 0,
                shape: gear,
            },
            CollisionBody {
                name: "box".into(),
                group: 1,
                shape: SharedShape::cuboid(0.004, 0.006, 0.002),
            },
        ];
        let m = CollisionModel::new(bodies, 0.002);
        let centre = s.bbox_center();
        let reach = 0.5 * s.diagonal();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut hits, mut misses) = (0, 0);
        let mut tightest = f64::INFINITY;
        for _ in 0..3000 {
            let dir = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let r = reach * rng.random_range(0.3..1.3);
            let rot = UnitQuaternion::from_scaled_axis(Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ));
            // The gear itself away from the origin and turned, so that the hull's points
            // must be placed like the mesh.
            let gear_pose = Pose::from_parts(
                Translation3::new(0.3, -0.2, 0.1),
                UnitQuaternion::from_scaled_axis(Vector3::new(0.4, -1.1, 0.7)),
            );
            let poses = vec![
                gear_pose,
                gear_pose * Pose::from_parts(Translation3::from(centre.coords + dir * r), rot),
            ];
            let exact = m.pair_collides(&to_parry(&poses[0]), 0, &to_parry(&poses[1]), 1);
            // The hull's bound never exceeds the mesh's own distance: parry finds nothing of
            // the mesh within it (parry's `distance` on a mesh is no reference: it returned 0
            // for a box 0.5 mm clear of the gear's hull).
            let (pa, pb) = (to_parry(&poses[0]), to_parry(&poses[1]));
            let bound = m
                .hull_lower_bound(&poses, &m.spheres(&poses), 0, 1, &Stop::NEVER)
                .unwrap();
            if bound > 1e-6 {
                let within = closest_points(
                    &pa,
                    &*m.bodies[0].shape.0,
                    &pb,
                    &*m.bodies[1].shape.0,
                    (bound - 1e-6) as f32,
                );
                assert!(
                    matches!(within, Ok(ClosestPoints::Disjoint)),
                    "bound {bound}: {within:?}"
                );
            }
            // Against the nearest vertex's distance (≥ the mesh's), the bound's slack.
            let to_box = poses[1].inverse();
            let nearest_vertex = s
                .vertices
                .iter()
                .map(|v| {
                    let q = to_box * (gear_pose * v);
                    let half = [0.004, 0.006, 0.002];
                    (0..3)
                        .map(|k| (q[k].abs() - half[k]).max(0.0).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            tightest = tightest.min(nearest_vertex - bound);
            assert_eq!(m.first_collision(&poses).is_some(), exact, "{poses:?}");
            if exact {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        // The bound is not vacuous: somewhere it comes within 0.1 mm of a vertex's distance.
        assert!(
            tightest < 1e-4,
            "closest bound {tightest} m below the nearest vertex"
        );
        assert!(hits > 300 && misses > 300, "{hits} collisions, {misses} free");
    }
}
