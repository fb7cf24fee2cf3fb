//! The tour with every move checked (design §7 and §8b). The visiting order is optimised
//! over move durations that start as the straight moves' trapezoid times; every move the
//! best order uses is then checked (and planned around when blocked), its real duration
//! replaces the estimate, and the order is optimised again — until every move of the best
//! order has been checked. A blocked pair costs what its detour costs; a pair with no path
//! costs [`BLOCKED_COST`], so the order avoids it where any other order exists.

use std::collections::HashMap;

use rayon::prelude::*;

use super::move_check::MoveChecker;
use super::moves::{plan_move, Move, MoveKind};
use super::rrt_connect::RrtOptions;
use super::trapezoid::Trapezoid;
use crate::cell::CellModel;
use crate::tour::{plan_tour_over, Tour, TourOptions};

/// The cost, seconds, of a move no path was found for.
pub const BLOCKED_COST: f64 = 1e9;

/// Options of [`plan_executable_tour`].
#[derive(Clone, Copy, Debug)]
pub struct ExecutionOptions {
    pub rrt: RrtOptions,
    pub tour: TourOptions,
    /// Times the order is re-optimised around blocked moves; after the last, the order is
    /// kept and only its own moves are checked.
    pub max_rounds: usize,
}

impl Default for ExecutionOptions {
    fn default() -> Self {
        ExecutionOptions {
            rrt: RrtOptions::default(),
            tour: TourOptions::default(),
            max_rounds: 4,
        }
    }
}

/// The checked moves of a tour.
#[derive(Clone, Debug)]
pub struct TourMoves {
    /// home → first pose, …, last pose → home, in visiting order.
    pub moves: Vec<Move>,
    /// Seconds at each pose: settle time plus exposure time.
    pub dwell: f64,
    /// Largest body-point travel between two checked samples, metres.
    pub resolution: f64,
    /// Times the order was optimised.
    pub rounds: usize,
    /// Distinct pairs of stops whose move was checked.
    pub pairs_checked: usize,
    /// Configurations checked for collisions over all moves (planning included).
    pub configurations_checked: usize,
    /// Indices into the configurations: poses whose incoming move in this order is blocked.
    pub unreachable: Vec<usize>,
}

impl TourMoves {
    /// Moves of each kind: (straight, planned, blocked).
    pub fn counts(&self) -> (usize, usize, usize) {
        let n = |k| self.moves.iter().filter(|m| m.kind == k).count();
        (n(MoveKind::Straight), n(MoveKind::Planned), n(MoveKind::Blocked))
    }
}

