//! Minimum distance between the posed robot and its environment (obstacles and the parts of
//! each person that are obstacles in the current segment), by branch and bound over the sphere
//! hierarchies (Sec. 2.1.3); the reference by brute force is `brute_force.rs`.

use super::compare_lattice::{compare_lattice, compare_line};
use super::compare_solid::{descend_to_solid, rows_to_solid};
use super::descend::{descend, Fixed};
use super::descend_blocks::{descend_to_blocks, NodeTask, Rows};
use super::distance::{finish, Distance};
use super::root_stage::{LinkRoot, ObjectRoots};
use super::scratch::{posed_link, DistanceScratch};
use super::search::Search;
use crate::geometry::build::shape::Shape;
use crate::geometry::build::sphere_tree::Node;
use crate::geometry::layout::environment::{Environment, Excluded, ObjectRef};
use crate::geometry::layout::leaf_block::LeafBlocks;
use crate::geometry::layout::leaf_lattice::{LeafLattice, LeafLine};
use crate::geometry::layout::link_capsule::LinkCapsule;
use crate::geometry::layout::robot_geometry::RobotGeometry;
use crate::geometry::layout::solid::Solid;
use crate::geometry::layout::tree_layout::TreeLayout;
use crate::math::{Pose, Vec3};

/// Minimum distance between the robot posed at `link_poses` (`base_from_link` for links
/// 1..=dof, i.e. `&frames.links[1..]`) and `env` less `excluded`, by branch and bound.
///
/// ```
/// use safeplan::geometry::*;
/// use safeplan::kinematics::forward_kinematics;
/// let robot = safeplan::robot::builtin::puma560().unwrap();
/// let settings = TreeSettings::default();
/// let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
/// let ball = Shape::Sphere { center: [2.0, 0.0, 0.0], radius: 0.1 };
/// let env = Environment::new(vec![Obstacle::from_shapes("ball", &[ball], &settings).unwrap()], vec![]).unwrap();
/// let frames = forward_kinematics(&robot, &robot.home).unwrap();
/// let mut scratch = DistanceScratch::new(&geometry);
/// let d = robot_distance(&geometry, &frames.links[1..], &env, &Excluded::none(), &mut scratch);
/// assert!(d.distance > 1.0 && !d.collision);
/// ```
#[inline]
pub fn robot_distance(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    excluded: &Excluded,
    scratch: &mut DistanceScratch,
) -> Distance {
    robot_distance_below(geometry, link_poses, env, excluded, f64::INFINITY, scratch)
}

/// `robot_distance` when only a distance below `cap` [m] matters: the same answer where the
/// distance is below `cap`, and `Distance::NOTHING` (infinite, no object) where it is not, so
/// the distance is then at least `cap`. Pairs whose bounds are not below `cap` are pruned
/// from the start: a certified edge check asks for no more clearance than its motion bound.
pub fn robot_distance_below(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    excluded: &Excluded,
    cap: f64,
    scratch: &mut DistanceScratch,
) -> Distance {
    let mut objects = std::mem::take(&mut scratch.objects);
    objects.collect(env, excluded);
    let d = robot_distance_among_below(geometry, link_poses, env, &objects, cap, scratch);
    scratch.objects = objects;
    d
}

/// `robot_distance` against `objects`, the obstacles of `env` gathered beforehand (once for
/// a batch of configurations in one environment).
pub(crate) fn robot_distance_among(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    objects: &ObjectRoots,
    scratch: &mut DistanceScratch,
) -> Distance {
    robot_distance_among_below(geometry, link_poses, env, objects, f64::INFINITY, scratch)
}

