//! A certified lower bound on the distance between a triangle mesh (the part) and a convex
//! body (a stage link, the sensor housing): a best-first search of a box hierarchy over the
//! mesh's triangles, each box and each triangle bounded from below by Gilbert's iteration
//! against the body's own support map (every step certifies `distance ≥ u·w`).
//!
//! Not parry's composite-shape distance, for two reasons measured on the part meshes:
//! - it bounds each node by the gap between the node's box and the body's *bounding box* in
//!   the mesh's frame; a link turned obliquely to the part has a box far larger than itself,
//!   so near the part hardly a node is pruned and GJK runs on thousands of triangles (70 % of
//!   a rabbit plan's time went to the move check's distances);
//! - its GJK answers 0 for a cuboid or cylinder a few millimetres below the gear's flat
//!   bottom (the closest points it reports with it lie 4 mm apart, and its own intersection
//!   test says the pair is apart), which stalls the move check at its smallest step.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Vector3;
use parry3d::math::{Pose as PPose, Vector as PVec};
use parry3d::shape::{Shape, TriMesh};

/// Triangles per leaf.
const LEAF: usize = 8;

/// Gilbert steps per box.
const NODE_STEPS: usize = 10;

/// Gilbert steps per triangle.
const TRIANGLE_STEPS: usize = 24;

#[derive(Clone, Copy, Debug)]
struct Node {
    centre: Vector3<f64>,
    half: Vector3<f64>,
    /// `triangles[start..end]` are this node's triangles.
    start: u32,
    end: u32,
    /// Index of the second child (the first follows this node); 0 for a leaf.
    second: u32,
}

/// A box hierarchy over one mesh's triangles, for [`MeshDistance::lower_bound`].
#[derive(Clone, Debug)]
pub(crate) struct MeshDistance {
    nodes: Vec<Node>,
    /// The mesh's triangles in f64, in leaf order: a leaf reads consecutive memory, and a
    /// search converts nothing.
    triangles: Vec<[Vector3<f64>; 3]>,
}

impl MeshDistance {
    /// The hierarchy of `mesh`: triangles split at the median of their centroids along the
    /// box's longest side.
    pub(crate) fn of(mesh: &TriMesh) -> Self {
        let corners: Vec<[Vector3<f64>; 3]> = (0..mesh.num_triangles() as u32)
            .map(|i| {
                let t = mesh.triangle(i);
                [t.a, t.b, t.c].map(|v| Vector3::new(v.x as f64, v.y as f64, v.z as f64))
            })
            .collect();
        let mut order: Vec<u32> = (0..corners.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * corners.len().div_ceil(LEAF) + 1);
        if !corners.is_empty() {
            build(&corners, &mut order, 0, &mut nodes);
        }
        let triangles = order.iter().map(|&k| corners[k as usize]).collect();
        MeshDistance { nodes, triangles }
    }

    /// A lower bound on the distance between the mesh given to [`of`](Self::of), at
    /// `mesh_pose`, and the convex `body` at `body_pose` (mostly within a tenth of it, see the
    /// tests). `None` when `body` has no support map.
    pub(crate) fn lower_bound(&self, mesh_pose: &PPose, body: &dyn Shape, body_pose: &PPose) -> Option<f64> {
        self.search(mesh_pose, body, body_pose, f64::INFINITY)
    }

    /// Does the bound of [`lower_bound`](Self::lower_bound) prove the mesh and the body
    /// farther apart than `distance`? The same answer (see [`Self::search`]), from a search
    /// that leaves every box farther than `distance` unopened: most of the pose check's
    /// pairs are a few centimetres apart, where the root's children settle them.
    pub(crate) fn farther_than(
        &self,
        mesh_pose: &PPose,
        body: &dyn Shape,
        body_pose: &PPose,
        distance: f64,
    ) -> bool {
        self.search(mesh_pose, body, body_pose, distance)
            .is_some_and(|d| d > distance)
    }

