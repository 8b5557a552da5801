//! A joint of the robot model: how it moves its child link, and its limits.

use crate::math::{Pose, Vec3};

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis; q in [rad].
    Revolute,
    /// Translation along the joint axis; q in [m].
    Prismatic,
}

/// Limits of one joint. Units are [rad] or [m] per second^k for revolute or prismatic joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position [rad] or [m].
    pub lower: f64,
    /// Highest position [rad] or [m].
    pub upper: f64,
    /// Largest speed [rad/s] or [m/s].
    pub max_velocity: f64,
    /// Largest acceleration [rad/s^2] or [m/s^2].
    pub max_acceleration: f64,
    /// Largest jerk [rad/s^3] or [m/s^3].
    pub max_jerk: f64,
}

impl JointLimits {
    /// The position [rad] or [m] a fraction `u` in [0, 1] of the way through the limits
    /// clipped to one turn, [-π, π]: where the seeded samples of the joint ranges draw, so that
    /// a joint free to turn many times is sampled over one turn (ours).
    pub fn within_one_turn(&self, u: f64) -> f64 {
        let (lo, hi) = (self.lower.max(-std::f64::consts::PI), self.upper.min(std::f64::consts::PI));
        lo + u * (hi - lo)
    }
}

/// One joint: `parent_link_from_child_link = pre * motion(q + offset) * post`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name (URDF name, or `joint{i}` for DH tables).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the parent link frame to the joint frame before the motion.
    pub pre: Pose,
    /// Unit axis of the motion, in the joint frame.
    pub axis: Vec3,
    /// Fixed transform from the moved joint frame to the child link frame.
    pub post: Pose,
    /// Added to q before the motion (DH joint offset) [rad] or [m].
    pub offset: f64,
    /// Position, velocity, acceleration and jerk limits.
    pub limits: JointLimits,
}
