//! Evenly spread surface samples (design §4, step 1): Poisson-disk sampling by weighted sample
//! elimination (Yuksel 2015). Draw many area-weighted random points on the inspectable faces,
//! then repeatedly remove the point most crowded by its neighbours until `N` remain. The ideal
//! Poisson-disk radius for `N` points on area `A` is `r_max = √(A / (2√3·N))` (hexagonal packing
//! of disks of radius `r_max`, neighbours `2·r_max` apart); elimination weighs neighbours closer
//! than `2·r_max` by `(1 − d / 2r_max)^8`. Yuksel's weight limiting is left out on purpose: on
//! curved parts with edges and thin walls it lets isolated close pairs survive (it clips the
//! weight of near neighbours), which the minimum-distance test below caught.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::surface::Surface;

/// A point on the part with the normal of the face it lies on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SurfaceSample {
    pub face: usize,
    pub point: [f64; 3],
    pub normal: [f64; 3],
}

impl SurfaceSample {
    pub fn point(&self) -> Point3<f64> {
        Point3::from(self.point)
    }
    pub fn normal(&self) -> Vector3<f64> {
        Vector3::from(self.normal)
    }
}

/// The ideal Poisson-disk radius `r_max = √(A / (2√3·N))` for `n` samples on area `area`.
pub fn ideal_poisson_radius(area: f64, n: usize) -> f64 {
    (area / (2.0 * 3f64.sqrt() * n as f64)).sqrt()
}

/// Area-weighted uniform random points on the inspectable faces.
pub fn random_surface_samples(surface: &Surface, count: usize, rng: &mut ChaCha8Rng) -> Vec<SurfaceSample> {
    let faces: Vec<usize> = (0..surface.face_count())
        .filter(|&i| surface.inspectable[i])
        .collect();
    if faces.is_empty() {
        return Vec::new();
    }
    let mut cumulative = Vec::with_capacity(faces.len());
    let mut total = 0.0;
    for &f in &faces {
        total += surface.areas[f];
        cumulative.push(total);
    }
    (0..count)
        .map(|_| {
            let u: f64 = rng.random::<f64>() * total;
            let k = cumulative.partition_point(|&c| c < u).min(faces.len() - 1);
            let f = faces[k];
            let [a, b, c] = surface.triangle(f);
            // Uniform point in a triangle: √r1 trick.
            let (r1, r2): (f64, f64) = (rng.random(), rng.random());
            let s = r1.sqrt();
            let p = a.coords * (1.0 - s) + b.coords * (s * (1.0 - r2)) + c.coords * (s * r2);
            SurfaceSample {
                face: f,
                point: p.into(),
                normal: surface.normals[f].into(),
            }
        })
        .collect()
}

/// Heap entry ordered by weight, ties broken by index (deterministic).
#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then_with(|| o.1.cmp(&self.1))
    }
}

/// Exactly `n` evenly spread samples of the inspectable surface (weighted sample
/// elimination). Fewer only if the surface has no inspectable face. Seeded.
pub fn poisson_disk_samples(
    surface: &Surface,
    n: usize,
    seed: u64,
    oversampling: usize,
) -> Vec<SurfaceSample> {
    if n == 0 {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = (n * oversampling.max(2)).max(n + 1);
    let dense = random_surface_samples(surface, m, &mut rng);
    if dense.len() <= n {
        return dense;
    }
    let area: f64 = surface.inspectable_area();
    let r_max = ideal_poisson_radius(area, n);
    let reach = 2.0 * r_max;
    let weight = |d: f64| (1.0 - d / reach).powi(8);
    // Neighbour lists through a uniform grid of cell size `reach`.
    let key = |p: &[f64; 3]| [0, 1, 2].map(|k| (p[k] / reach).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, s) in dense.iter().enumerate() {
        grid.entry(key(&s.point)).or_default().push(i);
    }
    let mut neighbours: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for (i, s) in dense.iter().enumerate() {
        let k = key(&s.point);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(cell) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &j in cell {
                            if j != i {
                                let d = (dense[j].point() - s.point()).norm();
                                if d < reach {
                                    neighbours[i].push((j, weight(d)));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let mut w: Vec<f64> = neighbours
        .iter()
        .map(|nb| nb.iter().map(|(_, x)| x).sum())
        .collect();
    let mut alive = vec![true; m];
    let mut heap: BinaryHeap<Entry> = (0..m).map(|i| Entry(w[i], i)).collect();
    let mut remaining = m;
    while remaining > n {
        let Some(Entry(wt, i)) = heap.pop() else { break };
        if !alive[i] || wt != w[i] {
            continue; // stale entry
        }
        alive[i] = false;
        remaining -= 1;
        for &(j, x) in &neighbours[i] {
            if alive[j] {
                w[j] -= x;
                heap.push(Entry(w[j], j));
            }
        }
    }
    dense
        .into_iter()
        .zip(alive)
        .filter(|(_, a)| *a)
        .map(|(s, _)| s)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::example_surface as example;

    fn min_distance(s: &[SurfaceSample]) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                best = best.min((s[i].point() - s[j].point()).norm());
            }
        }
        best
    }

    #[test]
    fn exactly_n_well_spread_samples() {
        for (name, n) in [
            ("gear", 50),
            ("hirth", 100),
            ("parallelepiped", 50),
            ("bracket", 100),
        ] {
            let s = example(name);
            let samples = poisson_disk_samples(&s, n, 3, 20);
            assert_eq!(samples.len(), n, "{name}");
            assert!(
                samples.iter().all(|x| s.inspectable[x.face]),
                "{name}: samples on inspectable faces"
            );
            // Minimum pairwise distance against the ideal Poisson-disk spacing 2·r_max,
            // r_max = √(A / (2√3·N)).
            let r = ideal_poisson_radius(s.inspectable_area(), n);
            let d = min_distance(&samples);
            assert!(
                d >= 0.7 * r,
                "{name}: min distance {d} < 0.7 × r_max = {}",
                0.7 * r
            );
        }
    }

    #[test]
    fn seeded_and_deterministic() {
        let s = example("gear");
        let a = poisson_disk_samples(&s, 30, 9, 20);
        let b = poisson_disk_samples(&s, 30, 9, 20);
        let c = poisson_disk_samples(&s, 30, 10, 20);
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
