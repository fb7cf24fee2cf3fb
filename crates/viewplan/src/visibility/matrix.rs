//! The visibility matrix `V ∈ {0,1}^{M×N}` (eq. 6, design §3): one bit column per pose,
//! column `j` being `c(q_j)`, the faces pose `j` sees (eq. 7).

use crate::bitset::BitSet;

/// `V`: faces × poses, one bit column per pose.
#[derive(Clone, Debug, PartialEq)]
pub struct VisibilityMatrix {
    faces: usize,
    columns: Vec<BitSet>,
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
    pub fn from_columns(faces: usize, columns: Vec<BitSet>) -> Self {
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
    pub fn column(&self, j: usize) -> &BitSet {
        &self.columns[j]
    }

    pub fn columns(&self) -> &[BitSet] {
        &self.columns
    }

    pub fn push(&mut self, column: BitSet) {
        assert_eq!(column.len(), self.faces);
        self.columns.push(column);
    }

    /// Faces seen by at least one pose of `subset`.
    pub fn union<'a>(&self, subset: impl IntoIterator<Item = &'a usize>) -> BitSet {
        let mut u = BitSet::new(self.faces);
        for &j in subset {
            u.union_with(&self.columns[j]);
        }
        u
    }

    /// Faces seen by any pose.
    pub fn union_all(&self) -> BitSet {
        let mut u = BitSet::new(self.faces);
        for c in &self.columns {
            u.union_with(c);
        }
        u
    }

    /// For each face, the number of poses of `subset` that see it.
    pub fn face_hits<'a>(&self, subset: impl IntoIterator<Item = &'a usize>) -> Vec<u32> {
        let mut hits = vec![0u32; self.faces];
        for &j in subset {
            for i in self.columns[j].ones() {
                hits[i] += 1;
            }
        }
        hits
    }

    /// The matrix of the poses `subset` only, in that order.
    pub fn restricted_to(&self, subset: &[usize]) -> VisibilityMatrix {
        let columns = subset.iter().map(|&j| self.columns[j].clone()).collect();
        VisibilityMatrix::from_columns(self.faces, columns)
    }

    /// Every pose's index, for the whole-matrix forms of [`union`](Self::union) and
    /// [`face_hits`](Self::face_hits).
    pub fn all_poses(&self) -> Vec<usize> {
        (0..self.columns.len()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unions_and_hits_over_subsets() {
        let col = |v: &[usize]| BitSet::from_fn(6, |i| v.contains(&i));
        let m = VisibilityMatrix::from_columns(6, vec![col(&[0, 1]), col(&[1, 2]), col(&[5])]);
        assert_eq!(m.union(&[0, 2]).ones().collect::<Vec<_>>(), vec![0, 1, 5]);
        assert_eq!(m.union_all().ones().collect::<Vec<_>>(), vec![0, 1, 2, 5]);
        assert_eq!(m.face_hits(&m.all_poses()), vec![1, 2, 1, 0, 0, 1]);
        assert_eq!(m.face_hits(&[1]), vec![0, 1, 1, 0, 0, 0]);
        assert_eq!((m.face_count(), m.pose_count()), (6, 3));
    }
}
