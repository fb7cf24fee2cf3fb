//! The visibility predicate of design §3, conditions 1–5: is face `i` measured from the camera
//! pose `H_O_C`? Every test runs in the object frame `O`. Cheap tests come first — depth of
//! field, image bounds, incidence, then the same for the projector — and only faces that pass
//! them cast shadow segments: one to the camera centre, then (if clear) one to the projector
//! centre, starting at `p_i + ε·n_i` with `ε = 1e-4 ×` the part's bounding-box diagonal.
//! Here are the columns (`V`'s, eqs. 6–7); the same predicate at single points, for the
//! feasibility check, scans and reports, is in `point_queries`.

use std::sync::OnceLock;

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::bvh::TriangleBvh;
use super::clear_cones::{ClearCone, ClearCones, NO_CERTIFICATE};
use super::face_clusters::{FaceCluster, FaceClusters, IncidenceLimit};
use super::matrix::VisibilityMatrix;
use super::occluder::{Occluder, OccluderInSight, OccluderSubset};
use super::pose_context::{NearbyOccluders, PoseContext};
use super::segment_bvh::SegmentMesh;
use super::segment_triangle::{ShadowMesh, P3};
use super::view_cone::ViewCone;
use crate::bitset::BitSet;
use crate::geometry::Pose;
use crate::sensor::Sensor;
use crate::surface::Surface;

mod point_queries;

/// Which of conditions 1–3 a face's cluster settles for all its faces at one pose (both
/// devices), so that its faces skip those tests.
#[derive(Clone, Copy)]
struct Settled {
    /// Conditions 1–2: inside both viewing cones.
    framed: bool,
    /// Condition 3: within the incidence limit of both centres.
    facing: bool,
}

impl Settled {
    /// Nothing known: every test is made.
    const NOTHING: Settled = Settled {
        framed: false,
        facing: false,
    };
}

/// The visibility predicate for one part and one sensor.
pub struct Visibility {
    /// The part's triangles for the exact shadow-segment test (condition 4).
    shadow: SegmentMesh,
    /// For rendering rays only (closest hits, f32); built on first use.
    render_bvh: OnceLock<TriangleBvh>,
    centroids: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    /// The same faces in the shadow BVH's leaf order, clustered for culling: what a column
    /// walks.
    clusters: FaceClusters,
    /// A ball (centre, radius) holding every face's start point `p + ε·n`.
    part_ball: (Point3<f64>, f64),
    /// Per cluster, its faces' certified clear cones (`clear_cones`), proved lazily.
    clear_cones: ClearCones,
    eps: f64,
    /// The largest distance of a face's start point from its centroid (`ε·|n|`, with a
    /// margin): a cluster's start points lie within its ball grown by this.
    start_offset_bound: f64,
    camera: ViewCone,
    projector: Option<(ViewCone, Pose)>,
    max_incidence: IncidenceLimit,
}

#[inline]
fn p3(p: &Point3<f64>) -> P3 {
    [p.x, p.y, p.z]
}

impl Visibility {
    /// Prepares the part's triangles and precomputes the sensor's constants.
    pub fn new(surface: &Surface, sensor: &Sensor) -> Self {
        let [near, far] = sensor.depth_of_field;
        let camera = ViewCone::new(sensor.camera.fov, near, far);
        let projector = sensor
            .projector
            .as_ref()
            .map(|p| (ViewCone::new(p.fov, 0.0, f64::INFINITY), p.in_camera()));
        let shadow = SegmentMesh::of(ShadowMesh::indexed(
            surface.vertices.iter().map(p3).collect(),
            surface.triangles.clone(),
        ));
        let clusters = FaceClusters::new(shadow.leaf_order(), &surface.centroids, &surface.normals);
        // Cones for segments to devices up to 1° beyond the incidence limit (the only ones
        // condition 3 lets through).
        let clear_cones = ClearCones::new(
            shadow.leaf_triangles(),
            clusters.clusters().len(),
            sensor.max_incidence + 1f64.to_radians(),
        );
        Visibility {
            shadow,
            render_bvh: OnceLock::new(),
            centroids: surface.centroids.clone(),
            normals: surface.normals.clone(),
            clusters,
            clear_cones,
            part_ball: (
                surface.bbox_center(),
                0.5 * surface.diagonal() * (1.0 + 1e-6) + 2e-4 * surface.diagonal(),
            ),
            eps: 1e-4 * surface.diagonal(),
            start_offset_bound: 1e-4
                * surface.diagonal()
                * surface.normals.iter().map(|n| n.norm()).fold(0.0, f64::max)
                * (1.0 + 1e-9),
            camera,
            projector,
            max_incidence: IncidenceLimit::new(sensor.max_incidence),
        }
    }

