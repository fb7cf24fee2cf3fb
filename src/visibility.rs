//! Which faces a sensor pose measures: the visibility predicate of DESIGN.md §3 (conditions
//! 1–5) and the visibility matrix `V ∈ {0,1}^{M×N}` (eq. 6), stored as one bit column per pose
//! (eq. 7: column `j` is `c(q_j)`).
//!
//! Every test runs in the object frame `O`. Cheap tests come first — depth of field, image
//! bounds, incidence, then the same for the projector — and only faces that pass them cast
//! shadow rays: one segment to the camera centre, then (if clear) one to the projector centre.
//! Segments start at `p_i + ε·n_i` with `ε = 1e-4 ×` the part's bounding-box diagonal.
//!
//! Ray casting uses `obvhs`'s compressed-wide BVH (CWBVH, the fastest CPU traverser measured
//! for this project, see the foundation issue) over the part's triangles, with early-exit
//! any-hit traversal. All segments of one pose share an origin (the camera or projector
//! centre), and faces are visited in BVH leaf order, so traversal stays cache-coherent. Cell
//! occluders (fixture, stage links, extra meshes) are placed per pose and tested in their own
//! frames: analytic boxes, cylinders and spheres, or a mesh with its own BVH.
//!
//! Poses are independent, so the matrix is computed in parallel over poses (rayon) and is
//! identical at any thread count.

use std::sync::Arc;

use glam::Vec3A;
use nalgebra::{Point3, Vector3};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use serde::Serialize;

use crate::geometry::{viewing_frame, Pose};
use crate::sensor::Sensor;
use crate::surface::Surface;

/// A set of faces (or any indices below `len`) as packed bits.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BitColumn {
    words: Vec<u64>,
    len: usize,
}

impl BitColumn {
    /// An empty set over `len` indices.
    pub fn new(len: usize) -> Self {
        BitColumn {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    /// The set of indices where `f` is true.
    pub fn from_fn(len: usize, f: impl Fn(usize) -> bool) -> Self {
        let mut c = BitColumn::new(len);
        for i in 0..len {
            if f(i) {
                c.set(i);
            }
        }
        c
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    pub fn get(&self, i: usize) -> bool {
        self.words[i >> 6] >> (i & 63) & 1 == 1
    }

    #[inline]
    pub fn set(&mut self, i: usize) {
        self.words[i >> 6] |= 1 << (i & 63);
    }

    /// Number of members.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Adds every member of `other`.
    pub fn union_with(&mut self, other: &BitColumn) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a |= b;
        }
    }

    /// Keeps only the members of `other`.
    pub fn intersect_with(&mut self, other: &BitColumn) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= b;
        }
    }

    /// Removes every member of `other`.
    pub fn subtract(&mut self, other: &BitColumn) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= !b;
        }
    }

    /// `|self ∩ other|`.
    pub fn count_and(&self, other: &BitColumn) -> usize {
        self.words
            .iter()
            .zip(&other.words)
            .map(|(a, b)| (a & b).count_ones() as usize)
            .sum()
    }

    /// `|self ∩ other ∩ mask|`.
    pub fn count_and3(&self, other: &BitColumn, mask: &BitColumn) -> usize {
        self.words
            .iter()
            .zip(&other.words)
            .zip(&mask.words)
            .map(|((a, b), m)| (a & b & m).count_ones() as usize)
            .sum()
    }

    /// The members, in increasing order.
    pub fn ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &word)| {
            let mut bits = word;
            std::iter::from_fn(move || {
                if bits == 0 {
                    return None;
                }
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                Some(w * 64 + b)
            })
        })
    }

    /// The packed words (bit `i` of word `w` is index `64·w + i`).
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

/// `V`: faces × poses, one bit column per pose.
#[derive(Clone, Debug, PartialEq)]
pub struct VisibilityMatrix {
    faces: usize,
    columns: Vec<BitColumn>,
}

impl VisibilityMatrix {
    /// A matrix with no poses yet.
    pub fn new(faces: usize) -> Self {
        VisibilityMatrix {
            faces,
            columns: Vec::new(),
        }
    }

    /// Builds a matrix from its columns (all of length `faces`).
    pub fn from_columns(faces: usize, columns: Vec<BitColumn>) -> Self {
        assert!(
            columns.iter().all(|c| c.len() == faces),
            "every column must have one bit per face"
        );
        VisibilityMatrix { faces, columns }
    }