    /// The best-first search behind both queries: boxes are opened nearest first, and a box
    /// whose bound reaches the least triangle bound found is pruned. `cap` (∞ for the bound
    /// itself) asks only whether the bound exceeds it: a box bounded beyond `cap` is left
    /// unopened (its bound stands in for its triangles'), and the search ends at the first
    /// triangle within `cap`. Either way the result is a lower bound on the distance; and
    /// when the uncapped search's result exceeds `cap` this one's does too, since every box
    /// the uncapped one pruned lay beyond its result, hence beyond `cap`, and is pruned here
    /// as well. The converse can differ only where a box the uncapped search opened (and
    /// found a looser triangle bound in) lies beyond `cap`: a proof, not a guess, that the
    /// pair is apart.
    ///
    /// Each box's and triangle's iteration stops as soon as its bound decides what the
    /// search does with it ([`Stop`]): a box at or beyond the least triangle bound is pruned
    /// and one beyond `cap` is left unopened, whatever more steps would add; a triangle at or
    /// beyond the least bound leaves it as it is. So with `cap` ∞ the result is the bound
    /// the full iterations give, bit for bit.
    fn search(&self, mesh_pose: &PPose, body: &dyn Shape, body_pose: &PPose, cap: f64) -> Option<f64> {
        let map = body.as_support_map()?;
        let pos12 = mesh_pose.inv_mul(body_pose);
        let support = |d: &Vector3<f64>| -> Vector3<f64> {
            // parry's support in the transformed frame (`Pose * Vector` would only turn it).
            let p = map.support_point(&pos12, PVec::new(d.x as f32, d.y as f32, d.z as f32));
            Vector3::new(p.x as f64, p.y as f64, p.z as f64)
        };
        let t = pos12.translation;
        let inside = Vector3::new(t.x as f64, t.y as f64, t.z as f64);
        let box_bound = |node: &Node, best: f64| {
            let box_support = |d: &Vector3<f64>| node.centre + box_corner_along(&node.half, d);
            let decided = |d: f64| d >= best || d > cap;
            gilbert_bound(
                &inside,
                &node.centre,
                &support,
                &box_support,
                NODE_STEPS,
                &Stop::When(&decided),
            )
        };
        // The least triangle bound found, and the least bound of a box left unopened
        // because it lies beyond `cap`.
        let (mut best, mut unopened) = (f64::INFINITY, f64::INFINITY);
        let mut queue = BinaryHeap::new();
        if let Some(root) = self.nodes.first() {
            let lower = box_bound(root, best);
            if lower > cap {
                unopened = lower;
            } else {
                queue.push(Visit(lower, 0));
            }
        }
        while let Some(Visit(lower, i)) = queue.pop() {
            if lower >= best {
                break;
            }
            let node = &self.nodes[i];
            if node.second == 0 {
                for corners in &self.triangles[node.start as usize..node.end as usize] {
                    let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
                    let triangle_support = |d: &Vector3<f64>| {
                        *corners
                            .iter()
                            .max_by(|a, b| a.dot(d).total_cmp(&b.dot(d)))
                            .expect("three corners")
                    };
                    let at_least_best = |d: f64| d >= best;
                    let stop = Stop::When(&at_least_best);
                    let bound = gilbert_bound(
                        &inside,
                        &centroid,
                        &support,
                        &triangle_support,
                        TRIANGLE_STEPS,
                        &stop,
                    );
                    best = best.min(bound);
                }
                if cap.is_finite() && best <= cap {
                    // The result can only be smaller: within `cap`, which is all a capped
                    // search asks.
                    return Some(best);
                }
                continue;
            }
            for child in [i + 1, node.second as usize] {
                let lower = box_bound(&self.nodes[child], best);
                if lower < best {
                    if lower > cap {
                        unopened = unopened.min(lower);
                    } else {
                        queue.push(Visit(lower, child));
                    }
                }
            }
        }
        let bound = best.min(unopened);
        bound.is_finite().then_some(bound)
    }
}

/// A node to visit and the lower bound of its distance, smallest bound first.
struct Visit(f64, usize);

