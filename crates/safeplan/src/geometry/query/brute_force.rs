//! The references of the distance queries: every finest ball of the robot against every
//! primitive of every obstacle, measured exactly, and every finest ball of every person's
//! regions (`robot_distance_brute_force`), or of every checked link pair
//! (`self_distance_brute_force`). The fast queries must equal them.

use super::descend::View;
use super::distance::{finish, Distance};
use super::scratch::{posed_link, DistanceScratch};
use super::search::Search;
use crate::geometry::build::ball::Ball;
use crate::geometry::build::distance_ball_ball::ball_distance;
use crate::geometry::build::distance_ball_shape::ball_shape_distance;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::layout::environment::{Environment, Excluded, ObjectRef};
use crate::geometry::layout::robot_geometry::RobotGeometry;
use crate::math::Pose;

/// Calls `f` for every object that counts as an obstacle to a leaf of primitive `primitive`
/// (None: of no known primitive) of link `link`, with whether its primitives are measured
/// exactly: every obstacle that does not let that leaf touch it (exactly), and every region
/// of every person that `excluded` does not leave out (by its finest balls).
#[inline]
fn for_each_object(
    env: &Environment,
    excluded: &Excluded,
    link: usize,
    primitive: Option<usize>,
    mut f: impl FnMut(ObjectRef, &SphereTree, bool),
) {
    for (i, o) in env.obstacles.iter().enumerate() {
        if o.measures(link, primitive) {
            f(ObjectRef::Obstacle(i), &o.tree, true);
        }
    }
    for (h, person) in env.humans.iter().enumerate() {
        for (r, region) in person.regions.iter().enumerate() {
            if excluded.is_empty() || !excluded.contains(h, &region.name) {
                f(ObjectRef::Human { human: h, region: r }, &region.tree, false);
            }
        }
    }
}

/// Surface distances [m] from the ball (`center`, `radius`) to the parts of `tree` with their
/// levels, to `f`: its primitives measured exactly (at its finest level) when `exact` and it
/// has any, else its finest balls.
#[inline]
fn for_each_part(tree: &SphereTree, exact: bool, ball: &Ball, mut f: impl FnMut(f64, u32)) {
    if exact && !tree.primitives().is_empty() {
        let level = tree.depth().saturating_sub(1) as u32;
        for (shape, _) in tree.primitives() {
            f(ball_shape_distance(ball.center, ball.radius, shape), level);
        }
        return;
    }
    for other in tree.leaves() {
        f(ball_distance(ball.center, ball.radius, other.center, other.radius), other.level);
    }
}

/// Makes the pair of `link` and `object`, `d` [m] apart at `level`, the closest when it is
/// closer than the closest so far (the first of equals stays).
#[inline]
fn keep_closer(
    search: &mut Search,
    closest: &mut Distance,
    d: f64,
    level: u32,
    link: usize,
    object: ObjectRef,
) {
    if d < search.best {
        search.best = d;
        search.best_level = level as usize;
        closest.link = link;
        closest.object = object;
    }
}

/// The same query by brute force: every finest ball of the robot against every primitive of
/// every obstacle (exactly; an obstacle's `allowed_links` and the leaves of its `allowed_parts`
/// left out) and every finest ball of
/// every person's regions. The reference that `robot_distance` must equal; `level` is the closest
/// pair's.
pub fn robot_distance_brute_force(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    excluded: &Excluded,
    scratch: &mut DistanceScratch,
) -> Distance {
    scratch.begin(geometry);
    let mut search = Search::new();
    let mut closest = Distance::NOTHING;
    for (l, tree) in geometry.links.iter().enumerate() {
        let Some(tree) = tree else { continue };
        let mut view = posed_link(
            geometry,
            tree,
            l,
            &link_poses[l],
            &mut scratch.posed,
            &mut scratch.stamp,
            scratch.epoch,
        );
        let primitive = leaf_primitives(tree);
        for (i, leaf) in tree.nodes().iter().enumerate().filter(|(_, n)| n.is_leaf()) {
            let ball = Ball::new(view.center(i), leaf.radius);
            for_each_object(env, excluded, l, primitive[i], |object, t, exact| {
                for_each_part(t, exact, &ball, |d, level| {
                    keep_closer(&mut search, &mut closest, d, leaf.level.max(level), l, object);
                });
            });
        }
    }
    search.clear_level = search.best_level;
    finish(closest, &search)
}

/// The primitive each node of `tree` is a leaf of (`SphereTree::primitives`: the k-th run of
/// its leaves in depth-first order are primitive k's), by node index; None for inner nodes,
/// and for every node of a hierarchy whose leaves are no primitives' (explicit balls).
fn leaf_primitives(tree: &SphereTree) -> Vec<Option<usize>> {
    let nodes = tree.nodes();
    let mut out = vec![None; nodes.len()];
    let counts: Vec<usize> = tree.primitives().iter().map(|(_, n)| *n).collect();
    if counts.iter().sum::<usize>() != tree.leaves().count() {
        return out;
    }
    // The k-th primitive for the j-th leaf depth first: the first whose runs end past j.
    let (mut j, mut k, mut end) = (0, 0, counts.first().copied().unwrap_or(0));
    let mut stack = vec![0];
    while let Some(i) = stack.pop() {
        let node = &nodes[i];
        if !node.is_leaf() {
            stack.extend(node.children().rev());
            continue;
        }
        while j >= end {
            k += 1;
            end += counts[k];
        }
        out[i] = Some(k);
        j += 1;
    }
    out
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
                keep_closer(&mut search, &mut closest, d, a.level.max(b.level), i, ObjectRef::Link(j));
            }
        }
    }
    search.clear_level = search.best_level;
    finish(closest, &search)
}