/// `robot_distance_below` against `objects` gathered beforehand.
pub(crate) fn robot_distance_among_below(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    objects: &ObjectRoots,
    cap: f64,
    scratch: &mut DistanceScratch,
) -> Distance {
    scratch.begin(geometry);
    collect_roots(geometry, link_poses, objects, scratch);
    let DistanceScratch { posed, stamp, leaf_posed, leaf_stamp, epoch, roots, buffers, .. } = scratch;
    let mut search = Search::below(cap);
    let mut closest = Distance::NOTHING;
    // Group pairs nearest first: `best` is tight early and most pairs are pruned unexamined.
    while roots.next(search.best) {
        roots.expand(objects, search.best);
        while let Some(pair) = roots.next_candidate(search.best) {
            let (link, object) = (pair.link, pair.object);
            // A link has a layout exactly when it has a hierarchy (`RobotGeometry::from_trees`).
            let (Some(layout), Some((other, other_layout))) =
                (geometry.layouts[link].as_ref(), env.laid_out(object))
            else {
                continue;
            };
            let pose = &link_poses[link];
            let capsule = &roots.links[pair.slot].capsule;
            let (lines, lattices) = (&geometry.lines[link], other_layout.lattices.as_slice());
            let blocks = &layout.blocks;
            let block = blocks.spans[0].is_block();
            let solids = other_layout.solids.as_slice();
            let improved = if !solids.is_empty() {
                let root = &roots.links[pair.slot];
                let bound = |solid: &Solid| {
                    let own = root.box_distance(solid.lo, solid.hi);
                    if solids.len() == 1 && pair.lower_bound > own {
                        pair.lower_bound
                    } else {
                        own
                    }
                };
                if block || !lines.is_empty() {
                    let rows =
                        posed_rows(geometry, blocks, link, pose, leaf_posed, &mut leaf_stamp[link], *epoch);
                    link_to_solids(solids, bound, rows.deepest, &mut search, |solid, search| {
                        rows_to_solid(&rows, solid, search)
                    })
                } else if let Some(tree) = geometry.links[link].as_ref() {
                    let mut a = posed_link(geometry, tree, link, pose, posed, stamp, *epoch);
                    let stack = &mut buffers.solid;
                    link_to_solids(solids, bound, 0, &mut search, |solid, search| {
                        descend_to_solid(&mut a, solid, f64::NEG_INFINITY, search, stack)
                    })
                } else {
                    false
                }
            } else if !lattices.is_empty() && !lines.is_empty() {
                lines_to_lattices(lines, pose, capsule, lattices, pair.lower_bound, &mut search)
            } else if !lattices.is_empty() && block {
                let rows =
                    posed_rows(geometry, blocks, link, pose, leaf_posed, &mut leaf_stamp[link], *epoch);
                rows_to_lattices(&rows, capsule, lattices, pair.lower_bound, &mut search)
            } else if block {
                let rows =
                    posed_rows(geometry, blocks, link, pose, leaf_posed, &mut leaf_stamp[link], *epoch);
                let (nodes, object_blocks) = (other.nodes(), &other_layout.blocks);
                descend_to_blocks(
                    &rows,
                    capsule,
                    nodes,
                    object_blocks,
                    pair.lower_bound,
                    &mut search,
                    &mut buffers.nodes,
                )
            } else if let Some(tree) = geometry.links[link].as_ref() {
                let mut a = posed_link(geometry, tree, link, pose, posed, stamp, *epoch);
                let mut b = Fixed { nodes: other.nodes() };
                descend(&mut a, &mut b, pair.lower_bound, &mut search, &mut buffers.stack)
            } else {
                false
            };
            if improved {
                closest.link = link;
                closest.object = object;
            }
            if search.collided() {
                return finish(closest, &search);
            }
        }
    }
    if roots.any_deferred() {
        deferred_parts(geometry, link_poses, env, scratch, &mut search, &mut closest);
    }
    finish(closest, &search)
}