    pub fn face_count(&self) -> usize {
        self.centroids.len()
    }

    /// The part's BVH for rendering rays (built on first use).
    pub fn bvh(&self) -> &TriangleBvh {
        self.render_bvh.get_or_init(|| {
            let corners: Vec<[Point3<f64>; 3]> = (0..self.shadow.len())
                .map(|i| self.shadow.triangle(i).map(Point3::from))
                .collect();
            TriangleBvh::new(&corners)
        })
    }

    /// Conditions 1–3 for one device (camera or projector) at pose `device_in_object`
    /// (`world_to_device` is its inverse), without occlusion; the conditions `settled` holds
    /// for the face's whole cluster are not computed again.
    #[inline]
    fn in_cone(
        &self,
        cone: &ViewCone,
        world_to_device: &Pose,
        centre: &Point3<f64>,
        (p, n): (&Point3<f64>, &Vector3<f64>),
        settled: Settled,
    ) -> bool {
        if !settled.framed && !cone.admits(&(world_to_device * p)) {
            return false;
        }
        settled.facing || {
            let u = centre - p;
            n.dot(&u) >= self.max_incidence.cos() * u.norm()
        }
    }

    /// What `cluster`'s bounds tell of conditions 1–3 at this pose (see `face_clusters`):
    /// `None` when they fail for every face, for the camera or for the projector; else which
    /// of them hold for every face — its ball wholly inside both viewing cones (conditions
    /// 1–2), every face turned towards both centres within the limit (condition 3). Each
    /// device's frame gets the cluster's centre once for both questions. The bounds are
    /// conservative by margins far above the per-face tests' rounding, so a cluster culled
    /// or a test settled is what the per-face tests would have found. On the rabbit's
    /// refinement nearly every cluster in view is framed, a sixth face both centres within
    /// the limit.
    fn cluster_view(&self, ctx: &PoseContext, cluster: &FaceCluster) -> Option<Settled> {
        let limit = &self.max_incidence;
        let device = |cone: &ViewCone, to_device: &Pose, centre: &Point3<f64>| {
            let q = to_device * cluster.centre;
            if cone.excludes_ball(&q, cluster.radius) || cluster.faces_away_from(centre, limit) {
                return None;
            }
            Some(Settled {
                framed: cone.holds_ball(&q, cluster.radius),
                facing: cluster.faces_toward(centre, limit),
            })
        };
        let camera = device(&self.camera, &ctx.to_camera, &ctx.camera_centre)?;
        match (&self.projector, &ctx.projector) {
            (Some((cone, _)), Some(d)) => {
                let projector = device(cone, &d.to_device, &d.centre)?;
                Some(Settled {
                    framed: camera.framed && projector.framed,
                    facing: camera.facing && projector.facing,
                })
            }
            _ => Some(camera),
        }
    }

    /// Conditions 1–3 for the camera and the projector.
    #[inline]
    fn in_cones(&self, ctx: &PoseContext, face: (&Point3<f64>, &Vector3<f64>), settled: Settled) -> bool {
        if !self.in_cone(&self.camera, &ctx.to_camera, &ctx.camera_centre, face, settled) {
            return false;
        }
        match (&self.projector, &ctx.projector) {
            (Some((cone, _)), Some(d)) => self.in_cone(cone, &d.to_device, &d.centre, face, settled),
            _ => true,
        }
    }

    /// Condition 4 for the segment from a device centre `from` to a start point `to`, of a
    /// face with the clear cone `cone`: clear of the part (exact, see `segment_triangle`; no
    /// traversal where the cone holds the device, and none of the stretch its reach
    /// certifies) and of the occluders (those of `nearby` only: the others cannot block it).
    #[inline]
    fn clear(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        normal: &Vector3<f64>,
        cone: ClearCone,
        (occluders, nearby): (&[OccluderInSight], OccluderSubset),
    ) -> bool {
        let u = from - to;
        let (along, length) = (u.dot(normal), u.norm());
        let of_part = along >= cone.cos * length
            || if cone.reach > 0.0 && along >= self.clear_cones.wide_cos() * length {
                self.shadow.segment_clear_beyond(from, to, cone.reach)
            } else {
                self.shadow.segment_clear(from, to)
            };
        of_part && !nearby.any_blocks_to(occluders, to)
    }

