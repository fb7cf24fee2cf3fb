//! Moves between the plan's poses (design §8b): every move of the tour checked for
//! collisions at a resolution bounded by the joints' lever arms, blocked moves planned
//! around with RRT-Connect, and each move timed by synchronised trapezoidal profiles.
//!
//! - [`travel_bound`]: how far a body point can travel when the joints move (the lever arms).
//! - [`move_check`]: sampled collision checks of straight joint-space segments.
//! - [`rrt_connect`]: paths around obstacles, shortcut.
//! - [`trapezoid`]: the timing of one segment.
//! - [`moves`]: one move — straight, planned or blocked.
//! - [`executable_tour`]: the tour re-optimised with the checked moves' real durations.

pub mod executable_tour;
pub mod move_check;
pub mod moves;
pub mod rrt_connect;
pub mod trapezoid;
pub mod travel_bound;

pub use executable_tour::{plan_executable_tour, ExecutionOptions, TourMoves, BLOCKED_COST};
pub use move_check::{MoveChecker, SegmentCollision};
pub use moves::{Move, MoveKind};
pub use rrt_connect::RrtOptions;
pub use trapezoid::Trapezoid;
pub use travel_bound::TravelBound;
