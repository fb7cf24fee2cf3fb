//! The cell's reachable surface (design §6, "global"): `R ⊆ S`, the inspectable faces that
//! some collision-free configuration sees — what any plan in this cell can cover at best.
//!
//! Estimated by sampling the configuration space in rounds (collision-free configurations
//! drawn uniformly in the limit box, their columns unioned) until a round adds fewer than a
//! share of `|S|` new faces, or a sample budget runs out. Each inspectable face outside `R` is
//! then given a reason, from a first round's configurations re-checked with one condition of
//! the predicate relaxed: *blocked* (seen when the cell's occluders are ignored; the first
//! blocking body is named), *beyond the incidence limit* (seen at up to 90°), or *not seen*
//! (out of the depth of field or the image, self-occluded, or facing away from every sampled
//! pose).
//!
//! Uniform joint samples suit stages; a 6-DOF arm rarely looks at the part from a uniform
//! sample, so there the estimate is a lower bound (aimed sampling is future work).

use std::collections::BTreeMap;

use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use crate::bitset::BitSet;
use crate::error::Error;
use crate::scene::Scene;
use crate::visibility::{Coverage, Visibility, VisibilityMatrix};

/// How to estimate the reachable surface.
#[derive(Clone, Copy, Debug)]
pub struct ReachOptions {
    /// Collision-free configurations per round.
    pub round: usize,
    /// Stop when a round adds fewer new faces than this share of `|S|`.
    pub min_growth: f64,
    /// Stop after this many configurations even if still growing.
    pub max_samples: usize,
    /// Configurations re-checked to say why the faces outside `R` are not reached.
    pub diagnosis_samples: usize,
    pub seed: u64,
}

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            round: 1000,
            min_growth: 1e-4,
            max_samples: 20_000,
            diagnosis_samples: 1000,
            seed: 0,
        }
    }
}

impl ReachOptions {
    /// Checks the round size, budget and growth threshold.
    pub fn validate(&self) -> Result<(), Error> {
        if self.round == 0 || self.max_samples == 0 {
            return Err(Error::invalid(
                "reachable-surface sampling",
                "the round size and the sample budget must be at least 1",
            ));
        }
        if !(self.min_growth.is_finite() && self.min_growth >= 0.0) {
            return Err(Error::invalid(
                "reachable-surface growth threshold",
                format!("must be a share ≥ 0, got {}", self.min_growth),
            ));
        }
        Ok(())
    }
}

/// Why an inspectable face lies outside the reachable surface.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Unreachable {
    /// Faces blocked by the cell's bodies, by the first body that blocks them.
    pub blocked_by: BTreeMap<String, usize>,
    /// Faces seen only beyond the incidence limit.
    pub beyond_incidence: usize,
    /// Faces no sampled configuration sees at all.
    pub not_seen: usize,
}

/// The estimated reachable surface `R`.
#[derive(Clone, Debug, Serialize)]
pub struct ReachableSurface {
    /// `R`: the inspectable faces some sampled collision-free configuration sees.
    #[serde(skip)]
    pub faces: BitSet,
    /// `|R|`, and its share of `S` by count and area.
    pub coverage_of_part: Coverage,
    /// Collision-free configurations sampled, and draws needed for them.
    pub samples: usize,
    pub draws: usize,
    /// `|R|` after each round.
    pub growth: Vec<usize>,
    /// Configurations re-checked for the diagnosis (the first sampled).
    pub diagnosis_samples: usize,
    /// The last round added fewer faces than the threshold (false: the budget ran out first).
    pub converged: bool,
    pub unreachable: Unreachable,
    /// The sampled configurations and their columns, in draw order: the start of the global
    /// method's pool.
    #[serde(skip)]
    pub configurations: Vec<Vec<f64>>,
    #[serde(skip)]
    pub visibility: VisibilityMatrix,
    pub seconds: f64,
}

