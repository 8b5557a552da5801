//! The landscape of a real scene: a robot, its sphere hierarchies, obstacles and people,
//! measured at each configuration with the engine's FK, inertia and distance queries.

use std::sync::Arc;

use crate::batch::lanes::Kernel;
use crate::cost::{posture_potential, Measures};
use crate::error::{Error, Result};
use crate::geometry::{
    plane_distance, robot_distance_among_below, self_clearance_scaled, self_collides, self_motion_ends_from,
    DistanceScratch, Environment, Excluded, ObjectRoots, RobotGeometry, SupportPlane,
};
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{distance, norm, Lcg, Vec3};
use crate::planning::landscape::{Landscape, Sample};
use crate::robot::{JointKind, Robot};

/// Where a segment ends.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// A tool position [m]; D_G is the tool's distance to it (eq. 9).
    Position(Vec3),
    /// A configuration; D_G is the largest joint difference of the active joints [rad].
    Configuration(Vec<f64>),
    /// Clearance from the obstacles of at least this [m]: where the backwards search of
    /// Sec. 4 stops ("once obstacle influence is minimal"); D_G = max(0, d - D_O).
    Clearance(f64),
}

/// The posture potential's target (Sec. 4): quadrants of `half_width` around `center`.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    /// Joint angles of the intermediate location [rad].
    pub center: Vec<f64>,
    /// Half the quadrant width [rad] (ours: pi/4, so the quadrant spans 90 degrees).
    pub half_width: f64,
    /// Joints the posture applies to (the first `joints`).
    pub joints: usize,
}

/// Ours: the quadrant of eq. 12 spans 90 degrees, centred on the IL's joint angle.
pub const DEFAULT_POSTURE_HALF_WIDTH: f64 = std::f64::consts::FRAC_PI_4;
/// Ours: the end effector is at a position goal within 5 cm (half a grid step of the PUMA's
/// forearm at the paper's 0.1 rad resolution).
pub const DEFAULT_GOAL_TOLERANCE: f64 = 0.05;
/// Ours: the final motion onto a configuration goal is split into steps of at most one grid
/// step of the paper (0.1 rad, max-norm), each one sampled and edge-checked.
const FINAL_STEP: f64 = 0.1;
/// Deepest bisection of an edge whose clearance does not certify it (2^-8 of the edge).
const EDGE_DEPTH: u32 = 8;
// `danger_inputs_pair` reads the kernel's two lanes.
const _: () = assert!(crate::batch::LANES == 2);

/// One planning problem: the scene, which body regions are not obstacles, the goal.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The robot.
    pub robot: Arc<Robot>,
    /// Its sphere hierarchies.
    pub geometry: Arc<RobotGeometry>,
    /// Obstacles and people.
    pub environment: Arc<Environment>,
    /// Body regions left out of the obstacle set in this (interactive) segment.
    pub excluded: Excluded,
    /// The goal.
    pub goal: Goal,
    /// Goal tolerance: [m] for position goals, [rad] for configuration goals.
    pub goal_tolerance: f64,
    /// Joints searched over (for configuration goals and the posture).
    pub active_joints: usize,
    /// The posture potential's target, when imposed (Sec. 4).
    pub posture: Option<Posture>,
    /// Whether self-collision between the link pairs of `RobotGeometry::self_pairs` counts as
    /// collision.
    pub self_collision: bool,
    /// A configuration closer than this to an obstacle [m] counts as a collision (0: only
    /// overlapping balls collide); see `PlannerSettings::clearance_margin`.
    pub clearance_margin: f64,
    /// The support plane the base stands on, an obstacle like the others (D_O counts it);
    /// `None`: no floor.
    pub floor: Option<SupportPlane>,
}

