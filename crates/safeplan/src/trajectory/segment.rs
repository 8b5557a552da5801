//! One path segment: a rest-to-rest move of all joints from one path point to the next, every
//! joint stretched to the slowest joint's minimum time (time synchronisation).

use super::profile::{Ends, JointBounds, Profile, State};
use super::settings::KinematicLimits;

/// A synchronised rest-to-rest move by `delta`, starting at time 0 and position 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Displacement of each joint [rad] or [m].
    pub delta: Vec<f64>,
    /// One profile per joint, all ending by `duration`.
    pub profiles: Vec<Profile>,
    /// Minimum time of the move: the slowest joint's minimum time [s].
    pub duration: f64,
}

/// Share of the acceleration and jerk limits a softened end of a segment uses (ours: two
/// overlapping segments then fit the limits together, so neighbours can blend).
pub const SOFT_SHARE: f64 = 0.5;

/// Which ends of a segment are softened to `SOFT_SHARE` of the acceleration and jerk limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Softening {
    /// Soften the acceleration from rest.
    pub head: bool,
    /// Soften the deceleration to rest.
    pub tail: bool,
}

/// The limits of joint `i`.
pub fn bounds(limits: &KinematicLimits, i: usize) -> JointBounds {
    JointBounds {
        velocity: limits.max_velocity[i],
        acceleration: limits.max_acceleration[i],
        jerk: limits.max_jerk[i],
    }
}

/// Head and tail bounds from `bounds` and a softening.
fn ends(bounds: JointBounds, soft: Softening) -> Ends {
    let end = |on: bool| if on { bounds.softened(SOFT_SHARE) } else { bounds };
    Ends { head: end(soft.head), tail: end(soft.tail) }
}

impl Segment {
    /// The minimum-time synchronised move by `delta`: the slowest joint moves as fast as its
    /// limits allow, the others are stretched to end with it.
    pub fn synchronized(delta: &[f64], limits: &KinematicLimits, soft: Softening) -> Segment {
        let times: Vec<f64> =
            delta.iter().enumerate().map(|(i, d)| ends(bounds(limits, i), soft).min_time(*d)).collect();
        let (slowest, duration) =
            times
                .iter()
                .copied()
                .enumerate()
                .fold((0, 0.0), |best, (i, t)| if t > best.1 { (i, t) } else { best });
        let profiles = delta
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let b = ends(bounds(limits, i), soft);
                if i == slowest {
                    Profile::fastest(*d, &b)
                } else {
                    Profile::stretched(*d, duration, &b)
                }
            })
            .collect();
        Segment { delta: delta.to_vec(), profiles, duration }
    }

    /// The minimum-time move by `delta` along the straight line in joint space: every joint
    /// moves in proportion (phase synchronisation), one scalar 7-phase profile from 0 to 1
    /// under the tightest of the per-joint limits divided by the joint's displacement.
    pub fn straight(delta: &[f64], limits: &KinematicLimits, soft: Softening) -> Segment {
        let tightest = |limit: &[f64]| {
            delta
                .iter()
                .zip(limit)
                .filter(|(d, _)| **d != 0.0)
                .map(|(d, l)| l / d.abs())
                .fold(f64::INFINITY, f64::min)
        };
        let unit = JointBounds {
            velocity: tightest(&limits.max_velocity),
            acceleration: tightest(&limits.max_acceleration),
            jerk: tightest(&limits.max_jerk),
        };
        if !unit.velocity.is_finite() {
            return Segment {
                delta: delta.to_vec(),
                profiles: vec![Profile::rest(); delta.len()],
                duration: 0.0,
            };
        }
        let s = Profile::fastest(1.0, &ends(unit, soft));
        let profiles = delta.iter().map(|d| s.scaled(*d)).collect();
        Segment { delta: delta.to_vec(), profiles, duration: s.duration }
    }

    /// State and jerk of joint `i` at time `tau` [s] after the segment's start.
    #[inline]
    pub fn joint_at(&self, i: usize, tau: f64) -> (State, f64) {
        self.profiles[i].at(tau)
    }

    /// Phase boundaries of every joint after the start [s].
    pub fn boundaries(&self) -> impl Iterator<Item = f64> + '_ {
        self.profiles.iter().flat_map(|p| p.boundaries())
    }
}
