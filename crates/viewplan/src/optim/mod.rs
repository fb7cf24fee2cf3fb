//! The optimiser of the refinement stage (design §6): Bayesian optimisation with a Gaussian
//! process, expected improvement and sequential domain reduction.
//!
//! Why our own and not a crate: egobox-ego reached the optimum well but spent ~3 s of
//! optimiser overhead per 60-iteration run (measured for the refinement issue), and with
//! dozens of unfeasible poses per part that would dominate the planner's time; `friedrich`
//! has no acquisition or domain reduction and fixed kernels.

pub mod acquisition;
pub mod domain_reduction;
pub mod gp;
pub mod maximize;
pub mod nelder_mead;

pub use acquisition::expected_improvement;
pub use domain_reduction::{DomainReduction, DomainReductionParams};
pub use gp::Gp;
pub use maximize::{maximize, random_search, BoOptions, BoResult};
pub use nelder_mead::nelder_mead;
