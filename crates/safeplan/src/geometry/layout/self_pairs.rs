//! Which link pairs the self-distance query checks (`RobotGeometry::self_pairs`): as MoveIt's
//! setup assistant writes an SRDF, every pair with geometry except the adjacent ones, those
//! in contact at the home configuration ("default"), those in contact in nearly every seeded
//! sample of the joint ranges ("always"), and those the model allows (an SRDF's
//! `<disable_collisions>`). Pairs never seen in contact are kept: skipping them would trade
//! safety for speed on the strength of a sample.

use crate::geometry::build::ball::Ball;
use crate::geometry::build::distance_ball_ball::ball_distance;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{Lcg, Pose};
use crate::robot::model::Robot;

/// Ours: seeded samples of the joint ranges that decide which pairs are always in contact.
pub const CONTACT_SAMPLES: usize = 200;
/// Ours, as MoveIt's setup assistant: a pair in contact in at least this fraction of the
/// samples is in contact by design ("always").
pub const ALWAYS_IN_CONTACT: f64 = 0.95;

/// The pairs `RobotGeometry::self_pairs` holds for `robot` (see the module doc).
pub(crate) fn checked_pairs(links: &[Option<SphereTree>], robot: &Robot) -> Vec<(usize, usize)> {
    let candidates: Vec<(usize, usize)> = pairs_apart_at(links, robot, &robot.home)
        .into_iter()
        .filter(|p| !robot.allowed_self_pairs.contains(p))
        .collect();
    let mut contacts = vec![0usize; candidates.len()];
    let mut frames = Frames::new(robot);
    let mut rng = Lcg(0x2545_F491_4F6C_DD1D);
    let mut q = robot.home.clone();
    for _ in 0..CONTACT_SAMPLES {
        for (v, j) in q.iter_mut().zip(&robot.joints) {
            *v = j.limits.within_one_turn(rng.unit());
        }
        forward_kinematics_into(robot, &q, &mut frames);
        let poses = &frames.links[1..];
        for (k, &(i, j)) in candidates.iter().enumerate() {
            if let (Some(ti), Some(tj)) = (&links[i], &links[j]) {
                contacts[k] += usize::from(!pair_apart(ti, &poses[i], tj, &poses[j]));
            }
        }
    }
    let always = (ALWAYS_IN_CONTACT * CONTACT_SAMPLES as f64).ceil() as usize;
    candidates.into_iter().zip(contacts).filter(|&(_, c)| c < always).map(|(p, _)| p).collect()
}

/// Non-adjacent pairs of `links` (one hierarchy per link of `robot`, `None` without geometry)
/// that are apart (distance > 0) at configuration `q`.
/// Quadratic in the link count: a pair whose root balls are apart is apart (every leaf is
/// inside its root), and only the others are compared leaf to leaf.
fn pairs_apart_at(links: &[Option<SphereTree>], robot: &Robot, q: &[f64]) -> Vec<(usize, usize)> {
    let mut frames = Frames::new(robot);
    forward_kinematics_into(robot, q, &mut frames);
    let poses = &frames.links[1..];
    let n = links.len();
    (0..n)
        .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
        .filter(|&(i, j)| match (&links[i], &links[j]) {
            (Some(ti), Some(tj)) => pair_apart(ti, &poses[i], tj, &poses[j]),
            _ => false,
        })
        .collect()
}

/// True when every leaf of `a` posed at `pa` is apart from every leaf of `b` posed at `pb`.
fn pair_apart(a: &SphereTree, pa: &Pose, b: &SphereTree, pb: &Pose) -> bool {
    let (ra, rb) = (a.root(), b.root());
    if ball_distance(pa.transform_point(ra.center), ra.radius, pb.transform_point(rb.center), rb.radius) > 0.0
    {
        return true;
    }
    let posed_b: Vec<Ball> = b.leaves().map(|l| Ball::new(pb.transform_point(l.center), l.radius)).collect();
    a.leaves().all(|l| {
        let c = pa.transform_point(l.center);
        posed_b.iter().all(|m| ball_distance(c, l.radius, m.center, m.radius) > 0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(center: [f64; 3], radius: f64) -> Option<SphereTree> {
        Some(SphereTree::from_spheres(vec![(center, radius)]).expect("a ball"))
    }

    #[test]
    fn a_pair_apart_at_home_but_in_contact_in_nearly_every_sample_is_allowed() {
        let robot = crate::robot::builtin::planar3().expect("built-in");
        let reach: f64 = crate::robot::builtin::PLANAR3_LENGTHS.iter().sum();
        // Link 3's tip ball is apart from a ball around the base only with the arm (nearly)
        // straight, as at home: in contact in almost every sample.
        let tip = ball([0.0, 0.0, 0.0], 0.01);
        let base = |r: f64| ball([-crate::robot::builtin::PLANAR3_LENGTHS[0], 0.0, 0.0], r);
        let always = vec![base(reach - 0.02), None, tip.clone()];
        assert_eq!(pairs_apart_at(&always, &robot, &robot.home), vec![(0, 2)]);
        assert!(checked_pairs(&always, &robot).is_empty());
        // A small base ball is touched in some samples only: the pair stays checked.
        let sometimes = vec![base(0.3), None, tip];
        assert_eq!(checked_pairs(&sometimes, &robot), vec![(0, 2)]);
    }
}
