//! Greedy set cover, the ILP's comparison and fallback (design §7): repeatedly take
//! the pose that adds the most uncovered row weight, the lowest index on ties.

use rayon::prelude::*;

use super::{area_of, Requirement};
use crate::bitset::BitSet;
use crate::visibility::VisibilityMatrix;

/// Greedy set cover: repeatedly take the pose that covers the most uncovered rows (ties:
/// the lowest index). Returns the poses in the order taken.
pub fn greedy(rows: &[BitSet], poses: usize) -> Vec<usize> {
    greedy_weighted(rows, &vec![1; rows.len()], poses, rows.len())
}

/// Greedy partial cover: repeatedly take the pose adding the most uncovered row weight (ties:
/// the lowest index) until the covered weight reaches `required` or no pose adds any.
pub fn greedy_weighted(rows: &[BitSet], weights: &[usize], poses: usize, required: usize) -> Vec<usize> {
    greedy_partial(&[], rows, weights, &[], Requirement::faces_only(required), poses)
}

/// Greedy partial cover by count and area, from the poses `start` (kept, first in the
/// result): [`greedy_weighted`] to the face count, then, while the rows covered have less than
/// `required.area` (`row_areas`, per row), the pose adding the most uncovered area (ties: the
/// lowest index). Count first, so that where the count brings the area with it the cover is
/// greedy's by count, as before areas were weighed.
pub fn greedy_partial(
    start: &[usize],
    rows: &[BitSet],
    weights: &[usize],
    row_areas: &[f64],
    required: Requirement,
    poses: usize,
) -> Vec<usize> {
    let mut covered = vec![false; rows.len()];
    let (mut faces, mut area) = (0, 0.0);
    // Rows of each pose.
    let mut by_pose: Vec<Vec<usize>> = vec![Vec::new(); poses];
    for (r, row) in rows.iter().enumerate() {
        for p in row.ones() {
            by_pose[p].push(r);
        }
    }
    let area_of = |r: usize| row_areas.get(r).copied().unwrap_or(0.0);
    for &p in start {
        for &r in &by_pose[p] {
            if !covered[r] {
                covered[r] = true;
                faces += weights[r];
                area += area_of(r);
            }
        }
    }
    let mut chosen = start.to_vec();
    loop {
        let by_count = faces < required.faces;
        if !by_count && area >= required.area {
            break;
        }
        let gain = |p: usize| -> f64 {
            let new = by_pose[p].iter().filter(|&&r| !covered[r]);
            if by_count {
                new.map(|&r| weights[r]).sum::<usize>() as f64
            } else {
                new.map(|&r| area_of(r)).sum()
            }
        };
        let Some((best, g)) = (0..poses)
            .map(|p| (p, gain(p)))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        else {
            break;
        };
        if g <= 0.0 {
            break;
        }
        for &r in &by_pose[best] {
            if !covered[r] {
                covered[r] = true;
                faces += weights[r];
                area += area_of(r);
            }
        }
        chosen.push(best);
    }
    chosen
}