    /// The predicate for one point (with its clear cone), its segments tested one at a time
    /// against the occluders the pose context kept that `nearby` holds.
    #[inline]
    fn visible_with(
        &self,
        ctx: &PoseContext,
        p: &Point3<f64>,
        n: &Vector3<f64>,
        cone: ClearCone,
        nearby: NearbyOccluders,
        settled: Settled,
    ) -> bool {
        if !self.in_cones(ctx, (p, n), settled) {
            return false;
        }
        let start = p + n * self.eps;
        self.clear(
            &ctx.camera_centre,
            &start,
            n,
            cone,
            (&ctx.camera_occluders, nearby.camera),
        ) && ctx
            .projector
            .as_ref()
            .is_none_or(|d| self.clear(&d.centre, &start, n, cone, (&d.occluders, nearby.projector)))
    }

    /// The occluders of `ctx` that may block a segment from a device to a start point of
    /// `cluster`'s faces.
    fn nearby_occluders(&self, ctx: &PoseContext, cluster: &FaceCluster) -> NearbyOccluders {
        let radius = cluster.radius + self.start_offset_bound;
        let near = |o: &[OccluderInSight]| OccluderSubset::near(o, &cluster.centre, radius);
        NearbyOccluders {
            camera: near(&ctx.camera_occluders),
            projector: ctx
                .projector
                .as_ref()
                .map_or(OccluderSubset::ALL, |d| near(&d.occluders)),
        }
    }

