//! The LP relaxation of the partial cover with a dual price per face — what column generation
//! (design §6, global) prices new poses by. A pose not yet in the pool lowers the LP optimum
//! only if the prices of the faces it sees sum above 1: its reduced cost is `1 − Σ p_f`.
//!
//! HiGHS gives one dual per merged row (faces seen by exactly the same poses, see
//! [`super::reduce`]); each face of a merged row gets an equal share of it, so a pool pose's
//! price is exactly its LP reduced cost's complement, and a new pose seeing part of a merged
//! row is credited for the part it sees.

use super::{ilp, reduce, rows_of, Requirement};
use crate::bitset::BitSet;
use crate::visibility::VisibilityMatrix;

/// The LP optimum of the partial cover of a pool and the dual price of each face.
#[derive(Clone, Debug)]
pub struct FacePrices {
    /// The LP optimum: no set of the pool's poses reaching the requirement is smaller.
    pub lp_value: f64,
    /// Per face of the mesh, its price (≥ 0; 0 for faces outside the model).
    pub price: Vec<f64>,
    /// Per pose of the pool, its LP value `x_j ∈ [0, 1]`.
    pub x: Vec<f64>,
    /// Faces the cover must see.
    pub required: usize,
}

impl FacePrices {
    /// The summed price of the faces in `column`.
    pub fn of_column(&self, column: &BitSet) -> f64 {
        column.ones().map(|f| self.price[f]).sum()
    }

    /// `1 − Σ p_f`: negative for a pose that would lower the LP optimum.
    pub fn reduced_cost(&self, column: &BitSet) -> f64 {
        1.0 - self.of_column(column)
    }

    /// The faces with a positive price, the only ones a new pose is paid for.
    pub fn priced_faces(&self) -> Vec<u32> {
        (0..self.price.len())
            .filter(|&f| self.price[f] > 0.0)
            .map(|f| f as u32)
            .collect()
    }
}

/// Solves the LP of the partial cover of `inspectable` by the poses of `matrix` that sees
/// `required` faces (capped at what the poses see; see [`super::required_faces`]), and prices
/// every face. `None` when the LP fails or there is nothing to cover.
pub fn face_prices(
    matrix: &VisibilityMatrix,
    inspectable: &BitSet,
    required: usize,
    time_limit: f64,
) -> Option<FacePrices> {
    let seen = matrix.union_all();
    let faces: Vec<usize> = inspectable.ones().filter(|&f| seen.get(f)).collect();
    prices_of_rows(matrix, faces, required, time_limit)
}

/// [`face_prices`] for a pool's subset `matrix` (sifting, see [`super::sifting`]), with a row
/// for each of the pool's coverable faces `pool_faces` — those no pose of `matrix` sees too,
/// as rows that cannot be covered. Their prices are what a pose of the pool seeing them is
/// worth: left out, they would price at 0, and a pose that sees only such faces would never
/// join, however much it lowers the pool's LP.
pub fn face_prices_in_pool(
    matrix: &VisibilityMatrix,
    pool_faces: &BitSet,
    required: usize,
    time_limit: f64,
) -> Option<FacePrices> {
    prices_of_rows(matrix, pool_faces.ones().collect(), required, time_limit)
}

/// The LP over one row per face of `faces` (merged where the poses see them alike).
fn prices_of_rows(
    matrix: &VisibilityMatrix,
    faces: Vec<usize>,
    required: usize,
    time_limit: f64,
) -> Option<FacePrices> {
    let required = required.min(faces.len());
    if required == 0 {
        return None;
    }
    let (unique, weights, merged_into) = reduce::merge_identical_indexed(rows_of(matrix, &faces));
    let n = matrix.pose_count();
    let lp = ilp::partial_cover(
        &unique,
        &weights,
        &[],
        Requirement::faces_only(required),
        n,
        ilp::Solve::lp(time_limit),
    )?;
    // Rows `y_r − Σ x_j ≤ 0` of a minimisation: HiGHS's duals are ≤ 0, the price is −dual.
    let mut price = vec![0.0; matrix.face_count()];
    for (k, &f) in faces.iter().enumerate() {
        let r = merged_into[k];
        price[f] = (-lp.row_duals[r]).max(0.0) / weights[r] as f64;
    }
    Some(FacePrices {
        lp_value: lp.dual_bound,
        price,
        x: lp.x,
        required,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn pool_poses_have_no_negative_reduced_cost_and_the_support_prices_at_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for trial in 0..20 {
            let n = rng.random_range(4..20);
            let faces = rng.random_range(20..80);
            let cols: Vec<BitSet> = (0..n)
                .map(|_| {
                    BitSet::from_indices(
                        faces,
                        (0..faces).filter(|_| rng.random_bool(0.2)).collect::<Vec<_>>(),
                    )
                })
                .collect();
            let m = VisibilityMatrix::from_columns(faces, cols.clone());
            let all = BitSet::from_fn(faces, |_| true);
            let target = rng.random_range(0.5..1.0);
            let coverable = m.union_all().count();
            let required = crate::cover::required_faces(target, faces, coverable);
            let Some(p) = face_prices(&m, &all, required, 10.0) else {
                continue;
            };
            assert_eq!(p.required, required);
            for (j, c) in cols.iter().enumerate() {
                let d = p.reduced_cost(c);
                assert!(d > -1e-7, "trial {trial}: pose {j} has reduced cost {d}");
                if p.x[j] > 1e-6 && p.x[j] < 1.0 - 1e-6 {
                    assert!(
                        d.abs() < 1e-6,
                        "trial {trial}: basic pose {j} has reduced cost {d}"
                    );
                }
            }
            assert!(p.price.iter().all(|&v| v >= 0.0));
            let total: f64 = p.x.iter().sum();
            assert!((total - p.lp_value).abs() < 1e-6);
            // A pose seeing every face would price above 1 unless one pose already covers it.
            let everything = BitSet::from_fn(faces, |_| true);
            assert!(p.of_column(&everything) >= 1.0 - 1e-6);
        }
    }
}
