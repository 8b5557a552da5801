//! Minimum distance between the posed robot and its environment (obstacles and the parts of
//! each person that are obstacles in the current segment), by branch and bound over the sphere
//! hierarchies (Sec. 2.1.3), and the same by brute force over the finest balls.

use super::ball::Ball;
use super::descend::{descend, Buffers, Fixed, Posed, Search, View};
use super::distance_ball_ball::ball_distance;
use super::environment::{Environment, Excluded, ObjectRef};
use super::leaf_block::{descend_to_blocks, Rows};
use super::leaf_lattice::{compare_lattice, compare_line, LeafLattice, LeafLine};
use super::link_capsule::LinkCapsule;
use super::robot_geometry::RobotGeometry;
use super::root_stage::{LinkRoot, ObjectRoots, RootStage};
use super::sphere_tree::SphereTree;
use crate::math::{Pose, Vec3};

/// Result of a distance query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distance {
    /// Surface distance between the closest finest balls [m]: centre distance minus radii,
    /// clamped at 0.0 when they overlap; `f64::INFINITY` when there is nothing to measure.
    pub distance: f64,
    /// Robot link of the closest pair, 0-based as in `Robot::links`.
    pub link: usize,
    /// Object of the closest pair; `ObjectRef::None` when there is nothing to measure.
    pub object: ObjectRef,
    /// Decomposition level the query needed (Sec. 2.1.3): the level at which the pairs it
    /// examined were resolved, i.e. found clear of each other. 0 when the first-level bounds
    /// (a link's capsule against the boxes around the objects' leaves) already cleared every
    /// pair. A pair compared ball to ball against an object's grid of finest balls
    /// (`leaf_lattice`) or as a small block (`leaf_block`) is resolved at its finest level when
    /// its bound was negative; a pair descended through the trees, at the level where its
    /// balls came apart. So levels between 0 and the finest occur only for objects without a
    /// grid (explicit balls). When colliding, the level of the overlapping finest balls. Brute
    /// force reports the closest pair's level.
    pub level: usize,
    /// True when finest balls still overlap (distance < 0 before clamping).
    pub collision: bool,
}

impl Distance {
    /// The answer when there is nothing to measure.
    pub const NOTHING: Distance =
        Distance { distance: f64::INFINITY, link: 0, object: ObjectRef::None, level: 0, collision: false };
}

/// Reusable buffers of the distance queries (the posed robot balls, the search stack), so
/// the hot query never allocates once warmed up. One per thread.
#[derive(Debug, Clone, Default)]
pub struct DistanceScratch {
    pub(crate) posed: Vec<Vec3>,
    pub(crate) stamp: Vec<u32>,
    /// World centres [m] of the leaves of every link, depth first (`leaf_block`), valid for
    /// link l where `leaf_stamp[l] == epoch`.
    pub(crate) leaf_posed: Vec<Vec3>,
    pub(crate) leaf_stamp: Vec<u32>,
    pub(crate) epoch: u32,
    pub(crate) roots: RootStage,
    /// The objects of the environment of the current `robot_distance` call.
    pub(crate) objects: ObjectRoots,
    /// (bound [m], link i, link j) of the self-distance pairs.
    pub(crate) pairs: Vec<(f64, usize, usize)>,
    pub(crate) buffers: Buffers,
}

impl DistanceScratch {
    /// Buffers sized for `geometry`.
    pub fn new(geometry: &RobotGeometry) -> DistanceScratch {
        let mut s = DistanceScratch::default();
        s.begin(geometry);
        s
    }

    /// Starts a query: sizes the buffers (allocates only for a new geometry) and invalidates
    /// every posed centre of the previous query.
    pub(crate) fn begin(&mut self, geometry: &RobotGeometry) {
        let n = geometry.node_count();
        let leaves = geometry.leaf_count();
        if self.posed.len() != n
            || self.leaf_posed.len() != leaves
            || self.leaf_stamp.len() != geometry.links.len()
        {
            self.posed = vec![[0.0; 3]; n];
            self.stamp = vec![0; n];
            self.leaf_posed = vec![[0.0; 3]; leaves];
            self.leaf_stamp = vec![0; geometry.links.len()];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.leaf_stamp.fill(0);
            self.epoch = 1;
        }
        self.roots.clear();
        self.pairs.clear();
    }
}

/// The posed view of link `link`'s hierarchy within the scratch buffers.
pub(crate) fn posed_link<'a>(
    geometry: &'a RobotGeometry,
    tree: &'a SphereTree,
    link: usize,
    pose: &'a Pose,
    posed: &'a mut [Vec3],
    stamp: &'a mut [u32],
    epoch: u32,
) -> Posed<'a> {
    let range = geometry.offset(link)..geometry.offset(link) + tree.nodes().len();
    Posed { nodes: tree.nodes(), pose, posed: &mut posed[range.clone()], stamp: &mut stamp[range], epoch }
}

