//! The objective of BO refinement, eq. 15b of design §6: `F = a·F3 + b·F2 + 1/(F1 + ε)` with
//! `F1` the share of the faces the ideal candidate saw that `w` loses (eq. 10's squared norm
//! over their number), `F2 = COV(w)` (eq. 11), `F3` the share of the still-uncovered
//! inspectable faces that `w` covers (eqs. 12–14). A colliding `w` scores 0.

use serde::Serialize;

use crate::bitset::BitSet;
use crate::visibility::InspectableSet;

/// Weights of eq. 15b.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ObjectiveWeights {
    /// Weight of `F3` (new coverage).
    pub a: f64,
    /// Weight of `F2` (own coverage).
    pub b: f64,
    /// `ε` in `1/(F1 + ε)`.
    pub epsilon: f64,
}

impl Default for ObjectiveWeights {
    fn default() -> Self {
        ObjectiveWeights {
            a: 1.0,
            b: 1.0,
            epsilon: 1.0,
        }
    }
}

/// The terms of eq. 15b at one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Objective {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f: f64,
    pub collides: bool,
}

/// Eq. 15b's terms for the faces `seen` from `w`, against the ideal candidate's inspectable
/// faces `reference` and the still-uncovered inspectable faces `uncovered`.
pub fn objective(
    seen: &BitSet,
    reference: &BitSet,
    uncovered: &BitSet,
    set: &InspectableSet,
    w: &ObjectiveWeights,
) -> Objective {
    let nref = reference.count();
    // eq. 10: ‖c(q_j) − c(w)‖² over the faces c(q_j) sees = the share of them w loses.
    let f1 = if nref == 0 {
        0.0
    } else {
        (nref - seen.count_and(reference)) as f64 / nref as f64
    };
    let f2 = set.coverage(seen).count;
    let nu = uncovered.count();
    let f3 = if nu == 0 {
        0.0
    } else {
        seen.count_and(uncovered) as f64 / nu as f64
    };
    Objective {
        f1,
        f2,
        f3,
        f: w.a * f3 + w.b * f2 + 1.0 / (f1 + w.epsilon),
        collides: false,
    }
}

/// The value of a colliding configuration: below any feasible one.
pub const COLLIDING: Objective = Objective {
    f1: 1.0,
    f2: 0.0,
    f3: 0.0,
    f: 0.0,
    collides: true,
};

/// The inspectable faces the ideal candidate would have seen: `c(q_j) ∩ S`, the reference of
/// `F1` (eq. 10).
pub fn reference_faces(ideal: &BitSet, inspectable: &InspectableSet) -> BitSet {
    let mut r = ideal.clone();
    r.intersect_with(&inspectable.mask);
    r
}

/// The inspectable faces that `covered` misses, the denominator of `F3` (eqs. 12–14).
pub fn uncovered_faces(covered: &BitSet, inspectable: &InspectableSet) -> BitSet {
    let mut u = inspectable.mask.clone();
    u.subtract(covered);
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objective_terms_on_a_hand_made_matrix() {
        // 10 faces; face 9 is on the fixture (not inspectable): |S| = 9, unit areas.
        let surface_like = InspectableSet {
            mask: BitSet::from_fn(10, |i| i < 9),
            areas: vec![1.0; 10],
            total_area: 9.0,
            count: 9,
        };
        let bits = |v: &[usize]| BitSet::from_fn(10, |i| v.contains(&i));
        // The ideal candidate saw faces {0,1,2,3}; faces {0..4} are already covered.
        let reference = reference_faces(&bits(&[0, 1, 2, 3, 9]), &surface_like);
        assert_eq!(reference, bits(&[0, 1, 2, 3]), "the fixture face is no reference");
        let covered = bits(&[0, 1, 2, 3, 4]);
        let uncovered = uncovered_faces(&covered, &surface_like);
        assert_eq!(uncovered.ones().collect::<Vec<_>>(), vec![5, 6, 7, 8]);
        // w sees {1, 2, 5, 9}: loses 0 and 3 of the reference → F1 = 2/4; covers 3 of the 9
        // inspectable faces → F2 = 3/9; covers 1 of the 4 uncovered → F3 = 1/4.
        let seen = bits(&[1, 2, 5, 9]);
        let o = objective(
            &seen,
            &reference,
            &uncovered,
            &surface_like,
            &ObjectiveWeights::default(),
        );
        assert!((o.f1 - 0.5).abs() < 1e-15);
        assert!((o.f2 - 1.0 / 3.0).abs() < 1e-15);
        assert!((o.f3 - 0.25).abs() < 1e-15);
        assert!((o.f - (0.25 + 1.0 / 3.0 + 1.0 / 1.5)).abs() < 1e-15);
        // Weights: a = 2, b = 0, ε = 0.5.
        let o = objective(
            &seen,
            &reference,
            &uncovered,
            &surface_like,
            &ObjectiveWeights {
                a: 2.0,
                b: 0.0,
                epsilon: 0.5,
            },
        );
        assert!((o.f - (0.5 + 1.0)).abs() < 1e-15);
        // Reduced coverage: the union of the covered set and w.
        let mut u = covered.clone();
        u.union_with(&seen);
        let c = surface_like.coverage(&u);
        assert_eq!(c.faces, 6);
        assert!((c.count - 6.0 / 9.0).abs() < 1e-15);
        assert!(COLLIDING.f < o.f);
    }
}
