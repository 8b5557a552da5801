//! Settings, limits and speed presets of the trajectory generator, and their validation.

use crate::error::{Error, Result};
use crate::robot::Robot;

/// Speed factor k of the paper's "slow" trajectories (Sec. 6.1.1, eq. 14).
pub const SPEED_SLOW: f64 = 0.1;
/// Speed factor k of the paper's "medium" trajectories (Sec. 6.1.1, eq. 14).
pub const SPEED_MEDIUM: f64 = 0.5;
/// Speed factor k of the paper's "fast" trajectories (Sec. 6.1.1, eq. 14).
pub const SPEED_FAST: f64 = 1.0;

/// Default time between samples [s] (ours: 100 Hz, a common set-point rate of laboratory arm
/// controllers; the paper gives none).
pub const DEFAULT_CONTROL_PERIOD: f64 = 0.01;
/// Default distance by which the trajectory may pass beside an intermediate path point [rad]
/// (ours: one step of the planner's 0.1 rad grid, so every path point is passed within its
/// neighbouring grid points; the paper gives none. Half a step blends too little where joints
/// keep their direction through a corner: durations then exceed TOPP-RA's by up to ~45%.)
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// How a path is timed and sampled. Plain data with documented defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySettings {
    /// Time between samples of `Trajectory::sample` [s].
    pub control_period: f64,
    /// Largest per-joint distance between an intermediate path point and the trajectory
    /// [rad or m]; 0 stops at every point and passes through it exactly.
    pub tolerance: f64,
}

impl Default for TrajectorySettings {
    fn default() -> Self {
        TrajectorySettings { control_period: DEFAULT_CONTROL_PERIOD, tolerance: DEFAULT_TOLERANCE }
    }
}

impl TrajectorySettings {
    /// Checks that the period is positive and the tolerance non-negative, both finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.control_period.is_finite() && self.control_period > 0.0) {
            return Err(Error::input(
                "control_period",
                self.control_period,
                "must be positive and finite [s]",
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::input("tolerance", self.tolerance, "must be non-negative and finite [rad]"));
        }
        Ok(())
    }
}

/// Per-joint kinematic limits the trajectory respects at speed factor k = 1.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicLimits {
    /// Largest speed per joint [rad/s] or [m/s].
    pub max_velocity: Vec<f64>,
    /// Largest acceleration per joint [rad/s^2] or [m/s^2].
    pub max_acceleration: Vec<f64>,
    /// Largest jerk per joint [rad/s^3] or [m/s^3].
    pub max_jerk: Vec<f64>,
}

impl KinematicLimits {
    /// The velocity, acceleration and jerk limits of a robot's joints.
    pub fn of(robot: &Robot) -> KinematicLimits {
        let column =
            |f: fn(&crate::robot::JointLimits) -> f64| robot.joints.iter().map(|j| f(&j.limits)).collect();
        KinematicLimits {
            max_velocity: column(|l| l.max_velocity),
            max_acceleration: column(|l| l.max_acceleration),
            max_jerk: column(|l| l.max_jerk),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.max_velocity.len()
    }

    /// Checks `dof` entries per limit, each positive and finite.
    pub fn validate(&self, dof: usize) -> Result<()> {
        for (name, values) in [
            ("max_velocity", &self.max_velocity),
            ("max_acceleration", &self.max_acceleration),
            ("max_jerk", &self.max_jerk),
        ] {
            if values.len() != dof {
                return Err(Error::input(
                    name,
                    format!("{} values", values.len()),
                    format!("expected {dof}, one per joint"),
                ));
            }
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                return Err(Error::input(format!("{name}[{i}]"), v, "limits must be positive and finite"));
            }
        }
        Ok(())
    }
}

/// Checks that a speed factor lies in (0, 1] (eq. 14: k = 1 reaches the limits).
pub fn check_speed(speed: f64) -> Result<()> {
    if !(speed.is_finite() && speed > 0.0 && speed <= 1.0) {
        return Err(Error::input("speed", speed, "the speed factor k must lie in (0, 1] (eq. 14)"));
    }
    Ok(())
}
