//! What a partial cover must see: a share of the inspectable faces by count *and* by area
//! (design §3 defines coverage both ways and reports both).
//!
//! A target by face count alone lets a cover leave out any face whose pose it can save,
//! whatever its size. On a CAD mesh, where one flat side may be two triangles, that loses
//! surface out of all proportion to the count: the bracket of Table I, planned from its STL
//! at a 99.8 % target, once met its 5 697 faces with 12 poses and missed one large face —
//! 97.76 % of the area, where another 12-pose cover of the same pool saw 99.998 %. The area
//! half of the requirement is the same share of the area the poses can see at all (not of
//! all inspectable area), so that it never asks for more than is there: a cell that cannot
//! see 0.3 % of the area would otherwise force every face it can see into the cover.

use crate::bitset::BitSet;

/// Relative slack on the area requirement, for the rounding of float sums taken in
/// different orders by the solver and by the checks.
const AREA_TOLERANCE: f64 = 1e-9;

/// Faces (count) and area (model units²) a partial cover must see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Requirement {
    pub faces: usize,
    pub area: f64,
}

impl Requirement {
    /// A requirement on the face count only (the LPs that price poses, and covers that
    /// have no areas to weigh).
    pub fn faces_only(faces: usize) -> Self {
        Requirement { faces, area: 0.0 }
    }

    /// The requirement of the share `target` of the `inspectable` faces: by count capped at
    /// the `coverable` ones ([`super::required_faces`]), by area that share of the coverable
    /// faces' area. `areas` is per face of the mesh.
    pub fn of_target(target: f64, inspectable: usize, coverable: &BitSet, areas: &[f64]) -> Self {
        let t = target.clamp(0.0, 1.0);
        Requirement {
            faces: super::required_faces(t, inspectable, coverable.count()),
            area: t * area_of(coverable, areas) * (1.0 - AREA_TOLERANCE),
        }
    }

    /// Whether `faces` faces of `area` in all meet it.
    pub fn met(&self, faces: usize, area: f64) -> bool {
        faces >= self.faces && area >= self.area
    }

    /// Whether the faces of `seen` (already restricted to the inspectable ones) meet it.
    pub fn met_by(&self, seen: &BitSet, areas: &[f64]) -> bool {
        self.met(seen.count(), area_of(seen, areas))
    }
}

/// The summed area of the faces of `faces`.
pub fn area_of(faces: &BitSet, areas: &[f64]) -> f64 {
    faces.ones().map(|f| areas[f]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_area_share_is_of_what_the_poses_can_see() {
        // Four faces of areas 1, 2, 3, 4, of which the poses see the last three (area 9).
        let areas = [1.0, 2.0, 3.0, 4.0];
        let coverable = BitSet::from_indices(4, vec![1, 2, 3]);
        let r = Requirement::of_target(0.5, 4, &coverable, &areas);
        assert_eq!(r.faces, 2);
        assert!((r.area - 4.5).abs() < 1e-6, "{}", r.area);
        // Two faces of area 5 meet it, two of area 4 do not, one of area 7 does not either.
        assert!(r.met_by(&BitSet::from_indices(4, vec![1, 2]), &areas));
        assert!(!r.met_by(&BitSet::from_indices(4, vec![0, 2]), &areas));
        assert!(!r.met_by(&BitSet::from_indices(4, vec![3]), &areas));
        // The whole coverable area meets a target of 1 despite float rounding.
        let all = Requirement::of_target(1.0, 4, &coverable, &areas);
        assert!(all.met_by(&coverable, &areas));
    }
}