/// Estimates the reachable surface of `scene` (deterministic for a seed at any thread count).
pub fn estimate(scene: &Scene, opts: &ReachOptions) -> ReachableSurface {
    let t0 = std::time::Instant::now();
    let s = &scene.inspectable;
    let checker = scene.checker(opts.seed);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5245_4143);
    let mut faces = BitSet::new(scene.surface.face_count());
    let (mut samples, mut draws) = (0, 0);
    let mut growth = Vec::new();
    let mut converged = false;
    let mut configurations: Vec<Vec<f64>> = Vec::new();
    let mut visibility = VisibilityMatrix::new(scene.surface.face_count());
    let threshold = opts.min_growth * s.count as f64;
    while samples < opts.max_samples {
        let n = opts.round.max(1).min(opts.max_samples - samples);
        let (configs, d) = scene.collision_free_samples(n, &mut rng);
        draws += d;
        samples += configs.len();
        let before = faces.count();
        let columns: Vec<BitSet> = configs.par_iter().map(|q| checker.column_at(q)).collect();
        for c in columns {
            faces.union_with(&c);
            visibility.push(c);
        }
        faces.intersect_with(&s.mask);
        growth.push(faces.count());
        let complete = configs.len() == n;
        configurations.extend(configs);
        // A cell with no collision-free configuration left to find ends here too.
        if ((faces.count() - before) as f64) < threshold || !complete {
            converged = complete;
            break;
        }
    }
    let first = &configurations[..opts.diagnosis_samples.min(configurations.len())];
    let unreachable = diagnose(scene, &faces, first);
    ReachableSurface {
        coverage_of_part: s.coverage(&faces),
        faces,
        samples,
        draws,
        growth,
        diagnosis_samples: opts.diagnosis_samples,
        converged,
        unreachable,
        configurations,
        visibility,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

impl ReachableSurface {
    /// Adds faces a later stage saw from checked collision-free configurations (the global
    /// method's aimed views reach faces uniform samples missed), and says again why the
    /// rest are not reached.
    pub fn include(&mut self, scene: &Scene, seen: &BitSet) {
        let before = self.faces.count();
        self.faces.union_with(seen);
        self.faces.intersect_with(&scene.inspectable.mask);
        if self.faces.count() != before {
            self.coverage_of_part = scene.inspectable.coverage(&self.faces);
            let n = self.configurations.len().min(self.diagnosis_samples);
            self.unreachable = diagnose(scene, &self.faces, &self.configurations[..n]);
        }
    }
}

/// Why each inspectable face outside `reached` is not reached, from `configs` re-checked
/// without occluders and at up to 90° incidence.
fn diagnose(scene: &Scene, reached: &BitSet, configs: &[Vec<f64>]) -> Unreachable {
    let mut missing = scene.inspectable.mask.clone();
    missing.subtract(reached);
    let mut out = Unreachable::default();
    if missing.count() == 0 {
        return out;
    }
    let grazing = Visibility::new(
        &scene.surface,
        &crate::sensor::Sensor {
            max_incidence: std::f64::consts::FRAC_PI_2,
            ..scene.sensor.clone()
        },
    );
    let model = &scene.model;
    // Per configuration: the missing faces seen without occluders, and at grazing incidence
    // (only the missing faces are tested).
    let faces: Vec<u32> = missing.ones().map(|f| f as u32).collect();
    let n = scene.surface.face_count();
    let seen: Vec<(BitSet, BitSet)> = configs
        .par_iter()
        .map(|q| {
            let pose = model.camera_in_object(q);
            let set = |v: Vec<usize>| BitSet::from_indices(n, v);
            (
                set(scene.visibility.visible_among(&faces, &pose, &[])),
                set(grazing.visible_among(&faces, &pose, &model.occluders(q))),
            )
        })
        .collect();
    let names = model.occluder_names();
    for f in missing.ones() {
        if let Some(k) = seen.iter().position(|(free, _)| free.get(f)) {
            let q = &configs[k];
            let blocker = scene
                .visibility
                .blocking_occluder(f, &model.camera_in_object(q), &model.occluders(q))
                .map_or_else(|| "the cell".to_string(), |i| names[i].clone());
            *out.blocked_by.entry(blocker).or_default() += 1;
        } else if seen.iter().any(|(_, wide)| wide.get(f)) {
            out.beyond_incidence += 1;
        } else {
            out.not_seen += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::sensor::Sensor;
    use crate::test_support::{at_one_and_two_threads, example_surface};

    fn gear_scene(cell: Cell) -> Scene {
        Scene::new(example_surface("gear"), Sensor::default(), cell).unwrap()
    }

    #[test]
    fn the_default_stage_reaches_the_gear_and_explains_the_rest() {
        let scene = gear_scene(Cell::default_stage());
        let opts = ReachOptions {
            round: 300,
            max_samples: 3000,
            diagnosis_samples: 300,
            ..Default::default()
        };
        let r = estimate(&scene, &opts);
        // R grows monotonically, lies inside S, and every face outside it has one reason.
        assert!(r.growth.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(*r.growth.last().unwrap(), r.faces.count());
        assert_eq!(r.faces.count_and(&scene.inspectable.mask), r.faces.count());
        let u = &r.unreachable;
        let explained = u.blocked_by.values().sum::<usize>() + u.beyond_incidence + u.not_seen;
        assert_eq!(explained, scene.inspectable.count - r.faces.count());
        // The stage sees nearly all of the gear (design §5: 99.89–100 % over 5000 samples).
        assert!(r.coverage_of_part.count > 0.97, "{:?}", r.coverage_of_part);
        // Every face a sampled configuration sees is in R: a fresh configuration adds little.
        let (q, _) = scene.collision_free_samples(1, &mut rand_chacha::ChaCha8Rng::seed_from_u64(99));
        let mut extra = scene.checker(0).column_at(&q[0]);
        extra.intersect_with(&scene.inspectable.mask);
        extra.subtract(&r.faces);
        assert!(
            extra.count() <= 20,
            "{} new faces from one more pose",
            extra.count()
        );
        let (one, two) = at_one_and_two_threads(|| estimate(&scene, &opts).faces);
        assert_eq!(one, two);
        assert_eq!(one, r.faces);
    }

    #[test]
    fn a_plate_over_the_part_is_named_as_the_blocker() {
        // A plate 3 cm above the gear's base on its post (1.8 cm above its top face), 5 cm wider
        // than the gear on every side: it moves with the part, and any line from the top face
        // that passes under it rises less than 20°, beyond the 60° incidence limit.
        let cell = Cell::from_toml_str(
            "[[body]]\nname = \"lid\"\nlink = \"goniometer\"\nbox = [0.2, 0.2, 0.002]\nxyz = [0, 0, 0.03]\n\
             allowed_collisions_placeholder = 1\n",
            std::path::Path::new("."),
            "lid",
        );
        assert!(cell.is_err(), "unknown keys are refused");
        let cell = Cell::from_toml_str(
            "allowed_collisions = [[\"lid\", \"object\"]]\n[[body]]\nname = \"lid\"\nlink = \"goniometer\"\nbox = [0.2, 0.2, 0.002]\nxyz = [0, 0, 0.03]\n",
            std::path::Path::new("."),
            "lid",
        )
        .unwrap();
        let scene = gear_scene(cell);
        let opts = ReachOptions {
            round: 200,
            max_samples: 400,
            diagnosis_samples: 200,
            ..Default::default()
        };
        let r = estimate(&scene, &opts);
        let top: Vec<usize> = (0..scene.surface.face_count())
            .filter(|&i| scene.surface.normals[i].z > 0.99 && scene.inspectable.mask.get(i))
            .collect();
        assert!(!top.is_empty());
        assert!(top.iter().all(|&f| !r.faces.get(f)), "the lid hides the top face");
        // Most of it is seen by some configuration once the lid is ignored: blocked, by the lid.
        let blocked = r.unreachable.blocked_by.get("lid").copied().unwrap_or(0);
        assert!(
            10 * blocked >= 9 * top.len(),
            "{} of {}: {:?}",
            blocked,
            top.len(),
            r.unreachable
        );
    }
}
