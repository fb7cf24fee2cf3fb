//! Why a candidate is unfeasible (design §5): one reason each.

use serde::Serialize;

/// Why a candidate cannot be used as it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// The unbounded fit reaches the direction tolerance but leaves the joint limits.
    JointLimit,
    /// Even the unbounded fit misses the direction tolerance.
    IkResidual,
    /// Every bounded fit within the tolerance collides.
    Collision,
    /// The fits within the tolerance are collision-free but do not see the sample point.
    TargetNotVisible,
}

impl Reason {
    pub const ALL: [Reason; 4] = [
        Reason::JointLimit,
        Reason::IkResidual,
        Reason::Collision,
        Reason::TargetNotVisible,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Reason::JointLimit => "joint_limit",
            Reason::IkResidual => "ik_residual",
            Reason::Collision => "collision",
            Reason::TargetNotVisible => "target_not_visible",
        }
    }
}
