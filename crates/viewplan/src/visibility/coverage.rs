//! Coverage (design §3): the share of the inspectable faces `S` that a set of poses sees at
//! least once, `COV(I) = |{i ∈ S : ∃ j ∈ I, V[i,j] = 1}| / |S|`, by face count (as the paper's
//! Table I) and weighted by face area.

use serde::Serialize;

use crate::bitset::BitSet;
use crate::surface::Surface;

/// Share of the inspectable set `S` that a set of faces covers (design §3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Coverage {
    /// Inspectable faces covered.
    pub faces: usize,
    /// `|covered ∩ S| / |S|`.
    pub count: f64,
    /// The same weighted by face area.
    pub area: f64,
}

/// The inspectable set `S` with face areas, for coverage figures.
#[derive(Clone, Debug)]
pub struct InspectableSet {
    pub mask: BitSet,
    pub areas: Vec<f64>,
    pub total_area: f64,
    pub count: usize,
}

impl InspectableSet {
    pub fn of(surface: &Surface) -> Self {
        let mask = BitSet::from_fn(surface.face_count(), |i| surface.inspectable[i]);
        InspectableSet {
            count: mask.count(),
            total_area: surface.inspectable_area(),
            areas: surface.areas.clone(),
            mask,
        }
    }

    /// The inspectable faces that also lie in `faces` (e.g. the reachable surface), for
    /// coverage stated against them.
    pub fn restricted_to(&self, faces: &BitSet) -> InspectableSet {
        let mut mask = self.mask.clone();
        mask.intersect_with(faces);
        let total_area = mask.ones().map(|i| self.areas[i]).sum();
        InspectableSet {
            count: mask.count(),
            total_area,
            areas: self.areas.clone(),
            mask,
        }
    }

    /// `COV` of a set of seen faces: by count and by area.
    pub fn coverage(&self, seen: &BitSet) -> Coverage {
        let mut area = 0.0;
        let mut faces = 0;
        for (w, (s, m)) in seen.words().iter().zip(self.mask.words()).enumerate() {
            let mut bits = s & m;
            faces += bits.count_ones() as usize;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                area += self.areas[w * 64 + b];
            }
        }
        Coverage {
            faces,
            count: if self.count == 0 {
                0.0
            } else {
                faces as f64 / self.count as f64
            },
            area: if self.total_area > 0.0 {
                area / self.total_area
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::cube;

    #[test]
    fn coverage_by_count_and_area() {
        let s = cube();
        let set = InspectableSet::of(&s);
        // The bottom two faces sit on the fixture.
        assert_eq!(set.count, 10);
        let top = BitSet::from_fn(s.face_count(), |i| s.normals[i].z > 0.99);
        let c = set.coverage(&top);
        assert_eq!(c.faces, 2);
        assert!((c.count - 0.2).abs() < 1e-12);
        assert!((c.area - 0.2).abs() < 1e-12);
        // A fixture face counts for nothing.
        let bottom = BitSet::from_fn(s.face_count(), |i| s.normals[i].z < -0.99);
        assert_eq!(set.coverage(&bottom).faces, 0);
    }
}