/// The pairs the root stage deferred, of links allowed to touch an obstacle in part, nearest
/// first: each link's measured parts against the obstacle (`runs_to_obstacle`).
#[cold]
#[inline(never)] // out of the hot loop, which then compiles as it does without it
fn deferred_parts(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    scratch: &mut DistanceScratch,
    search: &mut Search,
    closest: &mut Distance,
) {
    let DistanceScratch { leaf_posed, leaf_stamp, epoch, roots, buffers, .. } = scratch;
    while let Some(pair) = roots.next_deferred(search.best) {
        let (link, object) = (pair.link, pair.object);
        let (Some(tree), Some(layout), Some(allowed), Some((other, other_layout))) = (
            geometry.links[link].as_ref(),
            geometry.layouts[link].as_ref(),
            allowed_part(env, object, link),
            env.laid_out(object),
        ) else {
            continue;
        };
        let rows = posed_rows(
            geometry,
            &layout.blocks,
            link,
            &link_poses[link],
            leaf_posed,
            &mut leaf_stamp[link],
            *epoch,
        );
        let root = &roots.links[pair.slot];
        let object_tree = (other.nodes(), other_layout);
        let (primitives, stack) = (tree.primitives(), &mut buffers.nodes);
        if runs_to_obstacle(&rows, primitives, allowed, root, object_tree, pair.lower_bound, search, stack) {
            closest.link = link;
            closest.object = object;
        }
        if search.collided() {
            return;
        }
    }
}

/// The primitives of link `link` that `object` lets touch it, when it is an obstacle that lets
/// some but not all of the link's primitives touch it.
fn allowed_part(env: &Environment, object: ObjectRef, link: usize) -> Option<&[usize]> {
    match object {
        ObjectRef::Obstacle(o) => env.obstacles.get(o)?.allowed_part(link),
        _ => None,
    }
}

/// A link allowed in part to touch an obstacle (`allowed`, indices into the link's
/// `primitives`) against it: the posed `rows` of its other primitives' runs, each compared as a
/// whole link's rows are (exactly against the obstacle's solids, else down its tree to leaf
/// blocks). A link whose rows are not its primitives' runs (explicit balls) is compared whole.
/// Returns true when `search.best` was lowered.
#[allow(clippy::too_many_arguments)] // one pair's posed rows, its bounds and the object's tree
fn runs_to_obstacle(
    rows: &Rows,
    primitives: &[(Shape, usize)],
    allowed: &[usize],
    root: &LinkRoot,
    (nodes, layout): (&[Node], &TreeLayout),
    pair_bound: f64,
    search: &mut Search,
    stack: &mut Vec<NodeTask>,
) -> bool {
    let solids = layout.solids.as_slice();
    let bound = |solid: &Solid| {
        let own = root.box_distance(solid.lo, solid.hi);
        if solids.len() == 1 && pair_bound > own {
            pair_bound
        } else {
            own
        }
    };
    let mut compare = |part: &Rows, search: &mut Search| {
        if solids.is_empty() {
            descend_to_blocks(part, &root.capsule, nodes, &layout.blocks, pair_bound, search, stack)
        } else {
            link_to_solids(solids, bound, rows.deepest, search, |solid, search| {
                rows_to_solid(part, solid, search)
            })
        }
    };
    if primitives.iter().map(|(_, n)| n).sum::<usize>() != rows.centers.len() {
        return compare(rows, search);
    }
    let (mut improved, mut start) = (false, 0);
    for (k, (_, count)) in primitives.iter().enumerate() {
        let run = start..start + count;
        start += count;
        if allowed.binary_search(&k).is_ok() {
            continue;
        }
        let part = Rows {
            centers: &rows.centers[run.clone()],
            radius: &rows.radius[run.clone()],
            level: &rows.level[run],
            deepest: rows.deepest,
        };
        improved |= compare(&part, search);
        if search.collided() {
            break;
        }
    }
    improved
}

/// The bound [m] of a link's `capsule` against `lattice`, one of `count` grids of an object
/// whose box the pair's bound `pair_bound` [m] measured: that bound itself for a single grid
/// with the world's axes (its box of centres is the object's), else the grid's own.
#[inline]
fn lattice_bound(lattice: &LeafLattice, count: usize, capsule: &LinkCapsule, pair_bound: f64) -> f64 {
    if count == 1 && lattice.axis_aligned {
        pair_bound
    } else {
        lattice.capsule_bound(capsule)
    }
}

