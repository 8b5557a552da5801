//! Minimum distance between the posed robot and its environment (obstacles and the parts of
//! each person that are obstacles in the current segment), by branch and bound over the sphere
//! hierarchies (Sec. 2.1.3), and the same by brute force over the finest balls.

use super::ball::Ball;
use super::descend::{descend, Buffers, Fixed, Posed, Search, View};
use super::distance_ball_ball::ball_distance;
use super::environment::{Environment, Excluded, ObjectRef};
use super::robot_geometry::RobotGeometry;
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
    /// Decomposition level the query needed (Sec. 2.1.3): the level at which the balls it
    /// examined were clear of each other (0: the level-0 balls already were); when colliding,
    /// the level of the overlapping finest balls. Brute force reports the closest pair's level.
    pub level: usize,
    /// True when finest balls still overlap (distance < 0 before clamping).
    pub collision: bool,
}

impl Distance {
    /// The answer when there is nothing to measure.
    pub const NOTHING: Distance =
        Distance { distance: f64::INFINITY, link: 0, object: ObjectRef::None, level: 0, collision: false };
}

/// A root pair: link `link`'s root against the root of `object`, at surface distance `bound`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RootPair {
    pub bound: f64,
    pub link: usize,
    pub object: ObjectRef,
}

/// Reusable buffers of the distance queries (the posed robot balls, the search stack), so
/// the hot query never allocates once warmed up. One per thread.
#[derive(Debug, Clone, Default)]
pub struct DistanceScratch {
    pub(crate) posed: Vec<Vec3>,
    pub(crate) stamp: Vec<u32>,
    pub(crate) epoch: u32,
    pub(crate) roots: Vec<RootPair>,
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
        if self.posed.len() != n {
            self.posed = vec![[0.0; 3]; n];
            self.stamp = vec![0; n];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.epoch = 1;
        }
        self.roots.clear();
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
    scratch.begin(geometry);
    let DistanceScratch { posed, stamp, epoch, roots, buffers } = scratch;
    let epoch = *epoch;
    collect_roots(geometry, link_poses, env, excluded, posed, stamp, epoch, roots);
    let mut search = Search::new();
    let mut closest = Distance::NOTHING;
    let nearest = (0..roots.len()).min_by(|&x, &y| roots[x].bound.total_cmp(&roots[y].bound));
    let order = nearest.into_iter().chain((0..roots.len()).filter(|&k| Some(k) != nearest));
    for k in order {
        let pair = roots[k];
        if pair.bound >= search.best {
            continue;
        }
        let (Some(tree), Some(object)) = (geometry.links[pair.link].as_ref(), env.tree(pair.object)) else {
            continue;
        };
        let pose = &link_poses[pair.link];
        let mut a = posed_link(geometry, tree, pair.link, pose, posed, stamp, epoch);
        let mut b = Fixed { nodes: object.nodes() };
        if descend(&mut a, &mut b, pair.bound, &mut search, buffers) {
            closest.link = pair.link;
            closest.object = pair.object;
        }
        if search.collided() {
            break;
        }
    }
    finish(closest, &search)
}

/// Fills `roots` with every (link, object) root pair and its surface distance.
#[allow(clippy::too_many_arguments)]
fn collect_roots(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    env: &Environment,
    excluded: &Excluded,
    posed: &mut [Vec3],
    stamp: &mut [u32],
    epoch: u32,
    roots: &mut Vec<RootPair>,
) {
    for (l, tree) in geometry.links.iter().enumerate() {
        let Some(tree) = tree else { continue };
        let center = posed_link(geometry, tree, l, &link_poses[l], posed, stamp, epoch).center(0);
        let radius = tree.root().radius;
        for_each_object(env, excluded, |object, t| {
            let root = t.root();
            let bound = ball_distance(center, radius, root.center, root.radius);
            roots.push(RootPair { bound, link: l, object });
        });
    }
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
