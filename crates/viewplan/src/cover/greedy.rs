//! Greedy set cover, the ILP's comparison and fallback (design §7): repeatedly take
//! the pose that adds the most uncovered row weight, the lowest index on ties.

use super::Requirement;
use crate::bitset::BitSet;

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
}
