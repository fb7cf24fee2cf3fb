//! The global method's covers over a seeded sample of a large part's faces (design §6,
//! *Cover*): which faces column generation models, and the exact cover of a pose set that,
//! over a sample, is completed greedily where it falls short over all faces.

use crate::bitset::BitSet;
use crate::cover::{self, CoverOptions, CoverSolution, Requirement};
use crate::refine::PosePool;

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
/// (`areas` per face of the mesh). Where column generation modelled a sample of the faces
/// (`modelled`), the ILP over all of them is out of reach too (on the rabbit it did not find a
/// bound in 30 s), so it is solved over the sample with the target raised by
/// [`SAMPLE_MARGIN`], and kept if it reaches `required` over all faces. Where it falls
/// short, it is completed greedily over all faces, and kept unless greedy over all faces
/// alone needs fewer poses (on the rabbit: the sample's 10 poses missed 104 faces of the
/// requirement, and the greedy cover over all faces took 13).
///
/// Over a sample no LP is solved and no bound is given (`CoverSolution::sampled_faces`): a
/// bound over the sample at the raised target bounds no cover of all faces (the rabbit's plan
/// had reported one of 7.8 and a gap of 27 % from it), and its LP took 2–6 s of the ILP's
/// limit — most of the start cover's 3 s. Nor is the LP over all faces solved: it cost the
/// rabbit 60 s for a number nobody read.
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
    let mut sol = cover_over(pool, active, modelled.clone(), areas, &o, false);
    let greedy_only = CoverOptions {
        exact: false,
        ..*opts
    };
    let greedy = || cover_over(pool, active, inspectable.clone(), areas, &greedy_only, false);
    if sol.chosen.is_empty() {
        sol = greedy();
    } else if !meets(&sol.chosen) {
        let greedy = greedy();
        let mut completed = cover::greedy_columns(
            &pool.visibility,
            active,
            &sol.chosen,
            inspectable,
            areas,
            required,
        );
        completed.sort_unstable();
        if completed.len() > greedy.chosen.len() || !meets(&completed) {
            sol = greedy;
        } else {
            sol.chosen = completed;
            sol.status = cover::CoverStatus::SampleCompleted;
            sol.greedy = greedy.chosen;
        }
    }
    // No bound: whichever cover it is, the sample's LP and ILP bound none of all faces.
    sol.sampled_faces = Some(modelled.count());
    sol.lp_bound = 0.0;
    sol.dual_bound = 0.0;
    sol.gap = cover::gap(sol.chosen.len(), 0.0);
    sol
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
    use crate::geometry::Pose;
    use crate::refine::PoseOrigin;
    use rand::{Rng, SeedableRng};

    /// A cover over a sample of the faces meets the requirement over all of them and gives
    /// no bound; over all faces, the same pool's cover has its LP bound and the gap to it.
    #[test]
    fn a_cover_over_a_sample_meets_the_requirement_and_claims_no_bound() {
        let faces = 400;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut pool = PosePool::new(faces);
        for _ in 0..30 {
            let seen: Vec<usize> = (0..faces).filter(|_| rng.random_bool(0.2)).collect();
            let column = BitSet::from_indices(faces, seen);
            pool.push(Vec::new(), Pose::identity(), PoseOrigin::Sampled, column);
        }
        let inspectable = BitSet::from_fn(faces, |_| true);
        let areas = vec![1.0; faces];
        let active: Vec<usize> = (0..pool.len()).collect();
        let coverable = pool.visibility.union_all();
        let target = 0.9;
        let required = Requirement::of_target(target, faces, &coverable, &areas);
        let opts = CoverOptions {
            coverage_target: Some(target),
            time_limit: 10.0,
            ..Default::default()
        };
        let modelled = BitSet::from_fn(faces, |f| f % 4 == 0);
        let sampled = exact_cover(&pool, &active, &inspectable, &modelled, &areas, required, &opts);
        assert!(required.met_by(&covered(&pool, &sampled.chosen, &inspectable), &areas));
        assert_eq!(sampled.sampled_faces, Some(100));
        assert_eq!((sampled.lp_bound, sampled.dual_bound), (0.0, 0.0));
        assert_eq!(sampled.gap, 1.0, "against the trivial bound");
        assert!(sampled.bound_summary().contains("no bound"));
        let whole = exact_cover(
            &pool,
            &active,
            &inspectable,
            &inspectable,
            &areas,
            required,
            &opts,
        );
        assert_eq!(whole.sampled_faces, None);
        assert!(whole.lp_bound > 1.0 && whole.lp_bound <= whole.chosen.len() as f64 + 1e-9);
        assert!(whole.bound_summary().starts_with("LP bound"));
        // The whole ILP is exact: a sample's cover is never smaller than it.
        assert!(
            whole.chosen.len() <= sampled.chosen.len()
                || !matches!(whole.status, cover::CoverStatus::Optimal)
        );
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
