//! The plan as a controller runs it (design §8b): home, then for each move its via-points
//! and the pose it reaches, each with the time the robot arrives there at rest; at a pose it
//! holds still for the dwell (settle, then capture) before the next move starts. The times
//! are plan.json's own segment durations, so every export shows the same timing.

use super::plan_file::PlanFile;

/// What a point of the timeline is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointKind {
    /// The home configuration (start and end).
    Home,
    /// A via-point of a planned move.
    Via,
    /// Arrival at the plan's pose at this step (from 1).
    Arrive(usize),
    /// Departure from the pose at this step, after the dwell.
    Depart(usize),
}

/// One point of the timeline, the robot at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedPoint {
    pub kind: PointKind,
    /// Seconds from the start.
    pub time: f64,
    /// Joint values in chain order (metres, radians).
    pub q: Vec<f64>,
    /// Seconds of the segment that ends here (0 for the first point and departures).
    pub segment: f64,
}

/// Every point of the plan in time order.
pub fn timeline(plan: &PlanFile) -> Vec<TimedPoint> {
    let home = plan.inputs.cell.home.clone();
    let mut t = 0.0;
    let mut points = vec![TimedPoint {
        kind: PointKind::Home,
        time: 0.0,
        q: home.clone(),
        segment: 0.0,
    }];
    for (i, m) in plan.moves.iter().enumerate() {
        let end = plan.poses.get(i);
        let mut stops: Vec<(PointKind, Vec<f64>)> =
            m.via_points.iter().map(|q| (PointKind::Via, q.clone())).collect();
        stops.push(match end {
            Some(p) => (PointKind::Arrive(p.step), p.q.clone()),
            None => (PointKind::Home, home.clone()),
        });
        for ((kind, q), d) in stops.into_iter().zip(&m.segment_durations) {
            t += d;
            points.push(TimedPoint {
                kind,
                time: t,
                q,
                segment: *d,
            });
        }
        if let Some(p) = end {
            t += p.dwell;
            points.push(TimedPoint {
                kind: PointKind::Depart(p.step),
                time: t,
                q: p.q.clone(),
                segment: 0.0,
            });
        }
    }
    points
}