impl Problem {
    /// Checks the goal, the tolerance and the exclusions against the scene.
    pub fn validate(&self) -> Result<()> {
        match &self.goal {
            Goal::Position(p) if p.iter().any(|v| !v.is_finite()) => {
                return Err(Error::input("goal", format!("{p:?}"), "must be finite [m]"));
            }
            Goal::Configuration(q) => self.robot.check_configuration(q, "goal")?,
            Goal::Clearance(d) if !(d.is_finite() && *d > 0.0) => {
                return Err(Error::input("goal.clearance", d, "must be > 0 [m]"));
            }
            _ => {}
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance > 0.0) {
            return Err(Error::input("goal_tolerance", self.goal_tolerance, "must be > 0"));
        }
        let m = self.clearance_margin;
        if !(m.is_finite() && (0.0..=crate::limits::MAX_OBJECT_SIZE).contains(&m)) {
            return Err(Error::input("clearance_margin", m, "must be in [0, MAX_OBJECT_SIZE] [m]"));
        }
        self.excluded.validate(&self.environment)
    }
}

/// The landscape of a `Problem`, with its scratch buffers.
pub struct SceneLandscape<'a> {
    problem: &'a Problem,
    frames: Frames,
    /// The configuration `frames` were computed at (NaN before the first).
    frames_q: Vec<f64>,
    /// The frames `frames` held before (`prev_frames_q`): an edge's first end was usually
    /// the configuration measured before its second.
    prev_frames: Frames,
    prev_frames_q: Vec<f64>,
    scratch: DistanceScratch,
    /// The problem's obstacles (the environment less the excluded regions), gathered once.
    objects: ObjectRoots,
    reach: Vec<f64>,
    /// `link_reach_bounds`.
    link_reach: Vec<f64>,
    /// Frames at a second configuration (`edge_frames_q`), for the far end of an edge check:
    /// the grid search checks the edges to all neighbours of one node in a row.
    edge_frames: Frames,
    edge_frames_q: Vec<f64>,
    /// The distance buffers of that end.
    edge_scratch: DistanceScratch,
    /// The configuration `edge_scratch` holds the query of (`self_motion_ends_from`; NaN
    /// before the first).
    edge_scratch_q: Vec<f64>,
    /// Per pair of `RobotGeometry::self_pairs`, the bound on the relative motion of its balls
    /// on the edge being checked (`pair_motion_bounds`) [m].
    pair_bounds: Vec<f64>,
    /// The bisection midpoints of an edge check, one configuration per depth.
    mids: Vec<f64>,
    /// The lane kernel of `batch` (FK and mass properties of two configurations at once), for
    /// `danger_inputs_pair`, and its two configurations.
    kernel: Kernel<'a>,
    pair: Vec<f64>,
    /// Configurations measured so far.
    pub samples: usize,
}

impl<'a> SceneLandscape<'a> {
    /// A landscape over `problem`.
    pub fn new(problem: &'a Problem) -> SceneLandscape<'a> {
        let n = problem.robot.dof();
        SceneLandscape {
            problem,
            frames: Frames::new(&problem.robot),
            frames_q: vec![f64::NAN; n],
            prev_frames: Frames::new(&problem.robot),
            prev_frames_q: vec![f64::NAN; n],
            scratch: DistanceScratch::new(&problem.geometry),
            objects: ObjectRoots::gathered(&problem.environment, &problem.excluded),
            reach: reach_bounds(&problem.robot, &problem.geometry),
            link_reach: link_reach_bounds(&problem.robot, &problem.geometry),
            edge_frames: Frames::new(&problem.robot),
            edge_frames_q: vec![f64::NAN; n],
            edge_scratch: DistanceScratch::new(&problem.geometry),
            edge_scratch_q: vec![f64::NAN; n],
            pair_bounds: vec![0.0; problem.geometry.self_pairs.len()],
            mids: vec![0.0; n * EDGE_DEPTH as usize],
            kernel: Kernel::new(&problem.robot),
            pair: Vec::with_capacity(2 * n),
            samples: 0,
        }
    }

    /// `frames` at q, the frames they held kept in `prev_frames`; FK only where neither
    /// holds q (FK is a function of q: the frames are the same bit for bit).
    fn load_frames(&mut self, q: &[f64]) {
        if self.frames_q.as_slice() == q {
            return;
        }
        std::mem::swap(&mut self.frames, &mut self.prev_frames);
        std::mem::swap(&mut self.frames_q, &mut self.prev_frames_q);
        if self.frames_q.as_slice() != q {
            forward_kinematics_into(&self.problem.robot, q, &mut self.frames);
            self.frames_q.clear();
            self.frames_q.extend_from_slice(q);
        }
    }

    /// Bound on how far any robot sphere moves on the straight motion a -> b [m].
    fn motion_bound(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).zip(&self.reach).map(|((x, y), r)| (y - x).abs() * r).sum()
    }

