//! Kinematic chains (design §5, eqs. 1–3): joints with URDF semantics, robots as trees of
//! links, URDF import, the chain from the root to the tip link with forward kinematics, and
//! the least-squares inspection IK.

mod chain;
mod inspection_ik;
mod joint;
mod lm;
mod robot;
mod urdf;

pub use chain::Chain;
pub use inspection_ik::{fit_view, ik_seeds, ViewFit, ViewTarget};
pub use joint::{default_acceleration, Joint, JointType, Link, LinkShape};
pub use lm::{levenberg_marquardt, LmOptions};
pub use robot::{Robot, RobotError, RobotProblem};