    pub fn face_count(&self) -> usize {
        self.faces
    }

    pub fn pose_count(&self) -> usize {
        self.columns.len()
    }

    /// Column `j`: the faces pose `j` sees (`c(q_j)`, eq. 7).
    pub fn column(&self, j: usize) -> &BitColumn {
        &self.columns[j]
    }

    pub fn columns(&self) -> &[BitColumn] {
        &self.columns
    }

    pub fn push(&mut self, column: BitColumn) {
        assert_eq!(column.len(), self.faces);
        self.columns.push(column);
    }

    /// Replaces column `j` (used when a pose is refined).
    pub fn set_column(&mut self, j: usize, column: BitColumn) {
        assert_eq!(column.len(), self.faces);
        self.columns[j] = column;
    }

    /// `V[i, j]`.
    pub fn get(&self, face: usize, pose: usize) -> bool {
        self.columns[pose].get(face)
    }

    /// Faces seen by at least one pose of `subset`.
    pub fn union<'a>(&self, subset: impl IntoIterator<Item = &'a usize>) -> BitColumn {
        let mut u = BitColumn::new(self.faces);
        for &j in subset {
            u.union_with(&self.columns[j]);
        }
        u
    }

    /// Faces seen by any pose.
    pub fn union_all(&self) -> BitColumn {
        let mut u = BitColumn::new(self.faces);
        for c in &self.columns {
            u.union_with(c);
        }
        u
    }

    /// For each face, the number of poses that see it.
    pub fn face_hits(&self) -> Vec<u32> {
        let mut hits = vec![0u32; self.faces];
        for c in &self.columns {
            for i in c.ones() {
                hits[i] += 1;
            }
        }
        hits
    }
}

/// Share of the inspectable set `S` that a set of faces covers (DESIGN.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Coverage {
    /// Inspectable faces covered.
    pub faces: usize,
    /// `|covered ∩ S| / |S|`.
    pub count: f64,
    /// The same weighted by face area.
    pub area: f64,
}

/// The inspectable set `S` with face areas, for coverage figures.
#[derive(Clone, Debug)]
pub struct InspectableSet {
    pub mask: BitColumn,
    pub areas: Vec<f64>,
    pub total_area: f64,
    pub count: usize,
}

impl InspectableSet {
    pub fn of(surface: &Surface) -> Self {
        let mask = BitColumn::from_fn(surface.face_count(), |i| surface.inspectable[i]);
        InspectableSet {
            count: mask.count(),
            total_area: surface.inspectable_area(),
            areas: surface.areas.clone(),
            mask,
        }
    }

    /// `COV` of a set of seen faces: by count and by area.
    pub fn coverage(&self, seen: &BitColumn) -> Coverage {
        let mut area = 0.0;
        let mut faces = 0;
        for (w, (s, m)) in seen.words().iter().zip(self.mask.words()).enumerate() {
            let mut bits = s & m;
            faces += bits.count_ones() as usize;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                area += self.areas[w * 64 + b];
            }
        }
        Coverage {
            faces,
            count: if self.count == 0 {
                0.0
            } else {
                faces as f64 / self.count as f64
            },
            area: if self.total_area > 0.0 {
                area / self.total_area
            } else {
                0.0
            },
        }
    }
}

/// The shape of an occluder, in its own frame.
#[derive(Debug)]
pub enum OccluderShape {
    /// A box centred on its frame's origin, with these half extents.
    Cuboid { half_extents: Vector3<f64> },
    /// A solid cylinder about its frame's z axis, centred on the origin.
    Cylinder { radius: f64, half_height: f64 },
    /// A solid sphere about the origin.
    Sphere { radius: f64 },
    /// A triangle mesh with its own BVH.
    Mesh(TriangleBvh),
}

/// An occluder placed in the object frame: `pose` is the shape's frame in `O`.
#[derive(Clone, Debug)]
pub struct Occluder {
    pub shape: Arc<OccluderShape>,
    pub pose: Pose,
}

impl Occluder {
    pub fn new(shape: Arc<OccluderShape>, pose: Pose) -> Self {
        Occluder { shape, pose }
    }

