//! viewplan plans visual quality inspection: given a part's mesh, a 3D sensor and the robot or
//! positioning stage that moves the part (or the sensor), it finds a few reachable,
//! collision-free robot configurations from which the sensor measures the whole surface, and
//! the order to visit them.
//!
//! The modules follow the pipeline of DESIGN.md §1:
//!
//! | stage | module |
//! |---|---|
//! | mesh input, surface elements, inspectable set | [`surface`] (built-in parts: [`parts`]) |
//! | structured-light sensor | [`sensor`] |
//! | visibility predicate and matrix (eqs. 6–7) | [`visibility`] |
//!
//! Conventions (DESIGN.md §2): SI units, `H_A_B` is frame B in frame A, camera `z` is the
//! viewing direction, `y` the up vector, `x = y × z`. See [`geometry`].

pub mod bayesopt;
pub mod bench;
pub mod candidates;
pub mod cell;
pub mod collision;
pub mod cover;
pub mod feasibility;
pub mod geometry;
pub mod io;
pub mod kinematics;
pub mod parts;
pub mod plan;
pub mod refine;
pub mod report;
pub mod sensor;
pub mod surface;
pub mod tour;
pub mod visibility;