/// Greedy partial cover straight from the columns of `matrix` (the same choice as
/// [`greedy_partial`] on the merged rows of the `wanted` faces): from the poses `start`
/// (kept, first in the result), the pose of `candidates` that sees most wanted faces not yet
/// seen (the lowest index on ties) until `required.faces` are seen; then the one adding the
/// most area (`areas`, per face of the mesh) until `required.area` is; or until no pose adds
/// any. Column-wise because on a large pool the rows are what does not fit: the 69 000-face
/// rabbit with 20 000 poses has GBs of per-pose row lists (see [`super::sifting`]).
pub fn greedy_columns(
    matrix: &VisibilityMatrix,
    candidates: &[usize],
    start: &[usize],
    wanted: &BitSet,
    areas: &[f64],
    required: Requirement,
) -> Vec<usize> {
    let mut left = wanted.clone();
    let (mut faces, mut area) = (0, 0.0);
    // Takes pose `j`: what it adds leaves `left`; returns its count and area.
    let take = |j: usize, left: &mut BitSet| {
        let mut new = matrix.column(j).clone();
        new.intersect_with(left);
        left.subtract(&new);
        let added_area = if required.area > 0.0 {
            area_of(&new, areas)
        } else {
            0.0
        };
        (new.count(), added_area)
    };
    for &j in start {
        let (f, a) = take(j, &mut left);
        (faces, area) = (faces + f, area + a);
    }
    let mut chosen = start.to_vec();
    let best_of = |gain: &(dyn Fn(usize) -> f64 + Sync)| {
        candidates.par_iter().map(|&j| (j, gain(j))).reduce(
            || (usize::MAX, 0.0),
            |a, b| {
                if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) {
                    b
                } else {
                    a
                }
            },
        )
    };
    loop {
        let (best, gain) = if faces < required.faces {
            best_of(&|j| matrix.column(j).count_and(&left) as f64)
        } else if area < required.area {
            best_of(&|j| {
                let mut new = matrix.column(j).clone();
                new.intersect_with(&left);
                area_of(&new, areas)
            })
        } else {
            break;
        };
        if gain <= 0.0 {
            break;
        }
        let (f, a) = take(best, &mut left);
        (faces, area) = (faces + f, area + a);
        chosen.push(best);
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greedy_breaks_ties_by_index() {
        let b = |v: &[usize]| BitSet::from_fn(3, |i| v.contains(&i));
        // Rows: {0,1}, {0,1}, {2}: poses 0 and 1 tie on the first step.
        let rows = vec![b(&[0, 1]), b(&[1, 0]), b(&[2])];
        assert_eq!(greedy(&rows, 3), vec![0, 2]);
    }

    #[test]
    fn greedy_goes_on_for_the_area_once_the_count_is_met() {
        let b = |v: &[usize]| BitSet::from_fn(3, |i| v.contains(&i));
        // Three rows of one face each, pose i sees row i; row 2 is large.
        let rows = vec![b(&[0]), b(&[1]), b(&[2])];
        let (weights, areas) = (vec![1, 1, 1], vec![1.0, 1.0, 10.0]);
        // Two faces by count alone: poses 0 and 1 (ties by index), area 2.
        assert_eq!(greedy_weighted(&rows, &weights, 3, 2), vec![0, 1]);
        // Two faces and area 5: the count phase takes 0 and 1, the area phase then 2.
        let r = Requirement { faces: 2, area: 5.0 };
        assert_eq!(greedy_partial(&[], &rows, &weights, &areas, r, 3), vec![0, 1, 2]);
        // An area no pose can bring stops when nothing adds any.
        let r = Requirement {
            faces: 1,
            area: 100.0,
        };
        assert_eq!(greedy_partial(&[], &rows, &weights, &areas, r, 3), vec![0, 2, 1]);
        // From a start: pose 1 is kept and the area phase adds 2.
        let r = Requirement { faces: 1, area: 5.0 };
        assert_eq!(greedy_partial(&[1], &rows, &weights, &areas, r, 3), vec![1, 2]);
    }

    #[test]
    fn column_greedy_completes_a_start_from_its_candidates() {
        // 8 faces, face 7 not inspectable. Poses: 0 {0,1,2}, 1 {3,4}, 2 {5,6,7}, 3 {5},
        // 4 {6, 5}, 5 {0,1,2,3,4,5,6} (not active). The start {0} sees 3 faces.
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
        let c = |active: &[usize], r: Requirement| greedy_columns(&m, active, &[0], &inspectable, &areas, r);
        let faces = Requirement::faces_only;
        // Six faces: pose 1 or pose 2/4 adds two inspectable faces each (pose 2's third is
        // not inspectable); the lowest index wins the tie, then one more is needed.
        assert_eq!(c(&active, faces(5)), vec![0, 1]);
        assert_eq!(c(&active, faces(6)), vec![0, 1, 2]);
        assert_eq!(c(&active, faces(7)), vec![0, 1, 2]);
        // Already enough: nothing added; more than the active poses can see: all they add.
        assert_eq!(c(&active, faces(3)), vec![0]);
        assert_eq!(c(&[0, 3], faces(7)), vec![0, 3]);
        // Five faces and area 6: {0, 1} has the faces but area 5; poses 2 and 4 each add
        // face 6 (area 10), pose 3 only face 5: the lowest index, 2.
        let r = Requirement { faces: 5, area: 6.0 };
        assert_eq!(c(&active, r), vec![0, 1, 2]);
        // Three faces and area 12: {0} has the faces; pose 2 then adds the most area
        // (faces 5 and 6, 11), and {0, 2} has 14.
        let r = Requirement { faces: 3, area: 12.0 };
        assert_eq!(c(&active, r), vec![0, 2]);
    }
}
