//! The restricted master problem of column generation (design §6, global), kept from one
//! round to the next: the LP relaxation of the partial cover over the poses that joined so
//! far, with a row `y_f − Σ_{j sees f} x_j ≤ 0` for each face it models and the target row
//! `Σ y_f ≥ required`, the requirement capped at the faces the poses see (as
//! [`fn@super::face_prices`] caps it). A round adds columns only, so the last optimal basis stays a basis
//! (the new `x_j` enter at 0) and HiGHS starts from it instead of from scratch: on the
//! rabbit's 6 000 sampled faces a fresh solve took 1.5 to 4.6 s once 500 poses had joined.
//!
//! One row per face, not per class of faces that the poses see alike as [`fn@super::face_prices`]
//! merges them: a class splits whenever a new pose sees part of it, and rows cannot be split
//! in place. HiGHS may then put a class's price on any of its faces; each face gets the
//! class's mean, which is an optimal dual too (the poses' reduced costs depend on the class
//! sums only, and `Σ max(0, μ − p_f)` is convex in the prices, so averaging cannot raise it),
//! and the very price rule of [`fn@super::face_prices`]. Faces no pose of the master sees get
//! price 0, as there.
//!
//! Sifting ([`super::sifting`]) does not use it: there the LP models every face of the pool,
//! and on the 69 000-face rabbit with 20 000 poses its first solve over unmerged rows did not
//! finish in the 5 s that `--cover-time-limit 15` leaves it, where the merged fresh LP takes
//! 0.55 s.

use highs::{Col, ColProblem, HighsModelStatus, Model, Row, Sense, SolvedModel};

use super::{face_prices::FacePrices, reduce};
use crate::bitset::BitSet;

/// The partial cover's LP over a growing set of poses; see the module.
pub struct RestrictedMaster {
    /// Per face of the mesh, its row's index, or [`NO_ROW`] for faces the LP does not model.
    row_of: Vec<u32>,
    /// The modelled faces and their rows, in row order.
    faces: Vec<usize>,
    rows: Vec<Row>,
    /// The target row's right-hand side, a column fixed at the capped requirement: column
    /// bounds can change without losing the basis.
    requirement: Col,
    /// The modelled faces (rows) some pose sees.
    seen: BitSet,
    /// Per pose that joined, the modelled faces it sees (as rows).
    columns: Vec<Vec<usize>>,
    required: usize,
    /// `None` only while HiGHS holds it to solve.
    model: Option<Model>,
    /// Wall seconds this model has spent in HiGHS so far: HiGHS's time limit counts the run
    /// time of all its solves, not only the next one's.
    spent: f64,
}

impl RestrictedMaster {
    /// The LP of covering `required` of `faces` (faces of a mesh of `face_count`), with no
    /// pose yet: [`fn@super::face_prices`]'s LP, the requirement capped at the faces the poses
    /// see and those they do not see free.
    pub fn new(face_count: usize, faces: &BitSet, required: usize) -> Self {
        let mut pb = ColProblem::new();
        let mut row_of = vec![NO_ROW; face_count];
        let faces: Vec<usize> = faces.ones().collect();
        let rows: Vec<Row> = faces.iter().map(|_| pb.add_row(..=0.0)).collect();
        for (r, &f) in faces.iter().enumerate() {
            row_of[f] = r as u32;
        }
        // `Σ y_f − requirement ≥ 0`.
        let target = pb.add_row(0.0..);
        // `y_f ∈ [0, 1]`: in its face's row and, with weight 1, in the target row.
        for &row in &rows {
            pb.add_column(0.0, 0.0..=1.0, [(row, 1.0), (target, 1.0)]);
        }
        let mut model = pb.optimise(Sense::Minimise);
        model.make_quiet();
        model.set_option("threads", 1);
        model.set_option("random_seed", 0);
        let requirement = model.add_col(0.0, 0.0..=0.0, [(target, -1.0)]);
        RestrictedMaster {
            seen: BitSet::new(faces.len()),
            requirement,
            row_of,
            faces,
            rows,
            columns: Vec::new(),
            required,
            model: Some(model),
            spent: 0.0,
        }
    }

    /// Sets how many of the modelled faces the cover must see (still capped at the faces the
    /// poses see). Only the bound of the requirement column moves, so the next solve still
    /// starts from the last basis.
    pub fn set_required(&mut self, required: usize) {
        self.required = required;
    }

