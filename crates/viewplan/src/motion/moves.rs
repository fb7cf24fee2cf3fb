//! One move of the tour (design §8b): the straight joint-space segment when it is free,
//! otherwise a planned path of via-points around what blocks it, each segment timed by a
//! synchronised trapezoid.

use serde::Serialize;

use super::move_check::MoveChecker;
use super::rrt_connect::{connect, RrtOptions};
use super::trapezoid::Trapezoid;

/// How a move gets from one stop to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MoveKind {
    /// The straight joint-space segment is free.
    Straight,
    /// The straight segment collides; a planned path with via-points goes around.
    Planned,
    /// The straight segment collides and no path was found within the budget.
    Blocked,
}

/// A move between two configurations.
#[derive(Clone, Debug)]
pub struct Move {
    pub kind: MoveKind,
    /// Waypoints from start to end, both included (the via-points lie between); for a
    /// blocked move, the straight segment.
    pub path: Vec<Vec<f64>>,
    /// The timing of each segment of `path`.
    pub segments: Vec<Trapezoid>,
    /// What the straight segment hit, when it did.
    pub straight_collision: Option<(String, String)>,
}

impl Move {
    /// Seconds from the start to the end, the robot at rest at every waypoint.
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.duration).sum()
    }

    /// The waypoints strictly between the ends.
    pub fn via_points(&self) -> &[Vec<f64>] {
        &self.path[1..self.path.len() - 1]
    }

    /// The move reversed (b → a): the same path and timing backwards.
    pub fn reversed(&self) -> Move {
        let mut path = self.path.clone();
        path.reverse();
        let mut segments = self.segments.clone();
        segments.reverse();
        Move {
            path,
            segments,
            ..self.clone()
        }
    }
}

/// The timing of each segment of `path`.
pub fn time_path(path: &[Vec<f64>], velocities: &[f64], accelerations: &[f64]) -> Vec<Trapezoid> {
    path.windows(2)
        .map(|w| Trapezoid::between(&w[0], &w[1], velocities, accelerations))
        .collect()
}

/// The move `a → b`: straight when free, else planned with RRT-Connect (`seed` makes it
/// deterministic), else blocked.
pub fn plan_move(checker: &MoveChecker, a: &[f64], b: &[f64], options: &RrtOptions, seed: u64) -> Move {
    let chain = checker.model.chain();
    let (v, acc) = (chain.velocities(), chain.accelerations());
    let straight = vec![a.to_vec(), b.to_vec()];
    let Some(hit) = checker.segment_collision(a, b) else {
        return Move {
            kind: MoveKind::Straight,
            segments: time_path(&straight, &v, &acc),
            path: straight,
            straight_collision: None,
        };
    };
    match connect(checker, a, b, options, seed) {
        Some(path) => Move {
            kind: MoveKind::Planned,
            segments: time_path(&path, &v, &acc),
            path,
            straight_collision: Some(hit.pair),
        },
        None => Move {
            kind: MoveKind::Blocked,
            segments: time_path(&straight, &v, &acc),
            path: straight,
            straight_collision: Some(hit.pair),
        },
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::cell::{Attach, Cell, CellBody, CellModel};
    use crate::geometry::Pose;
    use crate::shape::Shape;
    use crate::surface::Surface;

    /// A 200 × 20 × 20 mm bar on the default stage; with `obstacle`, a 20 mm cube fixed in
    /// the world where the bar's end sweeps at yaw 0 (x 0.08–0.10 m, z 0.10–0.12 m).
    pub(in crate::motion) fn bar_cell(obstacle: bool) -> CellModel {
        let raw = crate::parts::parallelepiped(200.0, 20.0, 20.0);
        let bar = Surface::from_raw(raw, &Default::default(), "bar".into(), String::new()).unwrap();
        let mut cell = Cell::default_stage();
        if obstacle {
            cell.bodies.push(CellBody {
                name: "obstacle".into(),
                attach: Attach::World,
                origin: Pose::translation(0.095, 0.0, 0.11),
                shape: Shape::Box {
                    size: [0.02, 0.02, 0.02],
                },
                occluder: false,
            });
        }
        CellModel::new(cell, &bar).unwrap()
    }

    /// Yaw −60° → +60°: the straight move turns the bar's end through the obstacle.
    fn ends() -> (Vec<f64>, Vec<f64>) {
        (
            vec![0.0, (-60f64).to_radians(), 0.0],
            vec![0.0, 60f64.to_radians(), 0.0],
        )
    }

    #[test]
    fn a_blocked_move_is_planned_around_the_obstacle() {
        let model = bar_cell(true);
        let checker = MoveChecker::new(&model);
        let (a, b) = ends();
        assert_eq!(model.collision(&a), None);
        assert_eq!(model.collision(&b), None);
        // The check finds the collision on the straight move …
        let hit = checker
            .segment_collision(&a, &b)
            .expect("the straight move collides");
        let names = [hit.pair.0.as_str(), hit.pair.1.as_str()];
        assert!(
            names.contains(&"obstacle") && names.contains(&"object"),
            "{names:?}"
        );
        // … the planner goes around it …
        let m = plan_move(&checker, &a, &b, &RrtOptions::default(), 7);
        assert_eq!(m.kind, MoveKind::Planned);
        assert!(!m.via_points().is_empty());
        assert_eq!(m.path.first().unwrap(), &a);
        assert_eq!(m.path.last().unwrap(), &b);
        // … and every sample of the stored path, at the check's resolution, is free and
        // inside the limits (by the plain pose check, not the one that planned it).
        let mut samples = 0;
        for w in m.path.windows(2) {
            for q in checker.samples(&w[0], &w[1]) {
                assert_eq!(model.collision(&q), None, "{q:?}");
                assert!(model.chain().within_limits(&q));
                samples += 1;
            }
        }
        assert!(samples > 100);
        // The detour takes longer than the straight move would.
        let chain = model.chain();
        let straight = Trapezoid::between(&a, &b, &chain.velocities(), &chain.accelerations());
        assert!(m.duration() > straight.duration);
        assert_eq!(m.segments.len(), m.path.len() - 1);
        // The same seed gives the same path.
        assert_eq!(
            plan_move(&checker, &a, &b, &RrtOptions::default(), 7).path,
            m.path
        );
    }

    #[test]
    fn without_the_obstacle_the_move_stays_straight() {
        let model = bar_cell(false);
        let checker = MoveChecker::new(&model);
        let (a, b) = ends();
        let m = plan_move(&checker, &a, &b, &RrtOptions::default(), 7);
        assert_eq!(m.kind, MoveKind::Straight);
        assert_eq!(m.path, vec![a.clone(), b.clone()]);
        assert!(checker
            .samples(&a, &b)
            .iter()
            .all(|q| model.collision(q).is_none()));
    }
}