impl PartialEq for Visit {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Visit {}
impl PartialOrd for Visit {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Visit {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: the heap pops its greatest, and the nearest node must come first.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// Builds the subtree over `order[start..end]` and returns nothing; children follow their
/// parent (the first at once, the second at `second`).
fn build(corners: &[[Vector3<f64>; 3]], order: &mut [u32], start: usize, nodes: &mut Vec<Node>) {
    let end = start + order.len();
    let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
    for &k in order.iter() {
        for c in &corners[k as usize] {
            lo = lo.inf(c);
            hi = hi.sup(c);
        }
    }
    let me = nodes.len();
    nodes.push(Node {
        centre: (lo + hi) * 0.5,
        half: (hi - lo) * 0.5,
        start: start as u32,
        end: end as u32,
        second: 0,
    });
    if order.len() <= LEAF {
        return;
    }
    let axis = (hi - lo).imax();
    let centroid = |k: u32| corners[k as usize].iter().map(|c| c[axis]).sum::<f64>();
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |a, b| centroid(*a).total_cmp(&centroid(*b)).then(a.cmp(b)));
    let (first, second) = order.split_at_mut(mid);
    build(corners, first, start, nodes);
    nodes[me].second = nodes.len() as u32;
    build(corners, second, start + mid, nodes);
}

/// The corner of the origin-centred box of half extents `half` farthest along `d`: the box's
/// support.
fn box_corner_along(half: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
    half.zip_map(d, |h, d| if d >= 0.0 { h } else { -h })
}

/// When [`gilbert_bound`] may stop before its steps run out: its callers ask a question of
/// the bound (is the pair beyond the clearance, does a box need opening), and once the bound
/// answers it, more steps cannot change the answer.
#[derive(Clone, Copy)]
pub(crate) enum Stop<'a> {
    /// At the first bound for which this holds: it must answer the caller as every larger
    /// bound would (hold for every bound above one it holds for). [`Stop::NEVER`] never holds.
    When(&'a dyn Fn(f64) -> bool),
    /// The caller asks only whether the bound exceeds this distance: once it does, or once it
    /// certainly never will.
    Above(f64),
}

#[cfg(test)]
impl Stop<'static> {
    /// Every step is taken (unless the iteration converges): the value itself matters.
    pub(crate) const NEVER: Stop<'static> = Stop::When(&|_| false);
}

impl Stop<'_> {
    fn answered(&self, bound: f64) -> bool {
        match self {
            Stop::When(answered) => answered(bound),
            Stop::Above(distance) => bound > *distance,
        }
    }

    /// No bound at or below this answers the caller any differently (−∞ but for `Above`).
    fn only_above(&self) -> f64 {
        match self {
            Stop::Above(distance) => *distance,
            _ => f64::NEG_INFINITY,
        }
    }
}

/// How far below [`Stop::Above`]'s distance the difference's nearest point found must come before
/// the iteration gives up: far above the rounding of the steps' sums (~1e-16 of metres).
const HOPELESS_MARGIN: f64 = 1e-9;