    /// Adds a pose that sees the faces of `column` (faces the LP does not model are ignored).
    pub fn add_pose(&mut self, column: &BitSet) {
        let rows: Vec<usize> = column
            .ones()
            .filter_map(|f| self.row_of.get(f).copied())
            .filter(|&r| r != NO_ROW)
            .map(|r| r as usize)
            .collect();
        let model = self
            .model
            .as_mut()
            .expect("the master holds its model between solves");
        let factors: Vec<(Row, f64)> = rows.iter().map(|&r| (self.rows[r], -1.0)).collect();
        for &r in &rows {
            self.seen.set(r);
        }
        model.add_col(1.0, 0.0..=1.0, factors);
        self.columns.push(rows);
    }

    /// Solves the LP from the last basis within `time_limit` seconds and prices every face;
    /// `None` when there is nothing to cover or it does not solve to optimality (out of
    /// time). `x` is per pose in the order they joined.
    pub fn solve(&mut self, time_limit: f64) -> Option<FacePrices> {
        let level = self.requirement_level() as f64;
        if level == 0.0 {
            return None;
        }
        let mut model = self
            .model
            .take()
            .expect("the master holds its model between solves");
        model.change_column_bounds(self.requirement, level..=level);
        // The limit is on this solve: HiGHS's clock holds the earlier solves too (which on
        // the rabbit ran the master out of its 10 s after some twenty warm solves of half a
        // second each, ending column generation early at a point that depended on the
        // machine's speed). The wall time measured here is at least HiGHS's own.
        model.set_option("time_limit", self.spent + time_limit.max(0.1));
        let started = std::time::Instant::now();
        let solved: Result<SolvedModel, _> = model.try_solve();
        self.spent += started.elapsed().as_secs_f64();
        let solved = match solved {
            Ok(s) => s,
            Err(_) => {
                // The model is gone with the failed run: start over from the poses (rare).
                self.rebuild();
                return None;
            }
        };
        let optimal = solved.status() == HighsModelStatus::Optimal;
        let prices = optimal.then(|| self.prices_from(&solved));
        self.model = Some(Model::from(solved));
        prices
    }

    /// A fresh model with the same faces and poses (after HiGHS failed on the last one).
    fn rebuild(&mut self) {
        let face_count = self.row_of.len();
        let faces = BitSet::from_indices(face_count, self.faces.iter().copied());
        let columns = std::mem::take(&mut self.columns);
        *self = RestrictedMaster::new(face_count, &faces, self.required);
        for rows in columns {
            let column = BitSet::from_indices(face_count, rows.iter().map(|&r| self.faces[r]));
            self.add_pose(&column);
        }
    }

    /// The requirement the LP is given: capped at the faces the poses see.
    fn requirement_level(&self) -> usize {
        self.required.min(self.seen.count())
    }

    fn prices_from(&self, solved: &SolvedModel) -> FacePrices {
        let solution = solved.get_solution();
        let duals = solution.dual_rows();
        let faces = self.faces.len();
        // The `y_f` come first, one per face row, then the requirement and the poses' `x_j`.
        let x: Vec<f64> = solution.columns()[faces + 1..].to_vec();
        // The classes of faces that the poses see alike, and each class's mean price.
        let mut seen_by: Vec<BitSet> = vec![BitSet::new(self.columns.len()); faces];
        for (j, rows) in self.columns.iter().enumerate() {
            for &r in rows {
                seen_by[r].set(j);
            }
        }
        let (classes, sizes, class_of) = reduce::merge_identical_indexed(seen_by);
        let mut sum = vec![0.0; classes.len()];
        for r in 0..faces {
            sum[class_of[r]] += (-duals[r]).max(0.0);
        }
        let mut price = vec![0.0; self.row_of.len()];
        for r in 0..faces {
            if self.seen.get(r) {
                price[self.faces[r]] = sum[class_of[r]] / sizes[class_of[r]] as f64;
            }
        }
        FacePrices {
            lp_value: solved.objective_value(),
            price,
            x,
            required: self.requirement_level(),
        }
    }
}

