//! Candidate inspection poses, IPCs (design §4): exactly `N` evenly spread surface samples
//! ([`poisson_disk`]) and a viewpoint at the standoff for each, with its objectpoint
//! ([`viewpoint`], eqs. 4–5).

pub mod poisson_disk;
pub mod viewpoint;

pub use poisson_disk::{ideal_poisson_radius, poisson_disk_samples, random_surface_samples, SurfaceSample};
pub use viewpoint::{generate, Candidate, CandidateOptions};
