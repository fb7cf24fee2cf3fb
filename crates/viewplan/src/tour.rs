//! The tour (design §7): visit the chosen configurations from the home configuration and
//! back, minimising travel time. A move takes `max_l |Δq_l| / v_l` (the joints move together,
//! the slowest sets the pace) plus a settle time. Up to 12 poses the tour is exact
//! (Held–Karp dynamic programming); above, 2-opt plus Or-opt local search from the
//! nearest-neighbour tour, the given order and seeded random restarts, keeping the best —
//! so it is never longer than the given (unordered) sequence.
//!
//! Ours because no TSP crate fits: the maintained ones are GPL or placeholders.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::Serialize;

/// Options of [`plan_tour`].
#[derive(Clone, Copy, Debug)]
pub struct TourOptions {
    /// Seconds added to every move.
    pub settle_time: f64,
    /// Random restarts of the local search (above the exact size).
    pub restarts: usize,
    pub seed: u64,
    /// Largest number of poses solved exactly.
    pub exact_up_to: usize,
}

impl Default for TourOptions {
    fn default() -> Self {
        TourOptions {
            settle_time: 0.5,
            restarts: 16,
            seed: 0,
            exact_up_to: 12,
        }
    }
}

/// A visiting order.
#[derive(Clone, Debug, Serialize)]
pub struct Tour {
    /// Indices into the configurations, in visiting order (home is implied at both ends).
    pub order: Vec<usize>,
    /// Home → poses in `order` → home, seconds.
    pub time: f64,
    /// Home → poses in the given order → home, seconds.
    pub unordered_time: f64,
    /// Proven shortest (Held–Karp).
    pub exact: bool,
}

/// Time to move from `a` to `b`: the slowest joint's travel plus the settle time.
pub fn move_time(a: &[f64], b: &[f64], velocities: &[f64], settle: f64) -> f64 {
    a.iter()
        .zip(b)
        .zip(velocities)
        .map(|((x, y), v)| (x - y).abs() / v)
        .fold(0.0, f64::max)
        + settle
}

/// Cost matrix over home (node 0) and the configurations (nodes 1..).
fn costs(home: &[f64], configs: &[Vec<f64>], velocities: &[f64], settle: f64) -> Vec<Vec<f64>> {
    let nodes: Vec<&[f64]> = std::iter::once(home)
        .chain(configs.iter().map(|c| c.as_slice()))
        .collect();
    nodes
        .iter()
        .map(|a| {
            nodes
                .iter()
                .map(|b| move_time(a, b, velocities, settle))
                .collect()
        })
        .collect()
}

/// Length of home → `order` (node numbers ≥ 1) → home.
fn length(c: &[Vec<f64>], order: &[usize]) -> f64 {
    let mut t = 0.0;
    let mut at = 0;
    for &n in order {
        t += c[at][n];
        at = n;
    }
    t + c[at][0]
}

/// Held–Karp: the exact shortest closed tour from node 0 through all nodes.
fn held_karp(c: &[Vec<f64>]) -> Vec<usize> {
    let k = c.len() - 1;
    if k == 0 {
        return Vec::new();
    }
    let full = 1usize << k;
    let mut dp = vec![f64::INFINITY; full * k];
    let mut parent = vec![usize::MAX; full * k];
    for j in 0..k {
        dp[(1 << j) * k + j] = c[0][j + 1];
    }
    for mask in 1..full {
        for j in 0..k {
            let here = dp[mask * k + j];
            if mask >> j & 1 == 0 || !here.is_finite() {
                continue;
            }
            for nxt in 0..k {
                if mask >> nxt & 1 == 1 {
                    continue;
                }
                let m2 = mask | 1 << nxt;
                let v = here + c[j + 1][nxt + 1];
                if v < dp[m2 * k + nxt] {
                    dp[m2 * k + nxt] = v;
                    parent[m2 * k + nxt] = j;
                }
            }
        }
    }
    let last = (0..k)
        .min_by(|&a, &b| {
            (dp[(full - 1) * k + a] + c[a + 1][0]).total_cmp(&(dp[(full - 1) * k + b] + c[b + 1][0]))
        })
        .expect("k > 0");
    let mut order = Vec::with_capacity(k);
    let (mut mask, mut j) = (full - 1, last);
    while j != usize::MAX {
        order.push(j + 1);
        let p = parent[mask * k + j];
        mask &= !(1 << j);
        j = p;
    }
    order.reverse();
    order
}

/// 2-opt and Or-opt moves until none improves the tour.
fn local_search(c: &[Vec<f64>], order: &mut Vec<usize>) {
    let n = order.len();
    if n < 3 {
        return;
    }
    let mut best = length(c, order);
    loop {
        let mut improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n - 1 {
            for j in i + 1..n {
                order[i..=j].reverse();
                let l = length(c, order);
                if l < best - 1e-12 {
                    best = l;
                    improved = true;
                } else {
                    order[i..=j].reverse();
                }
            }
        }
        // Or-opt: move a segment of 1–3 poses elsewhere.
        for seg in 1..=3.min(n - 1) {
            let mut i = 0;
            while i + seg <= n {
                let piece: Vec<usize> = order[i..i + seg].to_vec();
                let mut rest: Vec<usize> = order[..i].iter().chain(&order[i + seg..]).copied().collect();
                let mut moved = false;
                for pos in 0..=rest.len() {
                    if pos == i {
                        continue;
                    }
                    rest.splice(pos..pos, piece.iter().copied());
                    let l = length(c, &rest);
                    if l < best - 1e-12 {
                        best = l;
                        *order = rest.clone();
                        improved = true;
                        moved = true;
                        break;
                    }
                    rest.drain(pos..pos + seg);
                }
                if !moved {
                    i += 1;
                }
            }
        }
        if !improved {
            break;
        }
    }
}