    /// Does the segment `a → b` (object frame) pass through the occluder?
    pub fn blocks(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let inv = self.pose.inverse();
        let (a, b) = (inv * a, inv * b);
        let d = b - a;
        match &*self.shape {
            OccluderShape::Cuboid { half_extents } => {
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                for k in 0..3 {
                    let h = half_extents[k];
                    if d[k].abs() < 1e-300 {
                        if a[k].abs() > h {
                            return false;
                        }
                    } else {
                        let (mut ta, mut tb) = ((-h - a[k]) / d[k], (h - a[k]) / d[k]);
                        if ta > tb {
                            std::mem::swap(&mut ta, &mut tb);
                        }
                        t0 = t0.max(ta);
                        t1 = t1.min(tb);
                        if t0 > t1 {
                            return false;
                        }
                    }
                }
                true
            }
            OccluderShape::Cylinder { radius, half_height } => {
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                if d.z.abs() < 1e-300 {
                    if a.z.abs() > *half_height {
                        return false;
                    }
                } else {
                    let (mut ta, mut tb) = ((-half_height - a.z) / d.z, (half_height - a.z) / d.z);
                    if ta > tb {
                        std::mem::swap(&mut ta, &mut tb);
                    }
                    t0 = t0.max(ta);
                    t1 = t1.min(tb);
                }
                if t0 > t1 {
                    return false;
                }
                let qa = d.x * d.x + d.y * d.y;
                let qb = 2.0 * (a.x * d.x + a.y * d.y);
                let qc = a.x * a.x + a.y * a.y - radius * radius;
                interval_overlaps_quadratic(qa, qb, qc, t0, t1)
            }
            OccluderShape::Sphere { radius } => {
                let qa = d.norm_squared();
                let qb = 2.0 * a.coords.dot(&d);
                let qc = a.coords.norm_squared() - radius * radius;
                interval_overlaps_quadratic(qa, qb, qc, 0.0, 1.0)
            }
            OccluderShape::Mesh(bvh) => !bvh.segment_clear(&a, &b),
        }
    }
}

/// Is `q(t) = qa·t² + qb·t + qc ≤ 0` for some `t ∈ [t0, t1]`?
fn interval_overlaps_quadratic(qa: f64, qb: f64, qc: f64, t0: f64, t1: f64) -> bool {
    if qa < 1e-300 {
        return qc <= 0.0 || qb * t0 + qc <= 0.0 || qb * t1 + qc <= 0.0;
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return false;
    }
    let s = disc.sqrt();
    let (r0, r1) = ((-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa));
    r0 <= t1 && r1 >= t0
}

/// A triangle mesh in f32 with a CWBVH, for segment (shadow-ray) queries.
pub struct TriangleBvh {
    bvh: CwBvh,
    /// Triangles in BVH primitive order (so leaf ids index them directly).
    triangles: Vec<Triangle>,
    /// For each BVH primitive, the original triangle index.
    original: Vec<u32>,
}

impl std::fmt::Debug for TriangleBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TriangleBvh({} triangles)", self.triangles.len())
    }
}

impl TriangleBvh {
    /// Builds the BVH over triangles given by their corners.
    pub fn new(corners: &[[Point3<f64>; 3]]) -> Self {
        let to = |p: &Point3<f64>| Vec3A::new(p.x as f32, p.y as f32, p.z as f32);
        let tris: Vec<Triangle> = corners
            .iter()
            .map(|c| Triangle {
                v0: to(&c[0]),
                v1: to(&c[1]),
                v2: to(&c[2]),
            })
            .collect();
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let triangles = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
        let original = bvh.primitive_indices.clone();
        TriangleBvh {
            bvh,
            triangles,
            original,
        }
    }

