//! The arm's reach: a ball around the first joint that holds the tool at every configuration,
//! so a position goal outside it is `unreachable` before any IK or search.

use crate::math::{distance, norm, Vec3};
use crate::robot::{JointKind, Robot};

/// A ball that contains the tool frame's origin at every configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// Its centre: the first joint's frame origin, which no joint moves [m].
    pub center: Vec3,
    /// Its radius [m].
    pub radius: f64,
}

impl Reach {
    /// The reach of `robot`: from the first joint's frame, the sum of every fixed translation
    /// further out (each joint's post, the next joints' pre, the tool offset) and every
    /// prismatic joint's largest travel. A revolute joint turns about an axis through its own
    /// frame origin, so by the triangle inequality no motion takes the tool farther. O(dof),
    /// cheap enough to compute per call.
    pub fn of(robot: &Robot) -> Reach {
        let Some(first) = robot.joints.first() else {
            return Reach { center: robot.tool.translation, radius: 0.0 };
        };
        let mut radius = norm(robot.tool.translation);
        for (k, j) in robot.joints.iter().enumerate() {
            if k > 0 {
                radius += norm(j.pre.translation);
            }
            radius += norm(j.post.translation);
            if j.kind == JointKind::Prismatic {
                radius += (j.limits.lower + j.offset).abs().max((j.limits.upper + j.offset).abs());
            }
        }
        Reach { center: first.pre.translation, radius }
    }

    /// Whether a tool position within `tolerance` of `goal` may lie in the ball.
    pub fn may_reach(&self, goal: Vec3, tolerance: f64) -> bool {
        distance(goal, self.center) <= self.radius + tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{forward_kinematics_into, Frames};

    #[test]
    fn every_sampled_tool_position_lies_within_the_reach_of_each_builtin() {
        for name in ["planar3", "puma560", "crs_a465"] {
            let robot = crate::robot::builtin::by_name(name).expect("built-in");
            let reach = Reach::of(&robot);
            let mut frames = Frames::new(&robot);
            let mut rng = crate::math::Lcg(7);
            let mut q = robot.home.clone();
            let mut farthest: f64 = 0.0;
            for _ in 0..2000 {
                for (v, j) in q.iter_mut().zip(&robot.joints) {
                    let u = rng.unit();
                    *v = j.limits.lower + u * (j.limits.upper - j.limits.lower);
                }
                forward_kinematics_into(&robot, &q, &mut frames);
                farthest = farthest.max(distance(frames.tool.translation, reach.center));
            }
            assert!(farthest <= reach.radius + 1e-12, "{name}: {farthest} > {}", reach.radius);
            // Not vacuous: the bound is within a few centimetres of what the samples reach.
            assert!(reach.radius < farthest + 0.25, "{name}: {} vs {farthest}", reach.radius);
        }
    }

    #[test]
    fn a_goal_beyond_the_radius_plus_tolerance_is_not_reachable() {
        let robot = crate::robot::builtin::puma560().expect("built-in");
        let reach = Reach::of(&robot);
        let far = [reach.center[0] + reach.radius + 0.06, reach.center[1], reach.center[2]];
        assert!(!reach.may_reach(far, 0.05));
        assert!(reach.may_reach(far, 0.07));
    }
}