/// A lower bound on the distance between two convex sets given by their support functions
/// (`support_a(d)`: the point of A farthest along `d`) and a point inside each: Gilbert's
/// iteration on the Minkowski difference `A − B`, each step certifying `distance ≥ u·w` for
/// the support `w` of the difference against `u`, so the bound holds however early it stops.
/// Less a micrometre for the f32 support points of parry's shapes; at least 0.
///
/// `stop` ends it early: at the first bound that answers the caller, or — for a caller that
/// asks only whether the bound exceeds a distance — once the iterate `x`, a point of `A − B`,
/// is nearer than that: every certificate, past or to come, is at most `|x|`. Either way the
/// caller's answer is the one all the steps would give.
pub(crate) fn gilbert_bound(
    inside_a: &Vector3<f64>,
    inside_b: &Vector3<f64>,
    support_a: &impl Fn(&Vector3<f64>) -> Vector3<f64>,
    support_b: &impl Fn(&Vector3<f64>) -> Vector3<f64>,
    steps: usize,
    stop: &Stop,
) -> f64 {
    // The difference's point farthest along −u: A's farthest along −u less B's along u.
    let lowest = |u: &Vector3<f64>| support_a(&-u) - support_b(u);
    let start = inside_a - inside_b;
    let mut x = lowest(&start.try_normalize(1e-15).unwrap_or_else(Vector3::x));
    let mut best = 0.0f64;
    let bound = |best: f64| (best - 1e-6).max(0.0);
    for _ in 0..steps {
        let norm = x.norm();
        if norm <= 0.0 || bound(norm) < stop.only_above() - HOPELESS_MARGIN {
            break;
        }
        let u = x / norm;
        let w = lowest(&u);
        let certified = u.dot(&w);
        if certified > best {
            best = certified;
            if stop.answered(bound(best)) {
                break;
            }
        }
        if norm - certified <= 1e-9 {
            break;
        }
        let step = x - w;
        let gamma = (x.dot(&step) / step.norm_squared()).clamp(0.0, 1.0);
        x -= step * gamma;
    }
    bound(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alignment::model_samples::closest_on_triangle;
    use nalgebra::Point3;
    use parry3d::shape::Ball;
    use rand::{Rng, SeedableRng};

    fn gear_mesh() -> TriMesh {
        let s = crate::test_support::example_surface("gear");
        let vertices = s
            .vertices
            .iter()
            .map(|p| PVec::new(p.x as f32, p.y as f32, p.z as f32))
            .collect();
        TriMesh::new(vertices, s.triangles.clone()).expect("the gear is a mesh")
    }

    /// A ball placed near the gear: the gear's pose, the ball's pose and radius, and the exact
    /// distance between them (ball centre to the nearest triangle, less the radius).
    struct BallNearGear {
        mesh_pose: PPose,
        body_pose: PPose,
        ball: Ball,
        exact: f64,
    }

    /// `n` balls placed across the gear's box and 2 cm around it, radii 1 to 10 mm (seeded).
    fn balls_near_the_gear(mesh: &TriMesh, n: usize, seed: u64) -> Vec<BallNearGear> {
        let triangles: Vec<[Vector3<f64>; 3]> = (0..mesh.num_triangles() as u32)
            .map(|k| {
                let t = mesh.triangle(k);
                [t.a, t.b, t.c].map(|v| Vector3::new(v.x as f64, v.y as f64, v.z as f64))
            })
            .collect();
        let aabb = mesh.local_aabb();
        let (lo, hi) = (aabb.mins, aabb.maxs);
        let mesh_pose = PPose::from_parts(
            PVec::new(0.1, -0.2, 0.05),
            parry3d::math::Rot3::from_scaled_axis(PVec::new(0.3, -0.2, 0.9)),
        );
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let r = rng.random_range(0.001..0.01f32);
                let centre = PVec::new(
                    rng.random_range(lo.x - 0.02..hi.x + 0.02),
                    rng.random_range(lo.y - 0.02..hi.y + 0.02),
                    rng.random_range(lo.z - 0.02..hi.z + 0.02),
                );
                let body_pose = mesh_pose * PPose::from_translation(centre);
                // The centre as the search sees it, in the mesh's frame.
                let c = mesh_pose.inv_mul(&body_pose).translation;
                let c = Vector3::new(c.x as f64, c.y as f64, c.z as f64);
                let exact = triangles
                    .iter()
                    .map(|t| {
                        let corners = t.map(Point3::from);
                        (closest_on_triangle(&Point3::from(c), &corners).coords - c).norm()
                    })
                    .fold(f64::INFINITY, f64::min)
                    - r as f64;
                BallNearGear {
                    mesh_pose,
                    body_pose,
                    ball: Ball::new(r),
                    exact,
                }
            })
            .collect()
    }

    /// Balls placed across the gear, touching it, just clear of it and centimetres off: the
    /// bound never exceeds the exact distance and, nine times in ten, comes within a tenth of
    /// it (Gilbert's iteration closes in slowly on an edge or a face: the bound errs low,
    /// which costs the move check shorter steps or parry's query).
    #[test]
    fn bounds_hold_and_come_close_on_balls_around_the_gear() {
        let mesh = gear_mesh();
        let search = MeshDistance::of(&mesh);
        let (mut near, mut apart, mut clear, mut close) = (0, 0, 0, 0);
        for (trial, b) in balls_near_the_gear(&mesh, 400, 3).iter().enumerate() {
            let exact = b.exact;
            let bound = search.lower_bound(&b.mesh_pose, &b.ball, &b.body_pose).unwrap();
            assert!(bound <= exact.max(0.0) + 1e-7, "trial {trial}: {bound} > {exact}");
            if exact > 0.0 {
                clear += 1;
                close += usize::from(bound >= 0.9 * exact - 2e-5);
            }
            if exact.abs() < 0.003 {
                near += 1;
            } else {
                apart += 1;
            }
        }
        assert!(near > 20 && apart > 100, "{near} near, {apart} apart");
        assert!(close * 10 >= clear * 9, "{close} of {clear} within a tenth");
    }

    /// The search that opens no box beyond a distance answers as the bound does: wherever the
    /// bound proves a ball farther than the distance, so does `farther_than`, and wherever
    /// `farther_than` says so the exact distance is farther (a proof, never a guess). Both
    /// answers occur at every distance asked, from touching to centimetres.
    #[test]
    fn a_search_capped_at_a_distance_answers_as_the_bound_does() {
        let mesh = gear_mesh();
        let search = MeshDistance::of(&mesh);
        for distance in [1e-4, 1e-3, 3e-3, 1e-2] {
            let (mut farther, mut not) = (0, 0);
            for (trial, b) in balls_near_the_gear(&mesh, 300, 11).iter().enumerate() {
                let bound = search.lower_bound(&b.mesh_pose, &b.ball, &b.body_pose).unwrap();
                let far = search.farther_than(&b.mesh_pose, &b.ball, &b.body_pose, distance);
                if bound > distance {
                    assert!(far, "trial {trial} at {distance}: the bound {bound} says farther");
                }
                if far {
                    assert!(
                        b.exact > distance,
                        "trial {trial} at {distance}: exact {}",
                        b.exact
                    );
                    farther += 1;
                } else {
                    not += 1;
                }
            }
            assert!(
                farther > 20 && not > 20,
                "{distance}: {farther} farther, {not} not"
            );
        }
    }

    /// Gilbert's iteration stopped by a question gives the full iteration's answer to it:
    /// whether the bound exceeds a distance ([`Stop::Above`]), and whether it reaches a
    /// threshold ([`Stop::When`]); a ball against a box, at distances from touching to metres.
    #[test]
    fn an_iteration_stopped_early_answers_as_the_full_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut stopped, mut above, mut below) = (0, 0, 0);
        for _ in 0..500 {
            let (c, r) = random_ball(&mut rng, 4.0);
            let support = |d: &Vector3<f64>| c + d.normalize() * r;
            let bound = |stop: &Stop| gilbert_bound(&c, &Vector3::zeros(), &support, &box_support, 32, stop);
            let full = bound(&Stop::NEVER);
            let distance = rng.random_range(0.0..2.0);
            let early = bound(&Stop::Above(distance));
            assert_eq!(
                early > distance,
                full > distance,
                "{early} / {full} at {distance}"
            );
            assert!(early <= full);
            let reaches = |b: f64| b >= distance;
            let early = bound(&Stop::When(&reaches));
            assert_eq!(
                early >= distance,
                full >= distance,
                "{early} / {full} at {distance}"
            );
            stopped += usize::from(early < full);
            if full > distance {
                above += 1;
            } else {
                below += 1;
            }
        }
        assert!(
            above > 50 && below > 50 && stopped > 50,
            "{above} above, {below} below, {stopped} stopped early"
        );
    }

    /// The half extents of the box centred at the origin that the ball tests measure against.
    const BOX_HALF: Vector3<f64> = Vector3::new(1.0, 2.0, 0.5);

    /// The support of the box of [`BOX_HALF`].
    fn box_support(d: &Vector3<f64>) -> Vector3<f64> {
        box_corner_along(&BOX_HALF, d)
    }

    /// A ball's centre, in the cube of half side `reach` about the origin, and its radius.
    fn random_ball(rng: &mut rand_chacha::ChaCha8Rng, reach: f64) -> (Vector3<f64>, f64) {
        let c = Vector3::from_fn(|_, _| rng.random_range(-reach..reach));
        (c, rng.random_range(0.1..1.0))
    }

    #[test]
    fn box_bounds_never_exceed_the_distance_to_the_box() {
        // A box against a ball (support: centre + r·d/|d|): the exact distance is known.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut within_a_tenth, mut apart) = (0, 0);
        for _ in 0..500 {
            let (c, r) = random_ball(&mut rng, 5.0);
            let support = |d: &Vector3<f64>| c + d.normalize() * r;
            let nearest = c.zip_map(&BOX_HALF, |x, h| x.clamp(-h, h));
            let exact = ((c - nearest).norm() - r).max(0.0);
            let bound = gilbert_bound(
                &c,
                &Vector3::zeros(),
                &support,
                &box_support,
                NODE_STEPS,
                &Stop::NEVER,
            );
            assert!(bound <= exact + 1e-12, "{bound} > {exact}");
            if exact > 0.0 {
                apart += 1;
                within_a_tenth += usize::from(bound >= 0.9 * exact - 1e-6);
            }
        }
        // A bound, and a useful one: most come within a tenth of the distance.
        assert!(
            within_a_tenth * 10 >= apart * 9,
            "{within_a_tenth} of {apart} within 10 %"
        );
    }
}