/// Calls `f` for every object that counts as an obstacle: every obstacle, and every region of
/// every person that `excluded` does not leave out.
#[inline]
fn for_each_object(env: &Environment, excluded: &Excluded, mut f: impl FnMut(ObjectRef, &SphereTree)) {
    for (i, o) in env.obstacles.iter().enumerate() {
        f(ObjectRef::Obstacle(i), &o.tree);
    }
    for (h, person) in env.humans.iter().enumerate() {
        for (r, region) in person.regions.iter().enumerate() {
            if excluded.is_empty() || !excluded.contains(h, &region.name) {
                f(ObjectRef::Human { human: h, region: r }, &region.tree);
            }
        }
    }
}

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
pub fn robot_distance(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    excluded: &Excluded,
    scratch: &mut DistanceScratch,
) -> Distance {
    let mut objects = std::mem::take(&mut scratch.objects);
    objects.collect(env, excluded);
    let d = robot_distance_among(geometry, link_poses, env, &objects, scratch);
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
    scratch.begin(geometry);
    collect_roots(geometry, link_poses, objects, scratch);
    let DistanceScratch { posed, stamp, leaf_posed, leaf_stamp, epoch, roots, buffers, .. } = scratch;
    let mut search = Search::new();
    let mut closest = Distance::NOTHING;
    // Group pairs nearest first: `best` is tight early and most pairs are pruned unexamined.
    while roots.next(search.best) {
        roots.expand(objects, search.best);
        while let Some(pair) = roots.next_candidate(search.best) {
            let (link, object) = (pair.link, pair.object);
            let (Some(tree), Some(other)) = (geometry.links[link].as_ref(), env.tree(object)) else {
                continue;
            };
            let pose = &link_poses[link];
            let capsule = &roots.links[pair.slot].capsule;
            let (lines, lattices) = (&geometry.lines[link], other.lattices());
            let block = tree.leaf_blocks().spans[0].is_block();
            let improved = if !lattices.is_empty() && !lines.is_empty() {
                lines_to_lattices(lines, pose, capsule, lattices, pair.lower_bound, &mut search)
            } else if !lattices.is_empty() && block {
                let rows = posed_rows(geometry, tree, link, pose, leaf_posed, &mut leaf_stamp[link], *epoch);
                rows_to_lattices(&rows, capsule, lattices, pair.lower_bound, &mut search)
            } else if block {
                let rows = posed_rows(geometry, tree, link, pose, leaf_posed, &mut leaf_stamp[link], *epoch);
                descend_to_blocks(&rows, capsule, other, pair.lower_bound, &mut search, &mut buffers.nodes)
            } else {
                let mut a = posed_link(geometry, tree, link, pose, posed, stamp, *epoch);
                let mut b = Fixed { nodes: other.nodes() };
                descend(&mut a, &mut b, pair.lower_bound, &mut search, buffers)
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
    finish(closest, &search)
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

/// The leaves of link `link` (whose hierarchy `tree` is one block) posed by `pose`, as the
/// rows of its blocks; posed once per query (`stamp == epoch` marks it done).
fn posed_rows<'a>(
    geometry: &RobotGeometry,
    tree: &'a SphereTree,
    link: usize,
    pose: &Pose,
    leaf_posed: &'a mut [Vec3],
    stamp: &mut u32,
    epoch: u32,
) -> Rows<'a> {
    let blocks = tree.leaf_blocks();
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

/// The `Distance` of a finished search.
pub(crate) fn finish(mut closest: Distance, search: &Search) -> Distance {
    if closest.object == ObjectRef::None {
        return Distance::NOTHING;
    }
    closest.collision = search.collided();
    closest.distance = search.best.max(0.0);
    closest.level = if closest.collision { search.best_level } else { search.clear_level };
    closest
}

/// The same query by brute force: every finest ball of the robot against every finest ball of
/// every object. The reference that `robot_distance` must equal; `level` is the closest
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
        for (i, leaf) in tree.nodes().iter().enumerate().filter(|(_, n)| n.is_leaf()) {
            let ball = Ball::new(view.center(i), leaf.radius);
            for_each_object(env, excluded, |object, t| {
                for other in t.leaves() {
                    let d = ball_distance(ball.center, ball.radius, other.center, other.radius);
                    if d < search.best {
                        search.best = d;
                        search.best_level = leaf.level.max(other.level) as usize;
                        closest.link = l;
                        closest.object = object;
                    }
                }
            });
        }
    }
    search.clear_level = search.best_level;
    finish(closest, &search)
}