    /// The self-clearance of `q` in units of the edge's pair bounds (`self_clearance_scaled`),
    /// at most `cap`; negative in self-collision. FK only where neither frame buffer holds q.
    fn self_clearance(&mut self, q: &[f64], cap: f64) -> f64 {
        let p = self.problem;
        let frames = if self.frames_q.as_slice() == q {
            &self.frames
        } else {
            if self.edge_frames_q.as_slice() != q {
                forward_kinematics_into(&p.robot, q, &mut self.edge_frames);
                self.edge_frames_q.clear();
                self.edge_frames_q.extend_from_slice(q);
            }
            &self.edge_frames
        };
        self_clearance_scaled(&p.geometry, &frames.links[1..], &self.pair_bounds, cap, &mut self.scratch)
    }

    /// `edge_is_free` on the piece a -> b of an edge: `ca`, `cb` the obstacle distances at its
    /// ends, `sa`, `sb` their self-clearances in units of the whole edge's pair bounds
    /// (infinite when self-collision is not checked), `len` the piece's fraction of the edge,
    /// `mids` the midpoint buffers of this depth and below.
    #[allow(clippy::too_many_arguments)]
    fn edge_free_at(
        &mut self,
        (a, b): (&[f64], &[f64]),
        (ca, cb): (f64, f64),
        (sa, sb): (f64, f64),
        len: f64,
        depth: u32,
        mids: &mut [f64],
    ) -> bool {
        // Distance is 1-Lipschitz in each sphere's position and no sphere moves farther than
        // the bound, so the motion is free when the end clearances, less the margin the
        // obstacles are grown by, cover it; likewise each self pair's distance, with the bound
        // on its two links' relative motion.
        let m = self.problem.clearance_margin;
        let bound = self.motion_bound(a, b);
        let obstacles_certified = (ca - m) + (cb - m) > bound;
        let self_certified = sa + sb > len;
        if obstacles_certified && self_certified {
            return true;
        }
        if depth == 0 {
            // The grid search's rule, for obstacles and self pairs alike: accepted at the
            // deepest bisection, whose samples (free, or this piece would not be checked) are
            // 2^-8 of an edge apart. Refusing an uncertified self pair here left a robot that
            // had reached a configuration with two links a few micrometres apart unable to
            // move out of it (the grid's edges out were all uncertified).
            return true;
        }
        let (mid, rest) = mids.split_at_mut(a.len());
        for ((v, x), y) in mid.iter_mut().zip(a).zip(b) {
            *v = 0.5 * (x + y);
        }
        // A certified quantity needs no query: its lower bound at the midpoint (from either
        // end, less half the motion) certifies both halves.
        let cm = if obstacles_certified {
            ca.max(cb) - 0.5 * bound
        } else {
            let s = self.measure(mid, false);
            if s.collision {
                return false;
            }
            s.measures.obstacle_distance
        };
        let sm = if self_certified {
            sa.max(sb) - 0.5 * len
        } else {
            self.self_clearance(mid, midpoint_cap(sa, sb, len))
        };
        if sm < 0.0 {
            return false;
        }
        let mid: &[f64] = mid;
        self.edge_free_at((a, mid), (ca, cm), (sa, sm), 0.5 * len, depth - 1, rest)
            && self.edge_free_at((mid, b), (cm, cb), (sm, sb), 0.5 * len, depth - 1, rest)
    }

