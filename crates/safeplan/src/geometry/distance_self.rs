//! Self-distance: the minimum distance between non-adjacent links of the robot (a separate
//! query with its own switch in the planner).

use super::ball::Ball;
use super::descend::{descend, Search, View};
use super::distance_ball_ball::ball_distance;
use super::distance_robot_environment::{finish, posed_link, Distance, DistanceScratch};
use super::environment::ObjectRef;
use super::robot_geometry::RobotGeometry;
use super::sphere_tree::SphereTree;
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::Pose;
use crate::robot::Robot;

/// Minimum distance between the link pairs of `geometry.self_pairs`, posed at `link_poses`
/// (`&frames.links[1..]`). `link` is the lower link of the pair, `object` is
/// `ObjectRef::Link(other)`.
pub fn self_distance(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    scratch: &mut DistanceScratch,
) -> Distance {
    scratch.begin(geometry);
    let DistanceScratch { posed, stamp, epoch, pairs, buffers, .. } = scratch;
    let epoch = *epoch;
    for &(i, j) in &geometry.self_pairs {
        let (Some(ti), Some(tj)) = (&geometry.links[i], &geometry.links[j]) else { continue };
        let ci = posed_link(geometry, ti, i, &link_poses[i], posed, stamp, epoch).center(0);
        let cj = posed_link(geometry, tj, j, &link_poses[j], posed, stamp, epoch).center(0);
        let bound = ball_distance(ci, ti.root().radius, cj, tj.root().radius);
        pairs.push((bound, i, j));
    }
    pairs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut search = Search::new();
    let mut closest = Distance::NOTHING;
    for &(bound, i, j) in pairs.iter() {
        if bound >= search.best {
            break;
        }
        let (Some(ti), Some(tj)) = (&geometry.links[i], &geometry.links[j]) else { continue };
        // Link i < j: their node ranges are disjoint, with i's below j's.
        let split = geometry.offset(j);
        let (posed_lo, posed_hi) = posed.split_at_mut(split);
        let (stamp_lo, stamp_hi) = stamp.split_at_mut(split);
        let mut a = posed_link(geometry, ti, i, &link_poses[i], posed_lo, stamp_lo, epoch);
        let end = tj.nodes().len();
        let mut b = super::descend::Posed {
            nodes: tj.nodes(),
            pose: &link_poses[j],
            posed: &mut posed_hi[..end],
            stamp: &mut stamp_hi[..end],
            epoch,
        };
        if descend(&mut a, &mut b, bound, &mut search, buffers) {
            closest.link = i;
            closest.object = ObjectRef::Link(j);
        }
        if search.collided() {
            break;
        }
    }
    finish(closest, &search)
}

/// `self_distance` by brute force over the finest balls of each pair.
pub fn self_distance_brute_force(geometry: &RobotGeometry, link_poses: &[Pose]) -> Distance {
    let mut search = Search::new();
    let mut closest = Distance::NOTHING;
    for &(i, j) in &geometry.self_pairs {
        let (Some(ti), Some(tj)) = (&geometry.links[i], &geometry.links[j]) else { continue };
        for a in ti.leaves() {
            let ba = Ball::new(link_poses[i].transform_point(a.center), a.radius);
            for b in tj.leaves() {
                let d =
                    ball_distance(ba.center, ba.radius, link_poses[j].transform_point(b.center), b.radius);
                if d < search.best {
                    search.best = d;
                    search.best_level = a.level.max(b.level) as usize;
                    closest.link = i;
                    closest.object = ObjectRef::Link(j);
                }
            }
        }
    }
    search.clear_level = search.best_level;
    finish(closest, &search)
}

/// Non-adjacent link pairs with geometry that are apart (distance > 0) at configuration `q`.
/// Quadratic in the link count: a pair whose root balls are apart is apart (every leaf is
/// inside its root), and only the others are compared leaf to leaf.
pub(crate) fn pairs_apart_at(geometry: &RobotGeometry, robot: &Robot, q: &[f64]) -> Vec<(usize, usize)> {
    let mut frames = Frames::new(robot);
    forward_kinematics_into(robot, q, &mut frames);
    let poses = &frames.links[1..];
    let n = geometry.links.len();
    (0..n)
        .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
        .filter(|&(i, j)| match (&geometry.links[i], &geometry.links[j]) {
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