    /// The triangles of a surface.
    pub fn of_surface(surface: &Surface) -> Self {
        let corners: Vec<_> = (0..surface.face_count()).map(|i| surface.triangle(i)).collect();
        TriangleBvh::new(&corners)
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Original triangle indices in BVH leaf order (spatially coherent).
    pub fn leaf_order(&self) -> &[u32] {
        &self.original
    }

    /// True when no triangle meets the closed segment `a → b`.
    #[inline]
    pub fn segment_clear(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        if self.triangles.is_empty() {
            return true;
        }
        let o = Vec3A::new(a.x as f32, a.y as f32, a.z as f32);
        let e = Vec3A::new(b.x as f32, b.y as f32, b.z as f32);
        // Unnormalised direction: t runs from 0 at `a` to 1 at `b`.
        let ray = Ray::new(o, e - o, 0.0, 1.0);
        self.bvh
            .ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
    }

    /// The nearest triangle hit by the ray `origin + t·dir` (`t > 0`): its original index and
    /// `t` (in units of `dir`). For rendering.
    pub fn closest_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>) -> Option<(usize, f64)> {
        if self.triangles.is_empty() {
            return None;
        }
        let o = Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32);
        let d = Vec3A::new(dir.x as f32, dir.y as f32, dir.z as f32);
        let ray = Ray::new(o, d, 1e-6, f32::INFINITY);
        let mut hit = obvhs::ray::RayHit::none();
        self.bvh
            .ray_traverse(ray, &mut hit, |ray, id| self.triangles[id].intersect(ray))
            .then(|| (self.original[hit.primitive_id as usize] as usize, hit.t as f64))
    }

    /// Brute-force reference for [`segment_clear`](Self::segment_clear): every triangle
    /// tested, in f64 (Möller–Trumbore, closed segment).
    pub fn segment_clear_brute_force(corners: &[[Point3<f64>; 3]], a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let d = b - a;
        !corners.iter().any(|[v0, v1, v2]| {
            let e1 = v1 - v0;
            let e2 = v2 - v0;
            let p = d.cross(&e2);
            let det = e1.dot(&p);
            if det.abs() < 1e-300 {
                return false;
            }
            let inv = 1.0 / det;
            let s = a - v0;
            let u = s.dot(&p) * inv;
            if !(0.0..=1.0).contains(&u) {
                return false;
            }
            let q = s.cross(&e1);
            let v = d.dot(&q) * inv;
            if v < 0.0 || u + v > 1.0 {
                return false;
            }
            let t = e2.dot(&q) * inv;
            (0.0..=1.0).contains(&t)
        })
    }
}

/// A sensor's viewing cone, with the constants of conditions 1–3 precomputed.
#[derive(Clone, Copy, Debug)]
struct Cone {
    tan_x: f64,
    tan_y: f64,
    near: f64,
    far: f64,
}

/// The visibility predicate for one part and one sensor.
pub struct Visibility {
    bvh: TriangleBvh,
    centroids: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    eps: f64,
    camera: Cone,
    projector: Option<(Cone, Pose)>,
    cos_max: f64,
}

impl Visibility {
    /// Builds the BVH of the part and precomputes the sensor's constants.
    pub fn new(surface: &Surface, sensor: &Sensor) -> Self {
        let camera = Cone {
            tan_x: (0.5 * sensor.camera.fov[0]).tan(),
            tan_y: (0.5 * sensor.camera.fov[1]).tan(),
            near: sensor.depth_of_field[0],
            far: sensor.depth_of_field[1],
        };
        let projector = sensor.projector.as_ref().map(|p| {
            (
                Cone {
                    tan_x: (0.5 * p.fov[0]).tan(),
                    tan_y: (0.5 * p.fov[1]).tan(),
                    near: 0.0,
                    far: f64::INFINITY,
                },
                p.in_camera(),
            )
        });
        Visibility {
            bvh: TriangleBvh::of_surface(surface),
            centroids: surface.centroids.clone(),
            normals: surface.normals.clone(),
            eps: 1e-4 * surface.diagonal(),
            camera,
            projector,
            cos_max: sensor.max_incidence.cos(),
        }
    }

    pub fn face_count(&self) -> usize {
        self.centroids.len()
    }

    /// The part's BVH (for rendering).
    pub fn bvh(&self) -> &TriangleBvh {
        &self.bvh
    }

    /// The shadow-ray offset `ε` (metres).
    pub fn epsilon(&self) -> f64 {
        self.eps
    }

    /// Conditions 1–3 for one device (camera or projector) at pose `device_in_object`
    /// (`world_to_device` is its inverse), without occlusion.
    #[inline]
    fn in_cone(
        &self,
        cone: &Cone,
        world_to_device: &Pose,
        centre: &Point3<f64>,
        p: &Point3<f64>,
        n: &Vector3<f64>,
    ) -> bool {
        let q = world_to_device * p;
        if !(q.z >= cone.near && q.z <= cone.far) || q.z <= 0.0 {
            return false;
        }
        if q.x.abs() > cone.tan_x * q.z || q.y.abs() > cone.tan_y * q.z {
            return false;
        }
        let u = centre - p;
        n.dot(&u) >= self.cos_max * u.norm()
    }