    /// The frames at q loaded, the danger's inputs there: the inertia measure and the least
    /// distance from the robot's CoM to a person's (`measure` and `danger_inputs` share it).
    fn danger_measures(&mut self, q: &[f64]) -> (f64, f64) {
        let p = self.problem;
        self.load_frames(q);
        let mp = mass_properties(&p.robot, &self.frames);
        let inertia = inertia_measure(&p.robot, &self.frames, &mp.base_inertia);
        (inertia, self.com_distance(mp.com))
    }

    /// The least distance from `com` to a person's CoM [m] (infinite without people).
    fn com_distance(&self, com: Vec3) -> f64 {
        self.problem.environment.humans.iter().map(|h| distance(h.com, com)).fold(f64::INFINITY, f64::min)
    }

    /// Measures at q, self-collision included when `self_collision`.
    fn measure(&mut self, q: &[f64], self_collision: bool) -> Sample {
        self.measure_below(q, self_collision, f64::INFINITY)
    }

    /// `measure`, with the obstacle distance exact only below `cap` [m] (`Landscape::sample_below`).
    fn measure_below(&mut self, q: &[f64], self_collision: bool, cap: f64) -> Sample {
        self.measure_given(q, self_collision, cap, None)
    }

    /// `measure_below`, with the danger inputs at q taken from `danger` when given (they are
    /// `danger_measures`' at q, bit for bit: `Landscape::sample_with_danger`).
    fn measure_given(
        &mut self,
        q: &[f64],
        self_collision: bool,
        cap: f64,
        danger: Option<(f64, f64)>,
    ) -> Sample {
        self.samples += 1;
        let p = self.problem;
        // A distance at or above a cap above the margin (and 0) is no collision: only such
        // caps prune; any other asks for the exact distance.
        let cap = if cap > p.clearance_margin && cap > 0.0 { cap } else { f64::INFINITY };
        let (inertia, com_distance) = match danger {
            Some(d) => {
                self.load_frames(q);
                d
            }
            None => self.danger_measures(q),
        };
        let poses = &self.frames.links[1..];
        // As `robot_distance_below`, with the obstacles gathered in `new`.
        let mut d = robot_distance_among_below(
            &p.geometry,
            poses,
            &p.environment,
            &self.objects,
            cap,
            &mut self.scratch,
        );
        if let Some(floor) = &p.floor {
            let (h, _) = plane_distance(&p.geometry, poses, floor);
            if h < d.distance {
                d.distance = h.max(0.0);
                d.collision |= h < 0.0;
            }
        }
        if d.distance < p.clearance_margin {
            d.collision = true;
        }
        if self_collision {
            // Only the flag is used: pairs that do not overlap are pruned at once.
            if self_collides(&p.geometry, poses, &mut self.scratch) {
                d.collision = true;
                d.distance = 0.0;
            }
        }
        let tool = self.frames.tool.translation;
        let goal_distance = match &p.goal {
            Goal::Position(g) => distance(tool, *g),
            Goal::Configuration(g) => {
                q.iter().zip(g).take(p.active_joints).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
            }
            Goal::Clearance(c) => (c - d.distance).max(0.0),
        };
        let posture = p
            .posture
            .as_ref()
            .map_or(0.0, |ps| posture_potential(&q[..ps.joints], &ps.center[..ps.joints], ps.half_width));
        Sample {
            measures: Measures {
                goal_distance,
                obstacle_distance: d.distance,
                inertia,
                com_distance,
                posture,
            },
            collision: d.collision,
            level: d.level,
            tool,
        }
    }
}

/// The cap of the self-clearance query at the midpoint of a piece of `len` (edge units) whose
/// ends have `s0`, `s1`: a value at the cap certifies both halves (ours: 1e-3 of the piece
/// above the least).
pub(crate) fn midpoint_cap(s0: f64, s1: f64, len: f64) -> f64 {
    (0.5 * len - s0.min(s1)).max(0.0) + 1e-3 * len
}