/// A link inside the posed `capsule` against an object whose leaves are `lattices`: each grid
/// the capsule may beat `search.best` against is handed to `compare` with its bound [m] (the
/// link's leaves against that grid). Returns true when `search.best` was lowered.
fn link_to_lattices(
    capsule: &LinkCapsule,
    lattices: &[LeafLattice],
    pair_bound: f64,
    search: &mut Search,
    mut compare: impl FnMut(&LeafLattice, f64, &mut Search) -> bool,
) -> bool {
    let mut improved = false;
    for lattice in lattices {
        let bound = lattice_bound(lattice, lattices.len(), capsule, pair_bound);
        if bound >= search.best {
            continue;
        }
        improved |= compare(lattice, bound, search);
        if search.collided() {
            return true;
        }
    }
    improved
}

/// A link against an obstacle whose primitives are `solids` (measured exactly): each solid
/// whose `bound` [m] may beat `search.best` is handed to `compare`; a negative bound asks for
/// the link's `deepest` level and the solid's. Returns true when `search.best` was lowered.
fn link_to_solids(
    solids: &[Solid],
    bound: impl Fn(&Solid) -> f64,
    deepest: u32,
    search: &mut Search,
    mut compare: impl FnMut(&Solid, &mut Search) -> bool,
) -> bool {
    let mut improved = false;
    for solid in solids {
        let b = bound(solid);
        if b >= search.best {
            continue;
        }
        if b < 0.0 {
            search.clear_level = search.clear_level.max(deepest.max(solid.level) as usize);
        }
        improved |= compare(solid, search);
        if search.collided() {
            return true;
        }
    }
    improved
}

/// `link_to_lattices` for a link whose leaves are `lines` (posed by `pose`): line by line.
fn lines_to_lattices(
    lines: &[LeafLine],
    pose: &Pose,
    capsule: &LinkCapsule,
    lattices: &[LeafLattice],
    pair_bound: f64,
    search: &mut Search,
) -> bool {
    link_to_lattices(capsule, lattices, pair_bound, search, |lattice, bound, search| {
        let mut improved = false;
        for line in lines {
            if bound < 0.0 {
                search.clear_level = search.clear_level.max(line.level.max(lattice.level) as usize);
            }
            improved |= compare_line(line, pose, capsule, lattice, search);
            if search.collided() {
                break;
            }
        }
        improved
    })
}

/// `link_to_lattices` for a link whose leaves are the posed `rows`.
fn rows_to_lattices(
    rows: &Rows,
    capsule: &LinkCapsule,
    lattices: &[LeafLattice],
    pair_bound: f64,
    search: &mut Search,
) -> bool {
    link_to_lattices(capsule, lattices, pair_bound, search, |lattice, bound, search| {
        if bound < 0.0 {
            search.clear_level = search.clear_level.max(rows.deepest.max(lattice.level) as usize);
        }
        compare_lattice(rows, lattice, search)
    })
}

/// The leaves of link `link` (whose leaves `blocks` are one block) posed by `pose`, as the
/// rows of its blocks; posed once per query (`stamp == epoch` marks it done).
fn posed_rows<'a>(
    geometry: &RobotGeometry,
    blocks: &'a LeafBlocks,
    link: usize,
    pose: &Pose,
    leaf_posed: &'a mut [Vec3],
    stamp: &mut u32,
    epoch: u32,
) -> Rows<'a> {
    let count = blocks.x.len();
    let start = geometry.leaf_offsets[link];
    let centers = &mut leaf_posed[start..start + count];
    if *stamp != epoch {
        for (j, c) in centers.iter_mut().enumerate() {
            *c = pose.transform_point(blocks.center(j));
        }
        *stamp = epoch;
    }
    Rows { centers, radius: &blocks.radius, level: &blocks.level, deepest: blocks.spans[0].level }
}

/// Fills `scratch.roots`: the posed link roots, and their pairs with the groups of `objects`
/// in order.
fn collect_roots(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    objects: &ObjectRoots,
    scratch: &mut DistanceScratch,
) {
    for (l, capsule) in geometry.capsules.iter().enumerate() {
        let Some(capsule) = capsule else { continue };
        scratch.roots.links.push(LinkRoot::posed(l, capsule, &link_poses[l]));
    }
    scratch.roots.order(objects);
}
