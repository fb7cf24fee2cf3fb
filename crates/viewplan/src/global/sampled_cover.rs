//! The global method's covers over a seeded sample of a large part's faces (design §6,
//! *Cover*): which faces column generation models, and the exact cover of a pose set that,
//! over a sample, is completed greedily where it falls short over all faces.

use crate::bitset::BitSet;
use crate::cover::{self, CoverOptions, CoverSolution, Requirement};
use crate::refine::PosePool;
use crate::visibility::VisibilityMatrix;

/// Column generation models at most this many inspectable faces: on a part with more, a
/// uniform sample of them (seeded). The LP's rows are the patterns of poses seeing a face,
/// and they multiply with the faces: on the 69 000-face rabbit, LPs over 250 poses took
/// over 10 s each. Faces are many and alike, so a sample prices poses nearly as well; the
/// final cover is exact over every face, and its LP bound is then not claimed.
const MAX_LP_FACES: usize = 6_000;

/// The margin over the target when the cover is solved over a sample of the faces: about
/// twice the sampling error of a 0.2 % share over 6000 faces.
const SAMPLE_MARGIN: f64 = 0.001;

/// The exact partial cover over `active` meeting `required` over the `inspectable` faces
/// (`areas` per face of the mesh). Where
/// column generation modelled a sample of the faces (`modelled`), the ILP over all of them is
/// out of reach too (on the rabbit it did not find a bound in 30 s), so it is solved over the
/// sample with the target raised by [`SAMPLE_MARGIN`], and kept if it reaches `required`
/// over all faces. Where it falls short, it is completed greedily over all faces, and kept
/// unless greedy over all faces alone needs fewer poses (on the rabbit: the sample's 10
/// poses missed 104 faces of the requirement, and the greedy cover over all faces took 13).
/// Neither fallback solves an LP: no bound is claimed over a sample, and the LP over all
/// faces cost the rabbit 60 s for a number nobody read.
pub(super) fn exact_cover(
    pool: &PosePool,
    active: &[usize],
    inspectable: &BitSet,
    modelled: &BitSet,
    areas: &[f64],
    required: Requirement,
    opts: &CoverOptions,
) -> CoverSolution {
    let meets = |chosen: &[usize]| required.met_by(&covered(pool, chosen, inspectable), areas);
    if modelled.count() == inspectable.count() {
        return cover_over(pool, active, inspectable.clone(), areas, opts, true);
    }
    let target = opts.coverage_target.unwrap_or(1.0);
    let o = CoverOptions {
        coverage_target: Some((target + SAMPLE_MARGIN).min(1.0)),
        ..*opts
    };
    let mut sol = cover_over(pool, active, modelled.clone(), areas, &o, true);
    if !sol.chosen.is_empty() && meets(&sol.chosen) {
        return sol;
    }
    let greedy_only = CoverOptions {
        exact: false,
        ..*opts
    };
    let greedy = cover_over(pool, active, inspectable.clone(), areas, &greedy_only, false);
    if sol.chosen.is_empty() {
        return greedy;
    }
    let to_complete = Completion {
        visibility: &pool.visibility,
        active,
        inspectable,
        areas,
    };
    let completed = to_complete.greedily(&sol.chosen, required);
    if completed.len() > greedy.chosen.len() || !meets(&completed) {
        return greedy;
    }
    sol.chosen = completed;
    sol.status = cover::CoverStatus::SampleCompleted;
    sol.greedy = greedy.chosen;
    sol
}

/// What a cover over a sample is completed from: the poses `active` of `visibility`, to see
/// the `inspectable` faces (of `areas`).
struct Completion<'a> {
    visibility: &'a VisibilityMatrix,
    active: &'a [usize],
    inspectable: &'a BitSet,
    areas: &'a [f64],
}

impl Completion<'_> {
    /// `chosen` and, one at a time, the pose of `active` that adds the most of the
    /// `inspectable` faces still unseen (the lowest index on ties), until `required.faces` of
    /// them are seen; then the one adding the most area, until `required.area` is; or until
    /// no pose adds any. Sorted.
    fn greedily(&self, chosen: &[usize], required: Requirement) -> Vec<usize> {
        let mut chosen = chosen.to_vec();
        let mut seen = self.visibility.union(&chosen);
        seen.intersect_with(self.inspectable);
        loop {
            let by_count = seen.count() < required.faces;
            if !by_count && cover::area_of(&seen, self.areas) >= required.area {
                break;
            }
            let best = self
                .active
                .iter()
                .filter(|p| !chosen.contains(p))
                .map(|&p| {
                    let mut new = self.visibility.column(p).clone();
                    new.intersect_with(self.inspectable);
                    new.subtract(&seen);
                    let gain = if by_count {
                        new.count() as f64
                    } else {
                        cover::area_of(&new, self.areas)
                    };
                    (p, gain)
                })
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
            match best {
                Some((p, gain)) if gain > 0.0 => {
                    seen.union_with(self.visibility.column(p));
                    seen.intersect_with(self.inspectable);
                    chosen.push(p);
                }
                _ => break,
            }
        }
        chosen.sort_unstable();
        chosen
    }
}