/// Per pair (i, j) of `geometry.self_pairs`, a bound [m] on how far any ball of link j moves
/// relative to link i on the straight motion a -> b: in link i's frame only the joints i+1..=j
/// between them move link j, each by at most |dq_k| times its reach to link j
/// (`link_reach_bounds`, `reach` here), so the bound is that sum (the joints up to i move both
/// links rigidly together and leave their distance unchanged). Written into `out`.
pub fn pair_motion_bounds(pairs: &[(usize, usize)], reach: &[f64], a: &[f64], b: &[f64], out: &mut [f64]) {
    let n = a.len();
    for (o, &(i, j)) in out.iter_mut().zip(pairs) {
        *o = (i + 1..=j).map(|k| (b[k] - a[k]).abs() * reach[k * n + j]).sum();
    }
}

/// Per joint, an upper bound on the distance from its axis to any point of any robot sphere
/// it moves [m] (1 for prismatic joints: their motion moves points by exactly |dq|).
pub fn reach_bounds(robot: &Robot, geometry: &RobotGeometry) -> Vec<f64> {
    let n = robot.dof();
    let to_links = link_reach_bounds(robot, geometry);
    (0..n).map(|k| to_links[k * n..(k + 1) * n].iter().fold(0.0, |m: f64, &r| m.max(r))).collect()
}

/// Per joint k and link j (entry `k * dof + j`), an upper bound on the distance from joint k's
/// axis to any point of link j's spheres [m], for the links k moves (j >= k; 0 for the others):
/// the lengths of the joint transforms from k out to link j, the prismatic joints between at
/// their longest, plus link j's extent (1 for prismatic k: it moves points by exactly |dq|).
pub fn link_reach_bounds(robot: &Robot, geometry: &RobotGeometry) -> Vec<f64> {
    let extent: Vec<f64> = geometry
        .links
        .iter()
        .map(|t| {
            t.as_ref()
                .map_or(0.0, |t| t.nodes().iter().map(|n| norm(n.center) + n.radius).fold(0.0, f64::max))
        })
        .collect();
    let n = robot.dof();
    let mut out = vec![0.0; n * n];
    for j in 0..n {
        if robot.joints[j].kind == JointKind::Prismatic {
            out[j * n + j..(j + 1) * n].fill(1.0);
            continue;
        }
        let mut chain = 0.0;
        for k in j..n {
            if k > j {
                chain += norm(robot.joints[k].pre.translation);
            }
            chain += norm(robot.joints[k].post.translation);
            // Prismatic joints further out can extend the chain up to their upper limit.
            if k > j && robot.joints[k].kind == JointKind::Prismatic {
                chain += robot.joints[k].limits.upper.abs().max(robot.joints[k].limits.lower.abs());
            }
            out[j * n + k] = chain + extent[k];
        }
    }
    out
}

