//! Paths around obstacles (design §8b): RRT-Connect (Kuffner & LaValle 2000) in joint space,
//! then shortcutting. Distances are the [`TravelBound`](super::TravelBound) metric — metres
//! of body-point travel — so one step size suits a linear axis and a shoulder joint alike.
//! The trees grow with edges checked at a coarser resolution ([`RrtOptions::explore_factor`]
//! times the real one: exploring costs a tenth); a path found is accepted only when every
//! segment passes the check at the real resolution, and shortcut with that check.
//!
//! Ours, not the `rrt` crate's: `rrt` 0.7 checks only the new node of an extension (not the
//! edge to it), measures steps in plain Euclidean joint units, and shortcuts with
//! `rand::thread_rng()` — a path that changes from run to run, where viewplan promises the
//! same plan for the same seed. It would also bring a second `rand` and a k-d tree crate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::move_check::{lerp, MoveChecker};

/// Effort of the planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RrtOptions {
    /// Extensions tried (both trees together) before the move is declared blocked.
    pub max_iterations: usize,
    /// Configurations checked for collisions (edges included) before the move is declared
    /// blocked: the budget that bounds a search's time whatever the cell.
    pub max_checks: usize,
    /// Longest tree edge, metres of body-point travel.
    pub step: f64,
    /// Random shortcut attempts on the found path.
    pub shortcut_attempts: usize,
    /// The trees' edges are checked at this many times the real resolution.
    pub explore_factor: f64,
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            max_iterations: 10_000,
            max_checks: 20_000,
            step: 0.2,
            shortcut_attempts: 100,
            explore_factor: 10.0,
        }
    }
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parent: Vec<usize>,
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

impl Tree {
    fn new(root: &[f64]) -> Tree {
        Tree {
            nodes: vec![root.to_vec()],
            parent: vec![usize::MAX],
        }
    }

    fn nearest(&self, checker: &MoveChecker, q: &[f64]) -> usize {
        (0..self.nodes.len())
            .min_by(|&a, &b| {
                checker
                    .bound
                    .along(&self.nodes[a], q)
                    .total_cmp(&checker.bound.along(&self.nodes[b], q))
            })
            .expect("a tree has its root")
    }

    /// One step from the nearest node towards `target`.
    fn extend(&mut self, checker: &MoveChecker, target: &[f64], step: f64, used: &mut usize) -> Extend {
        let near = self.nearest(checker, target);
        let d = checker.bound.along(&self.nodes[near], target);
        let (new, reached) = if d <= step {
            (target.to_vec(), true)
        } else {
            (lerp(&self.nodes[near], target, step / d), false)
        };
        if checker
            .segment_collision_counted(&self.nodes[near], &new, used)
            .is_some()
        {
            return Extend::Trapped;
        }
        self.nodes.push(new);
        self.parent.push(near);
        let id = self.nodes.len() - 1;
        if reached {
            Extend::Reached(id)
        } else {
            Extend::Advanced(id)
        }
    }

    /// Root → node `id`.
    fn path_to(&self, mut id: usize) -> Vec<Vec<f64>> {
        let mut p = Vec::new();
        while id != usize::MAX {
            p.push(self.nodes[id].clone());
            id = self.parent[id];
        }
        p.reverse();
        p
    }
}

/// A collision-free path `start → … → goal` (waypoints, both ends included) inside the
/// chain's limits, or `None` within the budget. Deterministic for a given `seed`. For a move
/// whose straight segment is blocked: the caller has checked it (see [`plan_move`](super::moves::plan_move)).
pub fn connect(
    checker: &MoveChecker,
    start: &[f64],
    goal: &[f64],
    options: &RrtOptions,
    seed: u64,
) -> Option<Vec<Vec<f64>>> {
    if checker.collision(start).is_some() || checker.collision(goal).is_some() {
        return None;
    }
    let limits = checker.model.chain().limits();
    let explore = checker.coarser(options.explore_factor);
    let found = search(checker, &explore, start, goal, &limits, options, seed);
    checker.count(explore.checks());
    found
}

fn search(
    checker: &MoveChecker,
    explore: &MoveChecker,
    start: &[f64],
    goal: &[f64],
    limits: &[[f64; 2]],
    options: &RrtOptions,
    seed: u64,
) -> Option<Vec<Vec<f64>>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut trees = [Tree::new(start), Tree::new(goal)];
    // trees[0] grows from `start` while `swapped` is false.
    let mut swapped = false;
    let mut used = 0;
    for _ in 0..options.max_iterations {
        if used > options.max_checks {
            break;
        }
        let sample: Vec<f64> = limits
            .iter()
            .map(|[lo, hi]| if hi > lo { rng.random_range(*lo..=*hi) } else { *lo })
            .collect();
        let [a, b] = &mut trees;
        let new = match a.extend(explore, &sample, options.step, &mut used) {
            Extend::Trapped => None,
            Extend::Advanced(id) | Extend::Reached(id) => Some(id),
        };
        if let Some(id) = new {
            let target = a.nodes[id].clone();
            // Connect: extend b towards the new node until it is reached or blocked.
            loop {
                match b.extend(explore, &target, options.step, &mut used) {
                    Extend::Trapped => break,
                    Extend::Advanced(_) => continue,
                    Extend::Reached(bid) => {
                        let mut from_a = a.path_to(id);
                        let mut from_b = b.path_to(bid);
                        from_b.pop(); // the meeting node is in both
                        from_b.reverse();
                        from_a.extend(from_b);
                        if swapped {
                            from_a.reverse();
                        }
                        // Accepted only if it holds at the real resolution; else the trees
                        // grow on (the meeting edge that failed stays, rarely matters).
                        let fine_free = from_a.windows(2).all(|w| {
                            checker
                                .segment_collision_counted(&w[0], &w[1], &mut used)
                                .is_none()
                        });
                        if fine_free {
                            return Some(shortcut(checker, from_a, options.shortcut_attempts, &mut rng));
                        }
                        break;
                    }
                }
            }
        }
        trees.swap(0, 1);
        swapped = !swapped;
    }
    None
}

/// Random shortcuts: join two waypoints directly where that segment is free, dropping those
/// between; then drop every waypoint whose neighbours see each other. Never longer (in the
/// travel metric) than the given path.
pub fn shortcut(
    checker: &MoveChecker,
    mut path: Vec<Vec<f64>>,
    attempts: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    for _ in 0..attempts {
        if path.len() < 3 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if checker.segment_free(&path[i], &path[j]) {
            path.drain(i + 1..j);
        }
    }
    let mut k = 1;
    while k + 1 < path.len() {
        if checker.segment_free(&path[k - 1], &path[k + 1]) {
            path.remove(k);
        } else {
            k += 1;
        }
    }
    path
}