    #[inline]
    fn clear(&self, from: &Point3<f64>, to: &Point3<f64>, occluders: &[Occluder]) -> bool {
        self.bvh.segment_clear(from, to) && !occluders.iter().any(|o| o.blocks(from, to))
    }

    /// The visibility predicate (conditions 1–5) for a point `p` with unit normal `n` on the
    /// part, from the camera pose `camera_in_object` (`H_O_C`), with cell occluders.
    pub fn point_visible(
        &self,
        p: &Point3<f64>,
        n: &Vector3<f64>,
        camera_in_object: &Pose,
        occluders: &[Occluder],
    ) -> bool {
        let ctx = PoseContext::new(self, camera_in_object);
        self.visible_with(&ctx, p, n, occluders)
    }

    #[inline]
    fn visible_with(
        &self,
        ctx: &PoseContext,
        p: &Point3<f64>,
        n: &Vector3<f64>,
        occluders: &[Occluder],
    ) -> bool {
        if !self.in_cone(&self.camera, &ctx.to_camera, &ctx.camera_centre, p, n) {
            return false;
        }
        if let (Some((cone, _)), Some((to_p, centre))) = (&self.projector, &ctx.projector) {
            if !self.in_cone(cone, to_p, centre, p, n) {
                return false;
            }
        }
        let start = p + n * self.eps;
        if !self.clear(&ctx.camera_centre, &start, occluders) {
            return false;
        }
        if let Some((_, centre)) = &ctx.projector {
            if !self.clear(centre, &start, occluders) {
                return false;
            }
        }
        true
    }

    /// Column `c` of `V` for one camera pose: the faces it sees.
    pub fn column(&self, camera_in_object: &Pose, occluders: &[Occluder]) -> BitColumn {
        let ctx = PoseContext::new(self, camera_in_object);
        let mut col = BitColumn::new(self.face_count());
        for &i in self.bvh.leaf_order() {
            let i = i as usize;
            if self.visible_with(&ctx, &self.centroids[i], &self.normals[i], occluders) {
                col.set(i);
            }
        }
        col
    }

    /// The same column as [`column`](Self::column), with the faces split among threads: for
    /// one pose at a time (refinement), where parallelism over poses is not available.
    pub fn column_parallel(&self, camera_in_object: &Pose, occluders: &[Occluder]) -> BitColumn {
        let ctx = PoseContext::new(self, camera_in_object);
        let order = self.bvh.leaf_order();
        let chunk = order.len().div_ceil(32).max(256);
        let seen: Vec<Vec<u32>> = order
            .par_chunks(chunk)
            .map(|faces| {
                faces
                    .iter()
                    .copied()
                    .filter(|&i| {
                        let i = i as usize;
                        self.visible_with(&ctx, &self.centroids[i], &self.normals[i], occluders)
                    })
                    .collect()
            })
            .collect();
        let mut col = BitColumn::new(self.face_count());
        for i in seen.into_iter().flatten() {
            col.set(i as usize);
        }
        col
    }

    /// `V` for a list of camera poses sharing one set of occluders (parallel over poses).
    pub fn matrix(&self, poses: &[Pose], occluders: &[Occluder]) -> VisibilityMatrix {
        let columns = poses.par_iter().map(|p| self.column(p, occluders)).collect();
        VisibilityMatrix::from_columns(self.face_count(), columns)
    }

    /// `V` for poses that each carry their own occluder placement (a robot's links move).
    pub fn matrix_placed(&self, poses: &[(Pose, Vec<Occluder>)]) -> VisibilityMatrix {
        let columns = poses.par_iter().map(|(p, occ)| self.column(p, occ)).collect();
        VisibilityMatrix::from_columns(self.face_count(), columns)
    }
}

/// Per-pose constants: the camera (and projector) centre and inverse pose.
struct PoseContext {
    to_camera: Pose,
    camera_centre: Point3<f64>,
    projector: Option<(Pose, Point3<f64>)>,
}

impl PoseContext {
    fn new(vis: &Visibility, camera_in_object: &Pose) -> Self {
        let projector = vis.projector.as_ref().map(|(_, h_c_p)| {
            let h_o_p = camera_in_object * h_c_p;
            (h_o_p.inverse(), Point3::from(h_o_p.translation.vector))
        });
        PoseContext {
            to_camera: camera_in_object.inverse(),
            camera_centre: Point3::from(camera_in_object.translation.vector),
            projector,
        }
    }
}