impl Landscape for SceneLandscape<'_> {
    fn dof(&self) -> usize {
        self.problem.robot.dof()
    }

    fn limits(&self, joint: usize) -> (f64, f64) {
        let l = &self.problem.robot.joints[joint].limits;
        (l.lower, l.upper)
    }

    fn sample(&mut self, q: &[f64]) -> Sample {
        self.measure(q, self.problem.self_collision)
    }

    fn sample_below(&mut self, q: &[f64], cap: f64) -> Sample {
        self.measure_below(q, self.problem.self_collision, cap)
    }

    fn sample_with_danger(&mut self, q: &[f64], danger_inputs: (f64, f64)) -> Sample {
        self.measure_given(q, self.problem.self_collision, f64::INFINITY, Some(danger_inputs))
    }

    fn danger_inputs(&mut self, q: &[f64]) -> (f64, f64) {
        // `measure`'s own FK, inertia and CoM distance, without the distance queries.
        self.danger_measures(q)
    }

    fn danger_inputs_pair(&mut self, a: &[f64], b: &[f64]) -> [(f64, f64); 2] {
        // The lane kernel evaluates `mass_properties`' products and sums in the same order,
        // leaving out only products with a constant factor 0 or 1: its values differ at most in
        // the sign of a zero, which neither the inertia measure (a sum with positive terms) nor
        // the CoM distance (a root of squares) keeps. `danger_inputs_pair_is_danger_inputs`
        // checks it bit for bit. No frames are loaded: the distance queries need FK's own.
        let n = a.len();
        if b.len() != n || n != self.dof() {
            return [self.danger_inputs(a), self.danger_inputs(b)];
        }
        self.pair.clear();
        self.pair.extend_from_slice(a);
        self.pair.extend_from_slice(b);
        let sums = self.kernel.mass_properties(&self.pair);
        std::array::from_fn(|lane| {
            let base_inertia = self.kernel.base_inertia(&sums, lane);
            let inertia = self.kernel.inertia_measure(&sums, lane, &base_inertia);
            (inertia, self.com_distance(self.kernel.com(&sums, lane)))
        })
    }

    fn edge_is_free(&mut self, a: &[f64], b: &[f64], clearance_a: f64, clearance_b: f64) -> bool {
        let p = self.problem;
        let (mut sa, mut sb) = (f64::INFINITY, f64::INFINITY);
        if p.self_collision {
            pair_motion_bounds(&p.geometry.self_pairs, &self.link_reach, a, b, &mut self.pair_bounds);
            // b was usually just measured: its frames are still at hand; a's are kept for the
            // next edge from the same node (the grid search), or were b's of the edge before
            // (a path's edges in a row: the frames measured before b's).
            self.load_frames(b);
            if self.edge_frames_q.as_slice() != a {
                if self.prev_frames_q.as_slice() == a {
                    std::mem::swap(&mut self.edge_frames, &mut self.prev_frames);
                    std::mem::swap(&mut self.edge_frames_q, &mut self.prev_frames_q);
                } else {
                    forward_kinematics_into(&p.robot, a, &mut self.edge_frames);
                    self.edge_frames_q.clear();
                    self.edge_frames_q.extend_from_slice(a);
                }
            }
            // Pairs certified by their ends alone get a bound of 0: the midpoints skip them.
            // The edges from one node in a row share its end: its query is kept.
            let a_kept = self.edge_scratch_q.as_slice() == a;
            let ends = self_motion_ends_from(
                &p.geometry,
                (&self.edge_frames.links[1..], &self.frames.links[1..]),
                &mut self.pair_bounds,
                (&mut self.edge_scratch, &mut self.scratch),
                a_kept,
            );
            if !a_kept {
                self.edge_scratch_q.clear();
                self.edge_scratch_q.extend_from_slice(a);
            }
            let Some(ends) = ends else { return false };
            (sa, sb) = ends;
        }
        let mut mids = std::mem::take(&mut self.mids);
        let free =
            self.edge_free_at((a, b), (clearance_a, clearance_b), (sa, sb), 1.0, EDGE_DEPTH, &mut mids);
        self.mids = mids;
        free
    }

    fn goal_tail(&mut self, q: &[f64], sample: &Sample) -> Option<Vec<(Vec<f64>, Sample)>> {
        let Goal::Configuration(goal) = &self.problem.goal else { return Some(Vec::new()) };
        let goal = goal.clone();
        let n = crate::planning::segment::steps(q, &goal, FINAL_STEP);
        let mut tail = Vec::with_capacity(n);
        let (mut prev, mut prev_clear) = (q.to_vec(), sample.measures.obstacle_distance);
        for k in 1..=n {
            let mut next = goal.clone();
            if k < n {
                crate::planning::segment::lerp_into(q, &goal, k as f64 / n as f64, &mut next);
            }
            if next == prev {
                continue;
            }
            let s = self.sample(&next);
            if s.collision || !self.edge_is_free(&prev, &next, prev_clear, s.measures.obstacle_distance) {
                return None;
            }
            prev_clear = s.measures.obstacle_distance;
            prev = next.clone();
            tail.push((next, s));
        }
        Some(tail)
    }

    fn at_goal(&self, _q: &[f64], sample: &Sample) -> bool {
        // With a posture imposed, the goal also needs the right posture (Sec. 4).
        let reached = match self.problem.goal {
            Goal::Clearance(_) => sample.measures.goal_distance <= 0.0,
            _ => sample.measures.goal_distance <= self.problem.goal_tolerance,
        };
        reached && sample.measures.posture == 0.0
    }
}

