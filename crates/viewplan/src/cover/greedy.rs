//! Greedy set cover, the ILP's comparison and fallback (design §7): repeatedly take
//! the pose that adds the most uncovered row weight, the lowest index on ties.

use crate::bitset::BitSet;

/// Greedy set cover: repeatedly take the pose that covers the most uncovered rows (ties:
/// the lowest index). Returns the poses in the order taken.
pub fn greedy(rows: &[BitSet], poses: usize) -> Vec<usize> {
    greedy_weighted(rows, &vec![1; rows.len()], poses, rows.len())
}

/// Greedy partial cover: repeatedly take the pose adding the most uncovered row weight (ties:
/// the lowest index) until the covered weight reaches `required` or no pose adds any.
pub fn greedy_weighted(rows: &[BitSet], weights: &[usize], poses: usize, required: usize) -> Vec<usize> {
    let mut covered = vec![false; rows.len()];
    let mut have = 0;
    // Rows of each pose.
    let mut by_pose: Vec<Vec<usize>> = vec![Vec::new(); poses];
    for (r, row) in rows.iter().enumerate() {
        for p in row.ones() {
            by_pose[p].push(r);
        }
    }
    let mut chosen = Vec::new();
    while have < required {
        let (best, gain) = (0..poses)
            .map(|p| {
                (
                    p,
                    by_pose[p]
                        .iter()
                        .filter(|&&r| !covered[r])
                        .map(|&r| weights[r])
                        .sum::<usize>(),
                )
            })
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
            .expect("at least one pose");
        if gain == 0 {
            break;
        }
        for &r in &by_pose[best] {
            if !covered[r] {
                covered[r] = true;
                have += weights[r];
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
}