/// `n` camera poses spread evenly (Fibonacci lattice) on a sphere of radius `distance` about
/// `centre`, each looking at the centre (viewing frame of DESIGN.md §4.3).
pub fn sphere_poses(centre: Point3<f64>, distance: f64, n: usize) -> Vec<Pose> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f64;
            let dir = Vector3::new(r * phi.cos(), r * phi.sin(), z);
            viewing_frame(centre + dir * distance, -dir)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{MeshOptions, RawMesh, Units, UpAxis};

    /// A closed cube of side 0.1 m centred at the origin (2 triangles per side), in metres.
    fn cube() -> Surface {
        let h = 0.05;
        let v = |x: f64, y: f64, z: f64| [x * h, y * h, z * h];
        let vertices = vec![
            v(-1., -1., -1.),
            v(1., -1., -1.),
            v(1., 1., -1.),
            v(-1., 1., -1.),
            v(-1., -1., 1.),
            v(1., -1., 1.),
            v(1., 1., 1.),
            v(-1., 1., 1.),
        ];
        let quads = [
            [0, 3, 2, 1],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [1, 2, 6, 5],
            [0, 4, 7, 3],
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        let raw = RawMesh { vertices, triangles };
        Surface::from_raw(
            raw,
            &MeshOptions {
                units: Units::M,
                up: UpAxis::PosZ,
                scale: 1.0,
            },
            "cube".into(),
            String::new(),
        )
        .unwrap()
    }

    fn camera_only(max_incidence_deg: f64) -> Sensor {
        Sensor {
            projector: None,
            max_incidence: max_incidence_deg.to_radians(),
            ..Default::default()
        }
    }

    fn seen(col: &BitColumn) -> Vec<usize> {
        col.ones().collect()
    }

    #[test]
    fn cube_head_on_sees_exactly_its_top() {
        let s = cube();
        let vis = Visibility::new(&s, &camera_only(60.0));
        // 0.5 m above the top face (z = 0.05), looking down.
        let pose = viewing_frame(Point3::new(0.0, 0.0, 0.55), -Vector3::z());
        let col = vis.column(&pose, &[]);
        let expect: Vec<usize> = (0..s.face_count()).filter(|&i| s.normals[i].z > 0.99).collect();
        assert_eq!(expect.len(), 2);
        assert_eq!(seen(&col), expect);
    }

    #[test]
    fn cube_diagonal_pose_sees_what_the_geometry_says() {
        let s = cube();
        // Camera on the (1, 0, 1) diagonal through the centre, 0.5 m away: the +x and +z
        // sides face it at 45°, the others at 90° or more. With θ_max = 60° exactly the four
        // triangles of +x and +z are seen; with θ_max = 40° none.
        let d = Vector3::new(1.0, 0.0, 1.0).normalize();
        let pose = viewing_frame(Point3::from(d * 0.5), -d);
        let vis = Visibility::new(&s, &camera_only(60.0));
        let col = vis.column(&pose, &[]);
        // Hand-computed: each centroid p of the +x side is at (0.05, ±0.0167, ±0.0167); the
        // direction to the camera makes an angle < 60° with (1,0,0) since the camera sits at
        // 45° and 0.5 m ≫ the cube. Same for +z.
        let expect: Vec<usize> = (0..s.face_count())
            .filter(|&i| s.normals[i].x > 0.99 || s.normals[i].z > 0.99)
            .collect();
        assert_eq!(expect.len(), 4);
        assert_eq!(seen(&col), expect);
        let vis40 = Visibility::new(&s, &camera_only(40.0));
        assert!(seen(&vis40.column(&pose, &[])).is_empty());
    }

    #[test]
    fn occluding_plate_hides_and_moved_aside_shows() {
        let s = cube();
        let vis = Visibility::new(&s, &camera_only(60.0));
        let pose = viewing_frame(Point3::new(0.0, 0.0, 0.55), -Vector3::z());
        let plate = Arc::new(OccluderShape::Cuboid {
            half_extents: Vector3::new(0.1, 0.1, 0.002),
        });
        let between = Occluder::new(plate.clone(), Pose::translation(0.0, 0.0, 0.3));
        assert!(vis.column(&pose, &[between]).count() == 0);
        let aside = Occluder::new(plate, Pose::translation(0.3, 0.0, 0.3));
        assert_eq!(vis.column(&pose, &[aside]).count(), 2);
        // The same with a mesh plate (two triangles) instead of an analytic box.
        let q = |x: f64, y: f64| Point3::new(x, y, 0.3);
        let mesh = TriangleBvh::new(&[
            [q(-0.1, -0.1), q(0.1, -0.1), q(0.1, 0.1)],
            [q(-0.1, -0.1), q(0.1, 0.1), q(-0.1, 0.1)],
        ]);
        let m = Arc::new(OccluderShape::Mesh(mesh));
        assert_eq!(
            vis.column(&pose, &[Occluder::new(m.clone(), Pose::identity())])
                .count(),
            0
        );
        assert_eq!(
            vis.column(&pose, &[Occluder::new(m, Pose::translation(0.25, 0.0, 0.0))])
                .count(),
            2
        );
    }

    #[test]
    fn depth_of_field_and_image_borders() {
        let s = cube();
        let sensor = camera_only(60.0);
        let vis = Visibility::new(&s, &sensor);
        // Top-face centroids sit at z = 0.05, offset ±h/3 in x and y from the axis.
        let top: Vec<usize> = (0..s.face_count()).filter(|&i| s.normals[i].z > 0.99).collect();
        let down = -Vector3::z();
        let (near, far) = (sensor.depth_of_field[0], sensor.depth_of_field[1]);
        for &i in &top {
            let c = s.centroids[i];
            let dz = 1e-6;
            // Put the camera right above centroid i so only depth matters for it.
            let at = |z: f64| viewing_frame(Point3::new(c.x, c.y, z), down);
            assert!(vis.column(&at(c.z + near + dz), &[]).get(i), "just inside d_near");
            assert!(
                !vis.column(&at(c.z + near - dz), &[]).get(i),
                "just outside d_near"
            );
            assert!(vis.column(&at(c.z + far - dz), &[]).get(i), "just inside d_far");
            assert!(!vis.column(&at(c.z + far + dz), &[]).get(i), "just outside d_far");
        }
        // Image borders: camera at height H above the top, shifted in x so that centroid i
        // projects just inside / outside |x/z| = tan(fx/2). Camera x is world −x looking down
        // with y = world +y, so a world-x offset is a camera-x offset.
        let tx = (0.5 * sensor.camera.fov[0]).tan();
        let ty = (0.5 * sensor.camera.fov[1]).tan();
        let i = top[0];
        let c = s.centroids[i];
        let h = 0.5;
        for (inside, f) in [(true, 0.999), (false, 1.001)] {
            let pose = viewing_frame(Point3::new(c.x + f * tx * h, c.y, c.z + h), down);
            assert_eq!(vis.column(&pose, &[]).get(i), inside, "x border, factor {f}");
            let pose = viewing_frame(Point3::new(c.x, c.y + f * ty * h, c.z + h), down);
            assert_eq!(vis.column(&pose, &[]).get(i), inside, "y border, factor {f}");
        }
    }

    #[test]
    fn projector_shadow_hides_a_face_the_camera_sees() {
        let s = cube();
        let sensor = Sensor::default(); // with projector at +137 mm on camera x
        let vis = Visibility::new(&s, &sensor);
        let pose = viewing_frame(Point3::new(0.0, 0.0, 0.55), -Vector3::z());
        assert_eq!(vis.column(&pose, &[]).count(), 2, "both devices see the top");
        // A thin post between the projector and the top face but off the camera's lines of
        // sight: camera x is world −x here, so the projector sits at world x = −0.137.
        let h_o_p = pose * sensor.projector.as_ref().unwrap().in_camera();
        let proj = Point3::from(h_o_p.translation.vector);
        let mid = nalgebra::center(&proj, &Point3::new(0.0, 0.0, 0.05));
        let blocker = Occluder::new(
            Arc::new(OccluderShape::Cuboid {
                half_extents: Vector3::new(0.02, 0.08, 0.01),
            }),
            Pose::translation(mid.x, mid.y, mid.z),
        );
        // The camera's segments (x within ±0.033) pass clear of the blocker (x ≈ −0.069 ± 0.02
        // at that height) — checked here, not assumed.
        let cam_only = Visibility::new(&s, &camera_only(60.0));
        assert_eq!(cam_only.column(&pose, std::slice::from_ref(&blocker)).count(), 2);
        assert_eq!(vis.column(&pose, &[blocker]).count(), 0);
    }

    #[test]
    fn bvh_equals_brute_force_segments() {
        use rand::{Rng, SeedableRng};
        let raw = crate::parts::example("gear").unwrap();
        let s = Surface::from_raw(raw, &MeshOptions::default(), "gear".into(), String::new()).unwrap();
        let corners: Vec<_> = (0..s.face_count()).map(|i| s.triangle(i)).collect();
        let bvh = TriangleBvh::new(&corners);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let c = s.bbox_center();
        let mut blocked = 0;
        for _ in 0..3000 {
            let a = c + Vector3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
            );
            let i = rng.random_range(0..s.face_count());
            let b = s.centroids[i] + s.normals[i] * 1e-4 * s.diagonal();
            let fast = bvh.segment_clear(&a, &b);
            let slow = TriangleBvh::segment_clear_brute_force(&corners, &a, &b);
            assert_eq!(fast, slow, "segment {a:?} -> {b:?}");
            blocked += usize::from(!slow);
        }
        assert!(
            blocked > 300 && blocked < 2700,
            "both outcomes exercised: {blocked}"
        );
    }

    #[test]
    fn same_matrix_with_one_and_two_threads() {
        let raw = crate::parts::example("hirth").unwrap();
        let s = Surface::from_raw(raw, &MeshOptions::default(), "hirth".into(), String::new()).unwrap();
        let vis = Visibility::new(&s, &Sensor::default());
        let poses = sphere_poses(s.bbox_center(), 0.525, 24);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| vis.matrix(&poses, &[]));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| vis.matrix(&poses, &[]));
        assert_eq!(one, two);
        assert!(one.union_all().count() > s.face_count() / 2);
    }

    #[test]
    fn parallel_column_equals_sequential() {
        let raw = crate::parts::example("gear").unwrap();
        let s = Surface::from_raw(raw, &MeshOptions::default(), "gear".into(), String::new()).unwrap();
        let vis = Visibility::new(&s, &Sensor::default());
        for p in sphere_poses(s.bbox_center(), 0.5, 10) {
            assert_eq!(vis.column(&p, &[]), vis.column_parallel(&p, &[]));
        }
    }

    #[test]
    fn coverage_by_count_and_area() {
        let s = cube();
        let set = InspectableSet::of(&s);
        // The bottom two faces sit on the fixture.
        assert_eq!(set.count, 10);
        let top = BitColumn::from_fn(s.face_count(), |i| s.normals[i].z > 0.99);
        let c = set.coverage(&top);
        assert_eq!(c.faces, 2);
        assert!((c.count - 0.2).abs() < 1e-12);
        assert!((c.area - 0.2).abs() < 1e-12);
        // A fixture face counts for nothing.
        let bottom = BitColumn::from_fn(s.face_count(), |i| s.normals[i].z < -0.99);
        assert_eq!(set.coverage(&bottom).faces, 0);
    }

    #[test]
    fn occluder_primitives_match_geometry() {
        let cyl = Occluder::new(
            Arc::new(OccluderShape::Cylinder {
                radius: 0.01,
                half_height: 0.02,
            }),
            Pose::identity(),
        );
        assert!(cyl.blocks(&Point3::new(-1.0, 0.0, 0.0), &Point3::new(1.0, 0.0, 0.0)));
        assert!(!cyl.blocks(&Point3::new(-1.0, 0.011, 0.0), &Point3::new(1.0, 0.011, 0.0)));
        assert!(!cyl.blocks(&Point3::new(-1.0, 0.0, 0.021), &Point3::new(1.0, 0.0, 0.021)));
        assert!(cyl.blocks(&Point3::new(0.0, 0.0, -1.0), &Point3::new(0.0, 0.0, 1.0)));
        assert!(
            !cyl.blocks(&Point3::new(0.0, 0.0, 0.5), &Point3::new(0.0, 0.0, 0.03)),
            "segment ends before it"
        );
        let sph = Occluder::new(
            Arc::new(OccluderShape::Sphere { radius: 0.1 }),
            Pose::translation(1.0, 0.0, 0.0),
        );
        assert!(sph.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(2.0, 0.05, 0.0)));
        assert!(!sph.blocks(&Point3::new(0.0, 0.0, 0.0), &Point3::new(2.0, 0.25, 0.0)));
    }
}