/// The robot's largest scalar inertia over its joint ranges, estimated from seeded samples:
/// the I_max of eq. 5 that the paper's simulations use ("the maximum robot inertia").
pub fn max_inertia(robot: &Robot, samples: usize) -> f64 {
    let mut frames = Frames::new(robot);
    let mut rng = Lcg(0x9E37_79B9_7F4A_7C15);
    let mut q = robot.home.clone();
    let mut best: f64 = 0.0;
    for k in 0..=samples {
        if k > 0 {
            for (v, j) in q.iter_mut().zip(&robot.joints) {
                *v = j.limits.within_one_turn(rng.unit());
            }
        }
        forward_kinematics_into(robot, &q, &mut frames);
        let mp = mass_properties(robot, &frames);
        best = best.max(inertia_measure(robot, &frames, &mp.base_inertia));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Human, TreeSettings};
    use crate::robot::builtin;

    fn problem(robot: Robot, com: Vec3) -> Problem {
        let geometry = Arc::new(RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap());
        let person = Human { name: "person".into(), regions: Vec::new(), com, points: Vec::new() };
        Problem {
            active_joints: robot.dof(),
            robot: Arc::new(robot),
            geometry,
            environment: Arc::new(Environment::new(Vec::new(), vec![person]).unwrap()),
            excluded: Excluded::none(),
            goal: Goal::Position([0.4, 0.0, 0.2]),
            goal_tolerance: 0.05,
            posture: None,
            self_collision: false,
            clearance_margin: 0.0,
            floor: None,
        }
    }

    #[test]
    fn danger_inputs_pair_is_danger_inputs_bit_for_bit() {
        let robots = [builtin::planar3(), builtin::puma560(), builtin::crs_a465()];
        let mut rng = Lcg(7);
        for robot in robots.map(|r| r.expect("built-in model is valid")) {
            let n = robot.dof();
            let p = problem(robot, [0.9, 0.1, -0.05]);
            let mut land = SceneLandscape::new(&p);
            let mut single = SceneLandscape::new(&p);
            for k in 0..2_000 {
                // Random angles, and every fourth joint exactly 0 in every other pair (zero
                // sines: the entries whose zero sign the lane kernel may flip).
                let mut draw = || -> Vec<f64> {
                    (0..n)
                        .map(|j| if k % 2 == 0 && j % 4 == 0 { 0.0 } else { 8.0 * rng.unit() - 4.0 })
                        .collect()
                };
                let (a, b) = (draw(), draw());
                let pair = land.danger_inputs_pair(&a, &b);
                for (q, (inertia, com)) in [(&a, pair[0]), (&b, pair[1])] {
                    let (i1, c1) = single.danger_inputs(q);
                    assert_eq!((inertia.to_bits(), com.to_bits()), (i1.to_bits(), c1.to_bits()), "{q:?}");
                }
            }
            // Home and all zeros.
            let zero = vec![0.0; n];
            let home = p.robot.home.clone();
            let pair = land.danger_inputs_pair(&zero, &home);
            for (q, (inertia, com)) in [(&zero, pair[0]), (&home, pair[1])] {
                let (i1, c1) = single.danger_inputs(q);
                assert_eq!((inertia.to_bits(), com.to_bits()), (i1.to_bits(), c1.to_bits()), "{q:?}");
            }
        }
    }
}