/// The visiting order of `configs`, from `home` and back, with the move time of
/// [`move_time`].
pub fn plan_tour(home: &[f64], configs: &[Vec<f64>], velocities: &[f64], opts: &TourOptions) -> Tour {
    plan_tour_over(&costs(home, configs, velocities, opts.settle_time), opts)
}

/// The visiting order over a cost matrix: `c[a][b]` is the time from node `a` to node `b`,
/// node 0 home, node `i + 1` configuration `i` (`settle_time` of the options is not used:
/// the costs hold everything). Costs need not be symmetric.
pub fn plan_tour_over(c: &[Vec<f64>], opts: &TourOptions) -> Tour {
    let k = c.len().saturating_sub(1);
    if k == 0 {
        return Tour {
            order: Vec::new(),
            time: 0.0,
            unordered_time: 0.0,
            exact: true,
        };
    }
    let given: Vec<usize> = (1..=k).collect();
    let unordered_time = length(c, &given);
    let (nodes, exact) = if k <= opts.exact_up_to {
        (held_karp(c), true)
    } else {
        let mut starts = vec![given.clone()];
        // Nearest neighbour from home.
        let mut nn = Vec::with_capacity(k);
        let mut left: Vec<usize> = given.clone();
        let mut at = 0;
        while !left.is_empty() {
            let (pos, _) = left
                .iter()
                .enumerate()
                .min_by(|a, b| c[at][*a.1].total_cmp(&c[at][*b.1]))
                .expect("non-empty");
            at = left.remove(pos);
            nn.push(at);
        }
        starts.push(nn);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed);
        for _ in 0..opts.restarts {
            let mut p = given.clone();
            p.shuffle(&mut rng);
            starts.push(p);
        }
        let mut best: Option<(f64, Vec<usize>)> = None;
        for mut s in starts {
            local_search(c, &mut s);
            let l = length(c, &s);
            if best.as_ref().is_none_or(|(b, _)| l < *b - 1e-12) {
                best = Some((l, s));
            }
        }
        (best.map(|b| b.1).unwrap_or_default(), false)
    };
    let time = length(c, &nodes);
    Tour {
        order: nodes.into_iter().map(|n| n - 1).collect(),
        time,
        unordered_time,
        exact,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    fn permutations(items: &[usize]) -> Vec<Vec<usize>> {
        if items.len() <= 1 {
            return vec![items.to_vec()];
        }
        let mut out = Vec::new();
        for i in 0..items.len() {
            let mut rest = items.to_vec();
            let x = rest.remove(i);
            for mut p in permutations(&rest) {
                p.insert(0, x);
                out.push(p);
            }
        }
        out
    }

    fn random_configs(rng: &mut rand_chacha::ChaCha8Rng, k: usize) -> Vec<Vec<f64>> {
        (0..k)
            .map(|_| {
                vec![
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-3.1..3.1),
                    rng.random_range(-1.0..1.0),
                ]
            })
            .collect()
    }

    #[test]
    fn held_karp_equals_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let v = [0.05, 60f64.to_radians(), 10f64.to_radians()];
        for k in 1..=7 {
            for _ in 0..5 {
                let configs = random_configs(&mut rng, k);
                let tour = plan_tour(&[0.0; 3], &configs, &v, &TourOptions::default());
                assert!(tour.exact);
                let c = costs(&[0.0; 3], &configs, &v, 0.5);
                let best = permutations(&(1..=k).collect::<Vec<_>>())
                    .iter()
                    .map(|p| length(&c, p))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (tour.time - best).abs() < 1e-9,
                    "k = {k}: {} vs {best}",
                    tour.time
                );
                let mut sorted = tour.order.clone();
                sorted.sort();
                assert_eq!(sorted, (0..k).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn heuristic_never_longer_than_unordered() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let v = [0.05, 60f64.to_radians(), 10f64.to_radians()];
        for k in [13, 20, 35] {
            let configs = random_configs(&mut rng, k);
            let tour = plan_tour(&[0.0; 3], &configs, &v, &TourOptions::default());
            assert!(!tour.exact);
            assert!(tour.time <= tour.unordered_time + 1e-12);
            let mut sorted = tour.order.clone();
            sorted.sort();
            assert_eq!(sorted, (0..k).collect::<Vec<_>>());
            let again = plan_tour(&[0.0; 3], &configs, &v, &TourOptions::default());
            assert_eq!(tour.order, again.order, "seeded: same tour");
        }
    }

    #[test]
    fn heuristic_is_close_to_exact_at_13_poses() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let v = [0.05, 60f64.to_radians(), 10f64.to_radians()];
        for _ in 0..3 {
            let configs = random_configs(&mut rng, 13);
            let heuristic = plan_tour(&[0.0; 3], &configs, &v, &TourOptions::default());
            let exact = plan_tour(
                &[0.0; 3],
                &configs,
                &v,
                &TourOptions {
                    exact_up_to: 13,
                    ..TourOptions::default()
                },
            );
            assert!(exact.exact && exact.time <= heuristic.time + 1e-9);
            assert!(
                heuristic.time <= 1.05 * exact.time,
                "heuristic {} vs exact {}",
                heuristic.time,
                exact.time
            );
        }
    }

    #[test]
    fn move_time_is_the_slowest_joint_plus_settle() {
        let t = move_time(&[0.0, 0.0], &[0.1, 1.0], &[0.05, 1.0], 0.5);
        assert!((t - 2.5).abs() < 1e-15);
    }
}