    /// The faces of `faces` (indices, in the order given) that pass the predicate.
    fn visible_faces<'a>(
        &'a self,
        ctx: &'a PoseContext,
        faces: &'a [u32],
    ) -> impl Iterator<Item = usize> + 'a {
        faces.iter().map(|&i| i as usize).filter(move |&i| {
            self.visible_with(
                ctx,
                &self.centroids[i],
                &self.normals[i],
                NO_CERTIFICATE,
                NearbyOccluders::ALL,
                Settled::NOTHING,
            )
        })
    }

    /// The faces of `clusters` that pass the predicate, clusters out of view skipped.
    fn visible_in_clusters<'a>(
        &'a self,
        ctx: &'a PoseContext,
        clusters: &'a [FaceCluster],
    ) -> impl Iterator<Item = usize> + 'a {
        clusters
            .iter()
            .filter_map(move |c| Some((c, self.cluster_view(ctx, c)?)))
            .flat_map(move |(c, settled)| {
                let samples = self.clusters.samples(c);
                let cones = self
                    .clear_cones
                    .of_cluster(c.index, self.shadow.leaf_triangles(), || {
                        samples
                            .iter()
                            .map(|s| (s.centroid + s.normal * self.eps, s.normal))
                            .unzip()
                    });
                let nearby = self.nearby_occluders(ctx, c);
                samples.iter().enumerate().filter_map(move |(j, s)| {
                    let cone = cones.map_or(NO_CERTIFICATE, |c| c[j]);
                    self.visible_with(ctx, &s.centroid, &s.normal, cone, nearby, settled)
                        .then_some(s.face as usize)
                })
            })
    }

    /// Column `c` of `V` for one camera pose: the faces it sees (eq. 7). Faces are visited in
    /// BVH leaf order, so consecutive shadow segments traverse the same nodes.
    pub fn column(&self, camera_in_object: &Pose, occluders: &[Occluder]) -> BitSet {
        let ctx = self.context(camera_in_object, occluders);
        let mut col = BitSet::new(self.face_count());
        for i in self.visible_in_clusters(&ctx, self.clusters.clusters()) {
            col.set(i);
        }
        col
    }

    /// The same column as [`column`](Self::column), with the faces split among threads: for
    /// one pose at a time (refinement), where parallelism over poses is not available.
    pub fn column_parallel(&self, camera_in_object: &Pose, occluders: &[Occluder]) -> BitSet {
        let ctx = self.context(camera_in_object, occluders);
        let clusters = self.clusters.clusters();
        let chunk = clusters.len().div_ceil(32).max(8);
        let seen: Vec<Vec<usize>> = clusters
            .par_chunks(chunk)
            .map(|c| self.visible_in_clusters(&ctx, c).collect())
            .collect();
        let mut col = BitSet::new(self.face_count());
        for i in seen.into_iter().flatten() {
            col.set(i);
        }
        col
    }

    /// The faces of `faces` (indices) that pass the predicate from `camera_in_object`, in the
    /// order given: a column restricted to a few faces, for questions about those alone.
    pub fn visible_among(
        &self,
        faces: &[u32],
        camera_in_object: &Pose,
        occluders: &[Occluder],
    ) -> Vec<usize> {
        let ctx = self.context(camera_in_object, occluders);
        self.visible_faces(&ctx, faces).collect()
    }

    /// The per-pose set-up for start points on the part (within its ball).
    fn context(&self, camera_in_object: &Pose, occluders: &[Occluder]) -> PoseContext {
        self.context_within(camera_in_object, occluders, self.part_ball)
    }

    /// The per-pose set-up for start points within the ball `(centre, radius)`.
    fn context_within(
        &self,
        camera_in_object: &Pose,
        occluders: &[Occluder],
        ball: (Point3<f64>, f64),
    ) -> PoseContext {
        let projector_in_camera = self.projector.as_ref().map(|(_, h_c_p)| h_c_p);
        PoseContext::new(camera_in_object, projector_in_camera, occluders, ball)
    }

    /// `V` (eq. 6) for a list of camera poses sharing one set of occluders (parallel over
    /// poses, the same at any thread count).
    pub fn matrix(&self, poses: &[Pose], occluders: &[Occluder]) -> VisibilityMatrix {
        let columns = poses.par_iter().map(|p| self.column(p, occluders)).collect();
        VisibilityMatrix::from_columns(self.face_count(), columns)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::geometry::{sphere_poses, viewing_frame};
    use crate::test_support::{at_one_and_two_threads, cube, example_surface};
    use crate::visibility::occluder::OccluderShape;

    fn camera_only(max_incidence_deg: f64) -> Sensor {
        Sensor {
            projector: None,
            max_incidence: max_incidence_deg.to_radians(),
            ..Default::default()
        }
    }

    fn seen(col: &BitSet) -> Vec<usize> {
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
        let mesh = crate::visibility::segment_bvh::SegmentMesh::new(&[
            [q(-0.1, -0.1), q(0.1, -0.1), q(0.1, 0.1)],
            [q(-0.1, -0.1), q(0.1, 0.1), q(-0.1, 0.1)],
        ]);
        let m = Arc::new(OccluderShape::Mesh(Box::new(mesh)));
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
    fn same_matrix_with_one_and_two_threads() {
        let s = example_surface("hirth");
        let vis = Visibility::new(&s, &Sensor::default());
        let poses = sphere_poses(s.bbox_center(), 0.525, 24);
        let (one, two) = at_one_and_two_threads(|| vis.matrix(&poses, &[]));
        assert_eq!(one, two);
        assert!(one.union_all().count() > s.face_count() / 2);
    }

    #[test]
    fn visible_among_is_the_column_restricted() {
        let s = example_surface("gear");
        let vis = Visibility::new(&s, &Sensor::default());
        let some: Vec<u32> = (0..s.face_count() as u32).step_by(7).collect();
        for p in sphere_poses(s.bbox_center(), 0.5, 6) {
            let col = vis.column(&p, &[]);
            let expect: Vec<usize> = some.iter().map(|&i| i as usize).filter(|&i| col.get(i)).collect();
            assert_eq!(vis.visible_among(&some, &p, &[]), expect);
        }
    }

    /// The predicate with every shadow segment tested against every triangle (the reference).
    fn brute_force_column(s: &Surface, sensor: &Sensor, pose: &Pose) -> Vec<usize> {
        let vis = Visibility::new(s, sensor);
        let ctx = vis.context(pose, &[]);
        let mesh = ShadowMesh::indexed(s.vertices.iter().map(p3).collect(), s.triangles.clone());
        let mut centres = vec![ctx.camera_centre];
        centres.extend(ctx.projector.as_ref().map(|d| d.centre));
        (0..s.face_count())
            .filter(|&i| {
                vis.in_cones(&ctx, (&s.centroids[i], &s.normals[i]), Settled::NOTHING) && {
                    let start = p3(&(s.centroids[i] + s.normals[i] * vis.eps));
                    centres
                        .iter()
                        .all(|c| mesh.segment_clear_brute_force(&start, &p3(c)))
                }
            })
            .collect()
    }

    #[test]
    fn columns_equal_the_brute_force_predicate() {
        // Parts with deep occlusion (a bracket's inner corner, teeth, a ring's inner faces),
        // poses all round and close in (faces near the image borders and the near plane):
        // every path — the column, the two-thread column, a few faces at a time — gives the
        // brute-force column bit for bit.
        let sensor = Sensor::default();
        let mut occluded = 0;
        for name in ["bracket", "gear", "hirth"] {
            let s = example_surface(name);
            let vis = Visibility::new(&s, &sensor);
            let all: Vec<u32> = (0..s.face_count() as u32).collect();
            let mut poses = sphere_poses(s.bbox_center(), 0.5, 8);
            poses.extend(sphere_poses(s.bbox_center(), 0.37, 4));
            for pose in &poses {
                let want = brute_force_column(&s, &sensor, pose);
                let col = vis.column(pose, &[]);
                assert_eq!(seen(&col), want, "{name}: column");
                assert_eq!(col, vis.column_parallel(pose, &[]), "{name}: two threads");
                assert_eq!(vis.visible_among(&all, pose, &[]), want, "{name}: per segment");
                let ctx = vis.context(pose, &[]);
                let in_cones = (0..s.face_count())
                    .filter(|&i| vis.in_cones(&ctx, (&s.centroids[i], &s.normals[i]), Settled::NOTHING))
                    .count();
                occluded += in_cones - want.len();
            }
            // Clusters seen by more than a few of the poses had their clear cones proved, and
            // the later columns used them.
            assert!(vis.clear_cones.proved() > 0, "{name}: cones proved");
        }
        assert!(occluded > 500, "shadows exercised: {occluded}");
    }

    #[test]
    fn columns_with_occluders_equal_the_brute_force_predicate() {
        // Boxes and cylinders a few millimetres to centimetres across, between the part and
        // each pose and close around the part: the column (each cluster testing only the
        // occluders that may block its segments) is the brute-force predicate, every segment
        // tested against every triangle and every occluder.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let sensor = Sensor::default();
        let s = example_surface("gear");
        let vis = Visibility::new(&s, &sensor);
        let mesh = ShadowMesh::indexed(s.vertices.iter().map(p3).collect(), s.triangles.clone());
        let centre = s.bbox_center();
        let (mut hidden, mut seen_faces, mut narrowed) = (0, 0, 0);
        for pose in sphere_poses(centre, 0.5, 8) {
            let eye = Point3::from(pose.translation.vector);
            let occluders: Vec<Occluder> = (0..6)
                .map(|k| {
                    let mut r = |a: f64, b: f64| rng.random_range(a..b);
                    let at = if k < 3 {
                        centre + (eye - centre) * r(0.2, 0.8)
                    } else {
                        centre + Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 0.06
                    } + Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 0.02;
                    let shape = if k % 2 == 0 {
                        OccluderShape::Cuboid {
                            half_extents: Vector3::new(r(0.002, 0.02), r(0.002, 0.02), r(0.002, 0.01)),
                        }
                    } else {
                        OccluderShape::Cylinder {
                            radius: r(0.002, 0.015),
                            half_height: r(0.002, 0.02),
                        }
                    };
                    let axis = Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * 3.0;
                    Occluder::new(Arc::new(shape), Pose::new(at.coords, axis))
                })
                .collect();
            let ctx = vis.context(&pose, &[]);
            let mut centres = vec![ctx.camera_centre];
            centres.extend(ctx.projector.as_ref().map(|d| d.centre));
            let mut by_part = 0;
            let want: Vec<usize> = (0..s.face_count())
                .filter(|&i| {
                    if !vis.in_cones(&ctx, (&s.centroids[i], &s.normals[i]), Settled::NOTHING) {
                        return false;
                    }
                    let start = s.centroids[i] + s.normals[i] * vis.eps;
                    let of_part = centres
                        .iter()
                        .all(|c| mesh.segment_clear_brute_force(&p3(&start), &p3(c)));
                    by_part += usize::from(of_part);
                    of_part
                        && !centres
                            .iter()
                            .any(|c| occluders.iter().any(|o| o.blocks(c, &start)))
                })
                .collect();
            assert_eq!(seen(&vis.column(&pose, &occluders)), want);
            let with = vis.context(&pose, &occluders);
            narrowed += vis
                .clusters
                .clusters()
                .iter()
                .filter(|c| {
                    let held = vis.nearby_occluders(&with, c).camera;
                    (0..with.camera_occluders.len()).any(|k| !held.holds(k))
                })
                .count();
            assert_eq!(
                vis.visible_among(&(0..s.face_count() as u32).collect::<Vec<_>>(), &pose, &occluders),
                want
            );
            hidden += by_part - want.len();
            seen_faces += want.len();
        }
        assert!(
            hidden > 1000 && seen_faces > 1000,
            "{hidden} hidden by occluders, {seen_faces} seen"
        );
        assert!(narrowed > 500, "clusters that test fewer occluders: {narrowed}");
    }

    #[test]
    fn parallel_column_equals_sequential() {
        let s = example_surface("gear");
        let vis = Visibility::new(&s, &Sensor::default());
        for p in sphere_poses(s.bbox_center(), 0.5, 10) {
            assert_eq!(vis.column(&p, &[]), vis.column_parallel(&p, &[]));
        }
    }
}