/// `row_of` of a face the LP does not model.
const NO_ROW: u32 = u32::MAX;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::face_prices::face_prices;
    use crate::visibility::VisibilityMatrix;
    use rand::{Rng, SeedableRng};

    /// Random poses over `faces` faces, each seeing a random share of them.
    fn random_columns(rng: &mut impl Rng, faces: usize, poses: usize) -> Vec<BitSet> {
        (0..poses)
            .map(|_| {
                let d = rng.random_range(0.05..0.3);
                BitSet::from_indices(
                    faces,
                    (0..faces).filter(|_| rng.random_bool(d)).collect::<Vec<_>>(),
                )
            })
            .collect()
    }

    /// The checks of an optimal dual on `grown`, the master's prices over the poses `cols`:
    /// no pose below its bound 1 has a negative reduced cost, the poses strictly inside
    /// (0, 1) price at exactly 1, faces not modelled are free, faces seen alike share one
    /// price.
    fn assert_optimal_dual(grown: &FacePrices, cols: &[BitSet], wanted: &BitSet, what: &str) {
        let faces = wanted.len();
        assert_eq!(grown.x.len(), cols.len());
        for (j, c) in cols.iter().enumerate() {
            // Negative only for a pose held at its bound `x_j ≤ 1`.
            let d = grown.reduced_cost(c);
            if grown.x[j] < 1.0 - 1e-6 {
                assert!(d > -1e-7, "{what}: pose {j} reduced cost {d}");
            }
            if grown.x[j] > 1e-6 && grown.x[j] < 1.0 - 1e-6 {
                assert!(d.abs() < 1e-6, "{what}: basic pose {j}: {d}");
            }
        }
        for f in 0..faces {
            if !wanted.get(f) {
                assert_eq!(grown.price[f], 0.0, "{what}: face {f} is not modelled");
            }
        }
        for a in 0..faces {
            for b in a + 1..faces {
                let alike = cols.iter().all(|c| c.get(a) == c.get(b));
                if alike && wanted.get(a) && wanted.get(b) {
                    assert!(
                        (grown.price[a] - grown.price[b]).abs() < 1e-12,
                        "{what}: {a}, {b}"
                    );
                }
            }
        }
    }

    /// Grown a few poses at a time, the master's LP optimum is the fresh LP's over the same
    /// poses ([`face_prices`] over a sample of the faces), its prices are an optimal dual,
    /// and faces no joined pose sees are free.
    #[test]
    fn the_grown_master_solves_as_a_fresh_lp_would() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for trial in 0..15 {
            let faces = rng.random_range(30..120);
            let poses = rng.random_range(8..40);
            let cols = random_columns(&mut rng, faces, poses);
            // Model a subset of the faces, as a sample would.
            let wanted = BitSet::from_fn(faces, |f| f % 7 != 3);
            let all = VisibilityMatrix::from_columns(faces, cols.clone());
            let mut coverable = all.union_all();
            coverable.intersect_with(&wanted);
            // At first the poses see fewer faces: the requirement is capped.
            let required = (coverable.count() * 4) / 5;
            let mut master = RestrictedMaster::new(faces, &wanted, required);
            let mut joined = 0;
            while joined < poses {
                let batch = rng.random_range(1..=6).min(poses - joined);
                for c in &cols[joined..joined + batch] {
                    master.add_pose(c);
                }
                joined += batch;
                let what = format!("trial {trial}, {joined} poses");
                let sub = VisibilityMatrix::from_columns(faces, cols[..joined].to_vec());
                let fresh = face_prices(&sub, &wanted, required, 30.0);
                let (Some(fresh), Some(grown)) = (fresh, master.solve(30.0)) else {
                    panic!("{what}: the LP did not solve");
                };
                assert!(
                    (fresh.lp_value - grown.lp_value).abs() < 1e-7,
                    "{what}: {} vs fresh {}",
                    grown.lp_value,
                    fresh.lp_value
                );
                assert_eq!(grown.required, fresh.required);
                assert_optimal_dual(&grown, &cols[..joined], &wanted, &what);
                let seen = sub.union_all();
                for f in (0..faces).filter(|&f| !seen.get(f)) {
                    assert_eq!(grown.price[f], 0.0, "{what}: face {f} is seen by no pose");
                }
            }
        }
    }

    /// The time limit holds for each solve, not for the model's life: HiGHS's clock counts
    /// all the solves of a model, so a master re-solved often used to run out after a few
    /// seconds in all and then fail every solve.
    #[test]
    fn the_time_limit_is_per_solve() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (faces, poses) = (1500, 150);
        let cols = random_columns(&mut rng, faces, poses);
        let all = BitSet::from_fn(faces, |_| true);
        let mut master = RestrictedMaster::new(faces, &all, faces / 2);
        for c in &cols {
            master.add_pose(c);
        }
        let limit = 0.25;
        let started = std::time::Instant::now();
        let mut solves = 0;
        // Until the solves together took several limits; the requirement moves every time,
        // so each re-solve has pivots to make.
        while started.elapsed().as_secs_f64() < 4.0 * limit && solves < 20_000 {
            master.set_required(if solves % 2 == 0 { faces / 3 } else { faces / 2 });
            assert!(
                master.solve(limit).is_some(),
                "solve {solves} failed after {:.2} s of solves",
                started.elapsed().as_secs_f64()
            );
            solves += 1;
        }
    }
}
