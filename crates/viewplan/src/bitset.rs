//! A set of small indices as packed bits: the faces a pose sees (a column of the visibility
//! matrix, eq. 7 of design §3), or the poses that see a face (a row, in the set cover).
//! Unions, intersections and counts work a 64-bit word at a time.

/// A set of indices below `len` (faces, or poses) as packed bits.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BitSet {
    words: Vec<u64>,
    len: usize,
}

impl BitSet {
    /// An empty set over `len` indices.
    pub fn new(len: usize) -> Self {
        BitSet {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    /// The set of indices where `f` is true.
    pub fn from_fn(len: usize, f: impl Fn(usize) -> bool) -> Self {
        let mut c = BitSet::new(len);
        for i in 0..len {
            if f(i) {
                c.set(i);
            }
        }
        c
    }

    /// The set of the given indices (each below `len`).
    pub fn from_indices(len: usize, members: impl IntoIterator<Item = usize>) -> Self {
        let mut c = BitSet::new(len);
        for i in members {
            c.set(i);
        }
        c
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    pub fn get(&self, i: usize) -> bool {
        self.words[i >> 6] >> (i & 63) & 1 == 1
    }

    #[inline]
    pub fn set(&mut self, i: usize) {
        self.words[i >> 6] |= 1 << (i & 63);
    }

    /// Number of members.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Adds every member of `other`.
    pub fn union_with(&mut self, other: &BitSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a |= b;
        }
    }

    /// Keeps only the members of `other`.
    pub fn intersect_with(&mut self, other: &BitSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= b;
        }
    }

    /// Removes every member of `other`.
    pub fn subtract(&mut self, other: &BitSet) {
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a &= !b;
        }
    }

    /// `|self ∩ other|`.
    pub fn count_and(&self, other: &BitSet) -> usize {
        self.words
            .iter()
            .zip(&other.words)
            .map(|(a, b)| (a & b).count_ones() as usize)
            .sum()
    }

    /// The members, in increasing order.
    pub fn ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &word)| {
            let mut bits = word;
            std::iter::from_fn(move || {
                if bits == 0 {
                    return None;
                }
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                Some(w * 64 + b)
            })
        })
    }

    /// The packed words (bit `i` of word `w` is index `64·w + i`).
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_operations_agree_with_a_hash_set() {
        use std::collections::BTreeSet;
        let a_idx: BTreeSet<usize> = [0, 3, 63, 64, 65, 127, 128, 199].into();
        let b_idx: BTreeSet<usize> = [3, 4, 64, 128, 150].into();
        let a = BitSet::from_fn(200, |i| a_idx.contains(&i));
        let b = BitSet::from_fn(200, |i| b_idx.contains(&i));
        assert_eq!(a.count(), 8);
        assert_eq!(
            a.ones().collect::<Vec<_>>(),
            a_idx.iter().copied().collect::<Vec<_>>()
        );
        assert_eq!(a.count_and(&b), a_idx.intersection(&b_idx).count());
        let mut u = a.clone();
        u.union_with(&b);
        assert_eq!(
            u.ones().collect::<BTreeSet<_>>(),
            a_idx.union(&b_idx).copied().collect()
        );
        let mut i = a.clone();
        i.intersect_with(&b);
        assert_eq!(
            i.ones().collect::<BTreeSet<_>>(),
            a_idx.intersection(&b_idx).copied().collect()
        );
        let mut d = a.clone();
        d.subtract(&b);
        assert_eq!(
            d.ones().collect::<BTreeSet<_>>(),
            a_idx.difference(&b_idx).copied().collect()
        );
        assert!(a.get(199) && !a.get(198));
        assert_eq!(BitSet::from_indices(200, a_idx.iter().copied()), a);
        assert_eq!(BitSet::new(0).len(), 0);
        assert!(BitSet::new(0).is_empty());
    }
}