/// The visiting order of `configs` from the cell's home and back, with every move checked
/// against `model`'s collisions. The returned tour's times are real durations plus dwells.
pub fn plan_executable_tour(
    model: &CellModel,
    configs: &[Vec<f64>],
    options: &ExecutionOptions,
) -> (Tour, TourMoves) {
    let cell = &model.cell;
    let chain = model.chain();
    let (v, acc) = (chain.velocities(), chain.accelerations());
    let dwell = cell.settle_time + cell.exposure_time;
    let nodes: Vec<&[f64]> = std::iter::once(cell.home.as_slice())
        .chain(configs.iter().map(|c| c.as_slice()))
        .collect();
    let n = nodes.len();
    let arrive = |j: usize| if j == 0 { 0.0 } else { dwell };
    let mut costs: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| Trapezoid::between(nodes[i], nodes[j], &v, &acc).duration + arrive(j))
                .collect()
        })
        .collect();
    let checker = MoveChecker::new(model);
    let mut checked: HashMap<(usize, usize), Move> = HashMap::new();
    let stops = |order: &[usize]| -> Vec<usize> {
        std::iter::once(0)
            .chain(order.iter().map(|&i| i + 1))
            .chain(std::iter::once(0))
            .collect()
    };
    let given: Vec<usize> = (0..configs.len()).collect();
    let mut wanted = stops(&given);
    let mut rounds = 0;
    let mut last: Option<Tour> = None;
    let tour = loop {
        let tour = match &last {
            Some(t) if rounds >= options.max_rounds => t.clone(),
            _ => plan_tour_over(&costs, &options.tour),
        };
        rounds += 1;
        wanted.extend(stops(&tour.order));
        let mut new: Vec<(usize, usize)> = wanted
            .windows(2)
            .map(|w| (w[0].min(w[1]), w[0].max(w[1])))
            .filter(|p| p.0 != p.1 && !checked.contains_key(p))
            .collect();
        new.sort_unstable();
        new.dedup();
        wanted.clear();
        if new.is_empty() {
            break tour;
        }
        last = Some(tour);
        let planned: Vec<Move> = new
            .par_iter()
            .map(|&(i, j)| {
                let seed =
                    options.tour.seed ^ ((i as u64) << 32 | j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                plan_move(&checker, nodes[i], nodes[j], &options.rrt, seed)
            })
            .collect();
        for (&(i, j), m) in new.iter().zip(planned) {
            let d = if m.kind == MoveKind::Blocked {
                BLOCKED_COST
            } else {
                m.duration()
            };
            costs[i][j] = d + arrive(j);
            costs[j][i] = d + arrive(i);
            checked.insert((i, j), m);
        }
    };
    let path = stops(&tour.order);
    let moves: Vec<Move> = path
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            if a == b {
                // Home → home of an empty plan, or a pose repeated: no motion.
                return plan_move(&checker, nodes[a], nodes[b], &options.rrt, 0);
            }
            let m = &checked[&(a.min(b), a.max(b))];
            if a < b {
                m.clone()
            } else {
                m.reversed()
            }
        })
        .collect();
    let unreachable: Vec<usize> = path
        .windows(2)
        .zip(&moves)
        .filter(|(w, m)| m.kind == MoveKind::Blocked && w[1] != 0)
        .map(|(w, _)| w[1] - 1)
        .collect();
    let time = moves.iter().map(Move::duration).sum::<f64>() + dwell * configs.len() as f64;
    let unordered_time = stops(&given).windows(2).map(|w| costs[w[0]][w[1]]).sum::<f64>();
    let report = TourMoves {
        dwell,
        resolution: checker.resolution,
        rounds,
        pairs_checked: checked.len(),
        configurations_checked: checker.checks(),
        unreachable,
        moves,
    };
    (
        Tour {
            time,
            unordered_time,
            ..tour
        },
        report,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::moves::tests::bar_cell;

    #[test]
    fn the_tour_avoids_a_detour_and_is_the_same_at_any_thread_count() {
        // Three poses of the bar: yaw −60°, +60° (the straight move between them is blocked
        // at yaw 0) and yaw 0 on the carriage moved 50 mm (where the bar clears the
        // obstacle); home at yaw −90° (the bar along y, clear of it too).
        let mut model = bar_cell(true);
        let d = |deg: f64| deg.to_radians();
        model.cell.home = vec![0.0, d(-90.0), 0.0];
        let configs = vec![
            vec![0.0, d(-60.0), 0.0],
            vec![0.0, d(60.0), 0.0],
            vec![0.05, 0.0, 0.0],
        ];
        for q in std::iter::once(&model.cell.home).chain(&configs) {
            assert_eq!(model.collision(q), None);
        }
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| plan_executable_tour(&model, &configs, &ExecutionOptions::default()))
        };
        let (tour, moves) = run(2);
        assert_eq!(moves.moves.len(), 4);
        assert!(
            moves.unreachable.is_empty(),
            "{:?}",
            moves
                .moves
                .iter()
                .map(|m| (m.kind, m.straight_collision.clone(), m.path.clone()))
                .collect::<Vec<_>>()
        );
        // Every move of the tour is free, and its time is the sum of the durations and dwells.
        let checker = MoveChecker::new(&model);
        for m in &moves.moves {
            assert_ne!(m.kind, MoveKind::Blocked);
            assert!(checker.path_collision(&m.path).is_none());
        }
        let dwell = model.cell.settle_time + model.cell.exposure_time;
        let sum: f64 = moves.moves.iter().map(Move::duration).sum::<f64>() + 3.0 * dwell;
        assert!((tour.time - sum).abs() < 1e-9);
        // Consecutive moves join: each starts where the last ended, home at both ends.
        assert_eq!(moves.moves[0].path[0], model.cell.home);
        for w in moves.moves.windows(2) {
            assert_eq!(w[0].path.last(), w[1].path.first());
        }
        let (tour1, moves1) = run(1);
        assert_eq!(tour1.order, tour.order);
        let paths = |m: &TourMoves| m.moves.iter().map(|m| m.path.clone()).collect::<Vec<_>>();
        assert_eq!(paths(&moves1), paths(&moves));
    }
}