/// The exact partial cover over the poses `active` of `pool`, with its indices mapped back
/// to the pool. (Not warm-started from the start cover: with that incumbent HiGHS 1.x
/// reported it optimal on the built-in gear although a cover of 25 exists against its 29 —
/// the start-solution fault of `cover::ilp::Solve`, for which no ILP gets a start now.) One
/// model over `active`, never sifted: column generation has already priced the pool.
fn cover_over(
    pool: &PosePool,
    active: &[usize],
    inspectable: BitSet,
    areas: &[f64],
    opts: &CoverOptions,
    with_lp_bound: bool,
) -> CoverSolution {
    let m = pool.visibility.restricted_to(active);
    let mut sol = cover::solve_directly(&m, &inspectable, areas, opts, with_lp_bound);
    let map = |v: &mut Vec<usize>| {
        for k in v.iter_mut() {
            *k = active[*k];
        }
        v.sort_unstable();
    };
    map(&mut sol.chosen);
    map(&mut sol.greedy);
    sol
}

/// The faces of `mask`, or a uniform sample of [`MAX_LP_FACES`] of them.
pub(super) fn face_sample(mask: &BitSet, seed: u64) -> BitSet {
    use rand::seq::SliceRandom;
    use rand::SeedableRng;
    let mut faces: Vec<usize> = mask.ones().collect();
    if faces.len() <= MAX_LP_FACES {
        return mask.clone();
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x4c50_4641);
    faces.shuffle(&mut rng);
    faces.truncate(MAX_LP_FACES);
    BitSet::from_indices(mask.len(), faces)
}

/// The `inspectable` faces the poses `chosen` of `pool` see.
pub(super) fn covered(pool: &PosePool, chosen: &[usize], inspectable: &BitSet) -> BitSet {
    let mut u = pool.visibility.union(chosen);
    u.intersect_with(inspectable);
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_cover_that_falls_short_is_completed_by_the_poses_adding_most() {
        // 8 faces, face 7 not inspectable. Poses: 0 {0,1,2}, 1 {3,4}, 2 {5,6,7}, 3 {5},
        // 4 {6, 5}, 5 {0,1,2,3,4,5,6} (not active). The sample's cover {0} sees 3 faces.
        let cols = [
            vec![0, 1, 2],
            vec![3, 4],
            vec![5, 6, 7],
            vec![5],
            vec![6, 5],
            vec![0, 1, 2, 3, 4, 5, 6],
        ];
        let m = VisibilityMatrix::from_columns(
            8,
            cols.iter()
                .map(|c| BitSet::from_fn(8, |f| c.contains(&f)))
                .collect(),
        );
        let inspectable = BitSet::from_fn(8, |f| f < 7);
        let active = [0, 1, 2, 3, 4];
        let areas = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0, 1.0];
        let c = Completion {
            visibility: &m,
            active: &active,
            inspectable: &inspectable,
            areas: &areas,
        };
        let faces = Requirement::faces_only;
        // Six faces: pose 1 or pose 2/4 adds two inspectable faces each (pose 2's third is
        // not inspectable); the lowest index wins the tie, then one more is needed.
        assert_eq!(c.greedily(&[0], faces(5)), vec![0, 1]);
        assert_eq!(c.greedily(&[0], faces(6)), vec![0, 1, 2]);
        assert_eq!(c.greedily(&[0], faces(7)), vec![0, 1, 2]);
        // Already enough: nothing added; more than the active poses can see: all they add.
        assert_eq!(c.greedily(&[0], faces(3)), vec![0]);
        let few = Completion { active: &[0, 3], ..c };
        assert_eq!(few.greedily(&[0], faces(7)), vec![0, 3]);
        // Five faces and area 6: {0, 1} has the faces but area 5; poses 2 and 4 each add
        // face 6 (area 10), pose 3 only face 5: the lowest index, 2.
        let r = Requirement { faces: 5, area: 6.0 };
        assert_eq!(c.greedily(&[0], r), vec![0, 1, 2]);
        // Three faces and area 12: {0} has the faces; pose 2 then adds the most area
        // (faces 5 and 6, 11), and {0, 2} has 14.
        let r = Requirement { faces: 3, area: 12.0 };
        assert_eq!(c.greedily(&[0], r), vec![0, 2]);
    }

    #[test]
    fn column_generation_models_a_seeded_sample_of_a_very_large_part() {
        let small = BitSet::from_fn(5000, |f| f % 3 != 0);
        assert_eq!(face_sample(&small, 1), small, "small parts are modelled whole");
        let large = BitSet::from_fn(30_000, |f| f % 4 != 0);
        let a = face_sample(&large, 1);
        assert_eq!(a.count(), MAX_LP_FACES);
        assert_eq!(
            a.count_and(&large),
            MAX_LP_FACES,
            "a sample of the inspectable faces"
        );
        assert_eq!(face_sample(&large, 1), a, "deterministic for a seed");
        assert_ne!(face_sample(&large, 2), a);
    }
}
