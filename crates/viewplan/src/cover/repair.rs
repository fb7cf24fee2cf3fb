//! Cheap repairs of a cover that misses rows or holds poses it does not need, for the rounds
//! of [`super::row_generation`]: a round's cover of its subset of rows has the fewest poses
//! proven so far, but misses a few rows left out of the subset. One pose swapped for another
//! often covers them at the same size — which is then optimal, without another round.

use crate::bitset::BitSet;

/// How many of `chosen` see each row.
fn seen_counts(rows: &[BitSet], chosen: &BitSet) -> Vec<usize> {
    rows.iter().map(|r| r.count_and(chosen)).collect()
}

/// `chosen` with one pose replaced by another (the first pose of `chosen` in its order for
/// which any works, by the lowest-numbered replacement) such that every row is covered, if
/// there is such a swap. A swap of `p` for `q` covers every row exactly when `q` sees every
/// row no pose of `chosen` sees and every row only `p` sees: the poses seeing all those rows
/// are the intersection of their rows.
pub fn swap_to_cover(rows: &[BitSet], chosen: &[usize], poses: usize) -> Option<Vec<usize>> {
    let set = BitSet::from_indices(poses, chosen.iter().copied());
    let counts = seen_counts(rows, &set);
    let missing: Vec<usize> = (0..rows.len()).filter(|&r| counts[r] == 0).collect();
    if missing.is_empty() {
        return Some(chosen.to_vec());
    }
    let mut seeing_missing = BitSet::from_fn(poses, |_| true);
    for &r in &missing {
        seeing_missing.intersect_with(&rows[r]);
    }
    if seeing_missing.count() == 0 {
        return None;
    }
    for (k, &p) in chosen.iter().enumerate() {
        let mut candidates = seeing_missing.clone();
        for (r, row) in rows.iter().enumerate() {
            if counts[r] == 1 && row.get(p) {
                candidates.intersect_with(row);
                if candidates.count() == 0 {
                    break;
                }
            }
        }
        let replacement = candidates.ones().next();
        if let Some(q) = replacement {
            let mut swapped = chosen.to_vec();
            swapped[k] = q;
            return Some(swapped);
        }
    }
    None
}

/// `chosen` (a cover of every row) without the poses it does not need: each pose, last first,
/// is dropped if every row stays seen by another.
pub fn without_redundant(rows: &[BitSet], chosen: &[usize], poses: usize) -> Vec<usize> {
    let mut counts = seen_counts(rows, &BitSet::from_indices(poses, chosen.iter().copied()));
    let mut kept = chosen.to_vec();
    for k in (0..chosen.len()).rev() {
        let p = chosen[k];
        let needed = rows
            .iter()
            .enumerate()
            .any(|(r, row)| counts[r] == 1 && row.get(p));
        if !needed {
            kept.remove(k);
            for (r, row) in rows.iter().enumerate() {
                if row.get(p) {
                    counts[r] -= 1;
                }
            }
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(poses: usize, sets: &[&[usize]]) -> Vec<BitSet> {
        sets.iter()
            .map(|s| BitSet::from_indices(poses, s.iter().copied()))
            .collect()
    }

    #[test]
    fn a_swap_covers_the_missed_row_and_keeps_what_only_the_dropped_pose_saw() {
        // Rows 0–1 need pose 0 or 3; row 2 is missed by {0, 1}; pose 2 sees rows 2 and 3,
        // pose 3 sees rows 0, 1 and 2.
        let r = rows(4, &[&[0, 3], &[0, 3], &[2, 3], &[1, 2]]);
        // Dropping 0 for 3 keeps rows 0–1 and covers row 2; dropping 1 for 2 would also work,
        // but 0 comes first.
        assert_eq!(swap_to_cover(&r, &[0, 1], 4), Some(vec![3, 1]));
        // A cover is returned as it is.
        assert_eq!(swap_to_cover(&r, &[3, 1], 4), Some(vec![3, 1]));
        // Two missed rows no single pose sees together: no swap.
        let r = rows(4, &[&[0], &[2], &[3]]);
        assert_eq!(swap_to_cover(&r, &[0, 1], 4), None);
    }

    #[test]
    fn a_swap_that_would_uncover_a_row_is_not_made() {
        // Pose 3 sees the missed row 2 but not row 0, which only pose 0 sees, nor row 1,
        // which only pose 1 sees.
        let r = rows(4, &[&[0, 2], &[1, 2], &[3]]);
        assert_eq!(swap_to_cover(&r, &[0, 1], 4), None);
    }

    #[test]
    fn redundant_poses_are_dropped_last_first() {
        let r = rows(4, &[&[0, 2], &[1, 2], &[3]]);
        // Last first: 3 is needed (row 2), 2 is not (0 and 1 see rows 0 and 1), and then 1
        // and 0 are.
        assert_eq!(without_redundant(&r, &[0, 1, 2, 3], 4), vec![0, 1, 3]);
        assert_eq!(without_redundant(&r, &[2, 3], 4), vec![2, 3]);
    }
}
