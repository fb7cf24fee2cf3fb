//! Feasibility (design §5): which candidates the robot can reach, the split into the feasible
//! set `Φ` and the unfeasible set `Υ` with one [`Reason`] each, and the visibility columns the
//! later stages start from.

pub mod checker;
pub mod reason;
pub mod set;

pub use checker::{CandidateCheck, FeasibilityChecker, FeasibilityOptions};
pub use reason::Reason;
pub use set::FeasibleSet;
