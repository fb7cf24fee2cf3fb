//! Reductions of the set-cover model before the solver sees it: faces with identical sets of
//! seeing poses become one row (weighted by how many faces it stands for), and for the full
//! cover a row whose set contains another row's is dropped (covering the smaller set covers
//! it too).

use std::collections::HashMap;

use crate::bitset::BitSet;

/// Identical rows merged, in order of first appearance, each with the number of rows it
/// stands for.
pub fn merge_identical(rows: Vec<BitSet>) -> (Vec<BitSet>, Vec<usize>) {
    let (unique, weights, _) = merge_identical_indexed(rows);
    (unique, weights)
}

/// Per merged row of [`merge_identical_indexed`], the summed area of the faces it stands
/// for: `faces[k]` (a face of the mesh, `areas` per face) became the merged row
/// `merged_into[k]` of `rows`.
pub fn merged_row_areas(faces: &[usize], merged_into: &[usize], areas: &[f64], rows: usize) -> Vec<f64> {
    let mut row_areas = vec![0.0; rows];
    for (&f, &r) in faces.iter().zip(merged_into) {
        row_areas[r] += areas[f];
    }
    row_areas
}

/// [`merge_identical`], also giving for each input row the merged row it became.
pub fn merge_identical_indexed(rows: Vec<BitSet>) -> (Vec<BitSet>, Vec<usize>, Vec<usize>) {
    let mut index: HashMap<BitSet, usize> = HashMap::new();
    let mut unique: Vec<BitSet> = Vec::new();
    let mut weights: Vec<usize> = Vec::new();
    let mut merged_into = Vec::with_capacity(rows.len());
    for r in rows {
        match index.get(&r) {
            Some(&k) => {
                weights[k] += 1;
                merged_into.push(k);
            }
            None => {
                index.insert(r.clone(), unique.len());
                merged_into.push(unique.len());
                unique.push(r);
                weights.push(1);
            }
        }
    }
    (unique, weights, merged_into)
}

/// Drops every row that contains another row (deterministic: rows by size, then by first
/// appearance). `unique` must hold no duplicates.
pub fn drop_dominated(mut unique: Vec<BitSet>) -> Vec<BitSet> {
    unique.sort_by_key(|r| r.count());
    // Kept rows bucketed by their lowest pose: a kept row A ⊆ B must have its lowest pose in B.
    let n = unique.first().map_or(0, |r| r.len());
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut kept: Vec<BitSet> = Vec::new();
    for b in unique {
        let dominated = b.ones().any(|p| {
            buckets[p]
                .iter()
                .any(|&k| kept[k].count_and(&b) == kept[k].count())
        });
        if !dominated {
            if let Some(first) = b.ones().next() {
                buckets[first].push(kept.len());
            }
            kept.push(b);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_merges_and_drops_dominated_rows() {
        let b = |v: &[usize]| BitSet::from_fn(5, |i| v.contains(&i));
        let rows = vec![
            b(&[0, 1]),
            b(&[0, 1]),
            b(&[0, 1, 2]),
            b(&[3]),
            b(&[3, 4]),
            b(&[2, 4]),
        ];
        let (unique, weights) = merge_identical(rows);
        assert_eq!(unique.len(), 5);
        assert_eq!(weights, vec![2, 1, 1, 1, 1]);
        // {0,1,2} ⊇ {0,1} and {3,4} ⊇ {3} are dropped.
        let mut kept: Vec<Vec<usize>> = drop_dominated(unique)
            .iter()
            .map(|r| r.ones().collect())
            .collect();
        kept.sort();
        assert_eq!(kept, vec![vec![0, 1], vec![2, 4], vec![3]]);
    }
}
