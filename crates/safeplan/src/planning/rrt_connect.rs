//! RRT-Connect (Kuffner & LaValle 2000) over all joints of the robot, for a configuration
//! goal: two trees, one from the start and one from the goal, each extended toward a seeded
//! random sample and the other tree then connected greedily toward the new node. Then
//! shortcutting that never raises the peak danger. Deterministic per seed (the budgets are
//! counted: `max_expansions`, `shortcut_attempts`, `improve_iterations`; the time budget
//! `max_time` can only cut it short).
//!
//! Edges are certified as `SceneLandscape`'s are (the clearance at both ends, less the
//! margin, covers the bound on how far any robot ball moves, from `reach_bounds`), bisected
//! where it does not; unlike the grid search's check, an edge still uncertified at the deepest
//! bisection is refused, so every returned edge is certified free. Checks are collision only
//! (forward kinematics and the distance query, no mass properties), run in the engine, and
//! stop at the first colliding sample.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::cost::{Cost, Weights};
use crate::error::{Error, Result};
use crate::geometry::{
    plane_distance, robot_distance_among_below, self_clearance_scaled, self_collides, self_motion_ends,
    DistanceScratch, ObjectRoots,
};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::SplitMix64;
use crate::planning::landscape::Landscape;
use crate::planning::path_metrics::{measure_path, DENSE_STEP};
use crate::planning::result::{PlanResult, Status, Waypoint};
use crate::planning::scene::{
    link_reach_bounds, midpoint_cap, pair_motion_bounds, reach_bounds, Goal, Problem, SceneLandscape,
};

/// Most tree extensions one search may ask for (ours: trees of this many nodes take ~1 GB).
pub const MAX_EXPANSIONS: usize = 10_000_000;
/// Most trial moves of the anytime optimisation (ours: each costs two edge checks and their
/// danger samples, so this is hours).
pub const MAX_IMPROVE_ITERATIONS: usize = 10_000_000;

/// Settings of the sampling planner (all ours). The budgets are named as `PlannerSettings`
/// names its own: `max_expansions`, `max_time`, `improve_iterations`.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplingSettings {
    /// Seed of the random samples: the same seed gives the same path.
    pub seed: u64,
    /// Most tree extensions (ours: 100 000).
    pub max_expansions: usize,
    /// Wall-time budget [s] for the search, the shortcuts and the optimisation (ours: 1 s).
    pub max_time: f64,
    /// Longest extension step, the largest joint difference [rad] (ours: 0.5 rad).
    pub step: f64,
    /// Shortcut attempts after a path is found (ours: 100; 0: none).
    pub shortcut_attempts: usize,
    /// Deepest bisection of an edge before it is refused as uncertified (ours: 10, 2^-10 of
    /// an edge).
    pub edge_depth: u32,
    /// Trial moves of the anytime optimisation of the path's cost after the shortcuts (see
    /// `path_objective`), counted, not timed, so a plan is deterministic; `max_time` also
    /// bounds it (ours: 0, off).
    pub improve_iterations: usize,
}

impl Default for SamplingSettings {
    fn default() -> SamplingSettings {
        SamplingSettings {
            seed: 0,
            max_expansions: 100_000,
            max_time: 1.0,
            step: 0.5,
            shortcut_attempts: 100,
            edge_depth: 10,
            improve_iterations: 0,
        }
    }
}

impl SamplingSettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<()> {
        if self.max_expansions == 0 || self.max_expansions > MAX_EXPANSIONS {
            return Err(Error::input(
                "max_expansions",
                self.max_expansions,
                format!("must be in [1, {MAX_EXPANSIONS}] (ours)"),
            ));
        }
        if !(self.max_time.is_finite() && self.max_time > 0.0 && self.max_time <= 86_400.0) {
            return Err(Error::input("max_time", self.max_time, "must be in (0, 86400] [s]"));
        }
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= 10.0) {
            return Err(Error::input("step", self.step, "must be in (0, 10] [rad]"));
        }
        if self.shortcut_attempts > 1_000_000 {
            return Err(Error::input("shortcut_attempts", self.shortcut_attempts, "must be <= 1000000"));
        }
        if self.improve_iterations > MAX_IMPROVE_ITERATIONS {
            return Err(Error::input(
                "improve_iterations",
                self.improve_iterations,
                format!("must be in [0, {MAX_IMPROVE_ITERATIONS}] (ours)"),
            ));
        }
        if !(1..=20).contains(&self.edge_depth) {
            return Err(Error::input("edge_depth", self.edge_depth, "must be in [1, 20]"));
        }
        Ok(())
    }
}

/// The collision checker of the search: clearance of one configuration, and certified edges.
struct Checker<'a> {
    problem: &'a Problem,
    frames: Frames,
    scratch: DistanceScratch,
    objects: ObjectRoots,
    reach: Vec<f64>,
    /// `link_reach_bounds`.
    link_reach: Vec<f64>,
    /// Frames and distance buffers of an edge's first end, for the self-collision check.
    edge_frames: Frames,
    edge_scratch: DistanceScratch,
    /// The configurations `frames` and `edge_frames` were computed at (NaN before the first).
    frames_q: Vec<f64>,
    edge_frames_q: Vec<f64>,
    /// Per self pair, the bound on its relative motion on the edge being checked [m].
    pair_bounds: Vec<f64>,
    depth: u32,
    checks: usize,
    mid: Vec<f64>,
    intervals: VecDeque<Interval>,
}

impl<'a> Checker<'a> {
    fn new(problem: &'a Problem, depth: u32) -> Checker<'a> {
        Checker {
            problem,
            frames: Frames::new(&problem.robot),
            scratch: DistanceScratch::new(&problem.geometry),
            objects: ObjectRoots::gathered(&problem.environment, &problem.excluded),
            reach: reach_bounds(&problem.robot, &problem.geometry),
            link_reach: link_reach_bounds(&problem.robot, &problem.geometry),
            edge_frames: Frames::new(&problem.robot),
            edge_scratch: DistanceScratch::new(&problem.geometry),
            frames_q: vec![f64::NAN; problem.robot.dof()],
            edge_frames_q: vec![f64::NAN; problem.robot.dof()],
            pair_bounds: vec![0.0; problem.geometry.self_pairs.len()],
            depth,
            checks: 0,
            mid: Vec::new(),
            intervals: VecDeque::new(),
        }
    }

    /// Obstacle clearance less the margin [m]; negative (-1) in collision.
    fn clearance(&mut self, q: &[f64]) -> f64 {
        self.clearance_below(q, f64::INFINITY, self.problem.self_collision)
    }

    /// `clearance`, where only a clearance below `cap` [m] matters: at most `cap`, pairs
    /// farther apart are not examined (an edge check needs no more than its motion bound).
    /// Self-collision counts when `self_collision`.
    fn clearance_below(&mut self, q: &[f64], cap: f64, self_collision: bool) -> f64 {
        self.checks += 1;
        let p = self.problem;
        forward_kinematics_into(&p.robot, q, &mut self.frames);
        self.frames_q.clear();
        self.frames_q.extend_from_slice(q);
        let poses = &self.frames.links[1..];
        let margin = p.clearance_margin;
        let env = &p.environment;
        let mut d = robot_distance_among_below(
            &p.geometry,
            poses,
            env,
            &self.objects,
            cap + margin,
            &mut self.scratch,
        );
        // The support plane, as `SceneLandscape::sample` counts it.
        if let Some(floor) = &p.floor {
            let (h, _) = plane_distance(&p.geometry, poses, floor);
            d.collision |= h < 0.0;
            d.distance = d.distance.min(h.max(0.0));
        }
        if d.collision || d.distance < margin {
            return -1.0;
        }
        if self_collision && self_collides(&p.geometry, poses, &mut self.scratch) {
            return -1.0;
        }
        (d.distance - margin).min(cap)
    }

    /// The self-clearance of the configuration of `frames`, in units of the edge's pair
    /// bounds, at most `cap`; negative in self-collision.
    fn self_clearance_here(&mut self, cap: f64) -> f64 {
        let p = self.problem;
        self_clearance_scaled(&p.geometry, &self.frames.links[1..], &self.pair_bounds, cap, &mut self.scratch)
    }

    /// `self_motion_ends` of the edge a -> b, with `pair_bounds` set for it.
    fn self_ends(&mut self, a: &[f64], b: &[f64]) -> Option<(f64, f64)> {
        let p = self.problem;
        // b is usually the configuration just checked (an extension), a the node extended.
        if self.frames_q.as_slice() != b {
            self.checks += 1;
            forward_kinematics_into(&p.robot, b, &mut self.frames);
            self.frames_q.clear();
            self.frames_q.extend_from_slice(b);
        }
        if self.edge_frames_q.as_slice() != a {
            self.checks += 1;
            forward_kinematics_into(&p.robot, a, &mut self.edge_frames);
            self.edge_frames_q.clear();
            self.edge_frames_q.extend_from_slice(a);
        }
        self_motion_ends(
            &p.geometry,
            (&self.edge_frames.links[1..], &self.frames.links[1..]),
            &mut self.pair_bounds,
            (&mut self.edge_scratch, &mut self.scratch),
        )
    }

    fn motion_bound(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).zip(&self.reach).map(|((x, y), r)| (y - x).abs() * r).sum()
    }

    /// True when the straight motion a -> b is certified free; `ca`, `cb`: end clearances.
    /// Intervals are bisected coarse to fine (a queue, not recursion: a colliding edge is
    /// usually caught by its first few midpoints, as VAMP orders its checks), the first
    /// collision ends the check, and the buffers are reused (no allocation per check). With
    /// self-collision checked, each self pair is certified likewise, by its self-distance
    /// against the bound on its two links' relative motion (`pair_motion_bounds`).
    fn edge_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
        let full = self.motion_bound(a, b);
        if full <= 0.0 {
            // No ball moves: the edge is its free ends (a cap of 0 would certify nothing).
            return ca >= 0.0 && cb >= 0.0;
        }
        let (mut sa, mut sb) = (f64::INFINITY, f64::INFINITY);
        let p = self.problem;
        if p.self_collision {
            pair_motion_bounds(&p.geometry.self_pairs, &self.link_reach, a, b, &mut self.pair_bounds);
            // Pairs certified by their ends alone get a bound of 0: the midpoints skip them.
            let Some(ends) = self.self_ends(a, b) else { return false };
            (sa, sb) = ends;
        }
        let mut queue = std::mem::take(&mut self.intervals);
        let mut q = std::mem::take(&mut self.mid);
        queue.clear();
        q.resize(a.len(), 0.0);
        queue.push_back(Interval { t0: 0.0, t1: 1.0, c0: ca, c1: cb, s0: sa, s1: sb, depth: 0 });
        let mut free = true;
        while let Some(Interval { t0, t1, c0, c1, s0, s1, depth }) = queue.pop_front() {
            let len = t1 - t0;
            let obstacles_certified = c0 + c1 > full * len;
            let self_certified = s0 + s1 > len;
            if obstacles_certified && self_certified {
                continue;
            }
            if depth >= self.depth {
                free = false;
                break;
            }
            let tm = 0.5 * (t0 + t1);
            for (k, v) in q.iter_mut().enumerate() {
                *v = a[k] + tm * (b[k] - a[k]);
            }
            // A certified quantity needs no query: its lower bound at the midpoint (from either
            // end, less half the motion) certifies both halves. A clearance of the whole
            // interval's bound certifies both halves alone.
            let cm = if obstacles_certified {
                forward_kinematics_into(&self.problem.robot, &q, &mut self.frames);
                self.frames_q.clear();
                self.frames_q.extend_from_slice(&q);
                c0.max(c1) - 0.5 * full * len
            } else {
                self.clearance_below(&q, full * len, false)
            };
            if cm < 0.0 {
                free = false;
                break;
            }
            let sm = if self_certified {
                s0.max(s1) - 0.5 * len
            } else {
                self.self_clearance_here(midpoint_cap(s0, s1, len))
            };
            if sm < 0.0 {
                free = false;
                break;
            }
            queue.push_back(Interval { t0, t1: tm, c0, c1: cm, s0, s1: sm, depth: depth + 1 });
            queue.push_back(Interval { t0: tm, t1, c0: cm, c1, s0: sm, s1, depth: depth + 1 });
        }
        self.mid = q;
        self.intervals = queue;
        free
    }
}

/// A piece [t0, t1] of an edge a + t (b - a) still to certify, with the clearances at its
/// ends and its bisection depth.
#[derive(Debug, Clone, Copy)]
struct Interval {
    t0: f64,
    t1: f64,
    c0: f64,
    c1: f64,
    /// Self-clearances at the ends, in units of the edge's pair bounds (`self_clearance_scaled`).
    s0: f64,
    s1: f64,
    depth: u32,
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    clearance: Vec<f64>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64], clearance: f64) -> Tree {
        Tree { nodes: vec![root.to_vec()], clearance: vec![clearance], parent: vec![usize::MAX] }
    }
    fn nearest(&self, q: &[f64]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, n) in self.nodes.iter().enumerate() {
            let d: f64 = n.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
    fn path_to_root(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i].clone());
            i = self.parent[i];
        }
        out
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

/// The configuration at most `step` (largest joint difference) from `from` toward `to`.
fn steer(from: &[f64], to: &[f64], step: f64) -> (Vec<f64>, bool) {
    let span = from.iter().zip(to).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
    if span <= step {
        return (to.to_vec(), true);
    }
    let s = step / span;
    (from.iter().zip(to).map(|(a, b)| a + s * (b - a)).collect(), false)
}

fn extend(tree: &mut Tree, checker: &mut Checker, target: &[f64], step: f64) -> Extend {
    let near = tree.nearest(target);
    let (q, reached) = steer(&tree.nodes[near], target, step);
    let c = checker.clearance(&q);
    if c < 0.0 {
        return Extend::Trapped;
    }
    let from = tree.nodes[near].clone();
    if !checker.edge_free(&from, &q, tree.clearance[near], c) {
        return Extend::Trapped;
    }
    tree.nodes.push(q);
    tree.clearance.push(c);
    tree.parent.push(near);
    let i = tree.nodes.len() - 1;
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

fn connect(tree: &mut Tree, checker: &mut Checker, target: &[f64], step: f64, deadline: Instant) -> Extend {
    loop {
        match extend(tree, checker, target, step) {
            Extend::Advanced(_) if Instant::now() < deadline => continue,
            other => return other,
        }
    }
}

/// RRT-Connect from `start` to the configuration goal of `problem` over all joints, then
/// shortcuts that keep every edge certified and never raise the peak danger (the danger term
/// of `cost`, measured every `check_step` [rad] along each edge). Statuses: `Solved`,
/// `BudgetExhausted` (iterations or time; the path is then the start alone), and an error for
/// a start or goal in collision or a goal that is not a configuration.
pub fn plan_rrt_connect(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &SamplingSettings,
    check_step: f64,
    weights: &Weights,
) -> Result<PlanResult> {
    settings.validate()?;
    problem.validate()?;
    problem.robot.check_configuration(start, "start")?;
    let Goal::Configuration(goal) = &problem.goal else {
        return Err(Error::input("goal", "a position", "the sampling planner takes a configuration goal"));
    };
    let clock = Instant::now();
    let deadline = clock + Duration::from_secs_f64(settings.max_time);
    let mut checker = Checker::new(problem, settings.edge_depth);
    let cs = checker.clearance(start);
    if cs < 0.0 {
        return Err(Error::input("start", format!("{start:?}"), "the start configuration is in collision"));
    }
    let cg = checker.clearance(goal);
    if cg < 0.0 {
        return Err(Error::input("goal", format!("{goal:?}"), "the goal configuration is in collision"));
    }
    let robot = &problem.robot;
    let bounds: Vec<(f64, f64)> = robot
        .joints
        .iter()
        .map(|j| {
            (j.limits.lower.max(-8.0 * std::f64::consts::PI), j.limits.upper.min(8.0 * std::f64::consts::PI))
        })
        .collect();
    let mut rng = SplitMix64(settings.seed ^ 0x5AFE_B1A5);
    let mut trees = [Tree::new(start, cs), Tree::new(goal, cg)];
    let mut found: Option<Vec<Vec<f64>>> = None;
    let mut iterations = 0;
    // The straight motion first: free space is common.
    if checker.edge_free(start, goal, cs, cg) {
        found = Some(vec![start.to_vec(), goal.clone()]);
    }
    while found.is_none() && iterations < settings.max_expansions && Instant::now() < deadline {
        iterations += 1;
        let sample: Vec<f64> = bounds.iter().map(|(lo, hi)| lo + rng.unit() * (hi - lo)).collect();
        let a = if iterations % 2 == 1 { 0 } else { 1 };
        let [t0, t1] = &mut trees;
        let (ta, tb) = if a == 0 { (t0, t1) } else { (t1, t0) };
        let new = match extend(ta, &mut checker, &sample, settings.step) {
            Extend::Trapped => continue,
            Extend::Advanced(i) | Extend::Reached(i) => i,
        };
        let target = ta.nodes[new].clone();
        if let Extend::Reached(j) = connect(tb, &mut checker, &target, settings.step, deadline) {
            let mut from_a = ta.path_to_root(new);
            let from_b = tb.path_to_root(j);
            from_a.reverse();
            // from_a: root of ta .. new; from_b: the same node (reached) .. root of tb.
            from_a.extend(from_b.into_iter().skip(1));
            if a == 1 {
                from_a.reverse();
            }
            found = Some(from_a);
        }
    }
    let mut land = SceneLandscape::new(problem);
    let unit = Weights::new(1.0, 1.0, 1.0);
    let Some(mut path) = found else {
        let s = land.sample(start);
        let path = vec![start.to_vec()];
        return Ok(PlanResult {
            status: Status::BudgetExhausted,
            along_path: measure_path(&mut land, cost, &path, DENSE_STEP),
            path,
            waypoints: vec![Waypoint::new(cost, &unit, s)],
            stage2_index: None,
            expansions: iterations,
            evaluations: checker.checks + land.samples,
            nanoseconds: clock.elapsed().as_nanos() as u64,
        });
    };
    shortcut(&mut path, &mut checker, &mut land, cost, settings, check_step, &mut rng, deadline);
    if settings.improve_iterations > 0 {
        let mut local = Local { checker: &mut checker, land: &mut land, cost, weights, step: check_step };
        let budget = Budget { tries: settings.improve_iterations, until: deadline };
        local.improve(&mut path, settings.step, &bounds, &mut rng, budget);
    }
    let waypoints = path.iter().map(|q| Waypoint::new(cost, &unit, land.sample(q))).collect();
    let evaluations = checker.checks + land.samples;
    Ok(PlanResult {
        status: Status::Solved,
        along_path: measure_path(&mut land, cost, &path, DENSE_STEP),
        path,
        waypoints,
        stage2_index: None,
        expansions: iterations,
        evaluations,
        nanoseconds: clock.elapsed().as_nanos() as u64,
    })
}

/// The cost of a path that the anytime optimisation lowers: the integral over joint-space arc
/// length of the safe planner's J (eq. 11) less its goal term, plus W_G per unit length, i.e.
/// the integral of W_G + W_O f_O + W_D K DC, sampled every `step` [rad] (at the middle of each
/// piece). With the stage-1 weights (danger minimisation, Sec. 3) it trades length against
/// obstacle proximity and danger as the grid search's first stage does (ours).
pub fn path_objective(
    problem: &Problem,
    cost: &Cost,
    weights: &Weights,
    path: &[Vec<f64>],
    step: f64,
) -> f64 {
    let mut land = SceneLandscape::new(problem);
    path.windows(2).map(|w| edge_objective(&mut land, cost, weights, &w[0], &w[1], step)).sum()
}

fn edge_objective(
    land: &mut SceneLandscape,
    cost: &Cost,
    weights: &Weights,
    a: &[f64],
    b: &[f64],
    step: f64,
) -> f64 {
    let span = a.iter().zip(b).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max);
    let length = a.iter().zip(b).map(|(x, y)| (y - x) * (y - x)).sum::<f64>().sqrt();
    let n = ((span / step).ceil() as usize).max(1);
    let off_goal = Weights::new(0.0, weights.obstacle, weights.danger);
    let mut q = vec![0.0; a.len()];
    let mut total = 0.0;
    for k in 0..n {
        let t = (k as f64 + 0.5) / n as f64;
        for (i, v) in q.iter_mut().enumerate() {
            *v = a[i] + t * (b[i] - a[i]);
        }
        let terms = cost.terms(&land.sample(&q).measures);
        total += weights.goal + cost.total(&off_goal, &terms);
    }
    total * length / n as f64
}

/// The anytime optimisation's budget: trial moves counted, and the deadline of the whole plan.
#[derive(Debug, Clone, Copy)]
struct Budget {
    tries: usize,
    until: Instant,
}

/// The anytime optimisation: seeded random moves of one interior waypoint (and shortcuts),
/// each kept only when both new edges are certified free, the peak danger does not rise and
/// `path_objective` falls, so the path only improves and stays certified. A path-local
/// stochastic descent rather than RRT* or BIT*: it needs no rewiring of a 7-D tree (each
/// rewire an edge check) and is monotone, so it can stop at any time (ours).
struct Local<'l, 'a> {
    checker: &'l mut Checker<'a>,
    land: &'l mut SceneLandscape<'a>,
    cost: &'l Cost,
    weights: &'l Weights,
    step: f64,
}

impl Local<'_, '_> {
    fn edge(&mut self, a: &[f64], b: &[f64]) -> (f64, f64) {
        let j = edge_objective(self.land, self.cost, self.weights, a, b, self.step);
        (j, peak_danger(self.land, self.cost, a, b, self.step))
    }

    fn improve(
        &mut self,
        path: &mut Vec<Vec<f64>>,
        step: f64,
        bounds: &[(f64, f64)],
        rng: &mut SplitMix64,
        budget: Budget,
    ) {
        // Waypoints at most `step` apart, so that there is something to move: the pieces of a
        // certified free edge are free.
        let mut fine = vec![path[0].clone()];
        for w in path.windows(2) {
            let span = w[0].iter().zip(&w[1]).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max);
            let n = ((span / step).ceil() as usize).max(1);
            for k in 1..n {
                let t = k as f64 / n as f64;
                fine.push(w[0].iter().zip(&w[1]).map(|(x, y)| x + t * (y - x)).collect());
            }
            fine.push(w[1].clone());
        }
        *path = fine;
        let mut edges: Vec<(f64, f64)> = path.windows(2).map(|w| self.edge(&w[0], &w[1])).collect();
        let mut clear: Vec<f64> = path.iter().map(|q| self.checker.clearance(q)).collect();
        let mut sigma = 0.5 * step;
        let mut tries = 0usize;
        while tries < budget.tries && Instant::now() < budget.until && path.len() >= 3 {
            tries += 1;
            let peak = edges.iter().map(|e| e.1).fold(0.0, f64::max);
            let k = 1 + (rng.next_u64() % (path.len() as u64 - 2)) as usize;
            let moved: Vec<f64> = path[k]
                .iter()
                .zip(bounds)
                .map(|(v, (lo, hi))| (v + sigma * (2.0 * rng.unit() - 1.0)).clamp(*lo, *hi))
                .collect();
            let c = self.checker.clearance(&moved);
            if c >= 0.0
                && self.checker.edge_free(&path[k - 1].clone(), &moved, clear[k - 1], c)
                && self.checker.edge_free(&moved, &path[k + 1].clone(), c, clear[k + 1])
            {
                let e0 = self.edge(&path[k - 1].clone(), &moved);
                let e1 = self.edge(&moved, &path[k + 1].clone());
                if e0.1.max(e1.1) <= peak && e0.0 + e1.0 < edges[k - 1].0 + edges[k].0 {
                    path[k] = moved;
                    clear[k] = c;
                    (edges[k - 1], edges[k]) = (e0, e1);
                    continue;
                }
            }
            // Fewer accepted moves as the path settles: smaller ones.
            if tries % 50 == 0 {
                sigma = (0.7 * sigma).max(0.01 * step);
            }
        }
    }
}

/// Peak danger term along the straight motion a -> b, sampled every `step` [rad].
fn peak_danger(land: &mut SceneLandscape, cost: &Cost, a: &[f64], b: &[f64], step: f64) -> f64 {
    let span = a.iter().zip(b).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max);
    let n = ((span / step).ceil() as usize).max(1);
    (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
            cost.terms(&land.sample(&q).measures).danger
        })
        .fold(0.0, f64::max)
}

/// Seeded random shortcuts: (i, j) replaced by the straight edge when it is certified free
/// and its peak danger is at most the replaced stretch's. Without people (no danger) only
/// the edge check decides, and the danger is not measured. A pair that failed is not tried
/// again until the path changes (the check is deterministic), and the attempts end once every
/// pair of the path has failed.
#[allow(clippy::too_many_arguments)]
fn shortcut(
    path: &mut Vec<Vec<f64>>,
    checker: &mut Checker,
    land: &mut SceneLandscape,
    cost: &Cost,
    settings: &SamplingSettings,
    check_step: f64,
    rng: &mut SplitMix64,
    deadline: Instant,
) {
    let danger_matters = !checker.problem.environment.humans.is_empty();
    let mut clear: Vec<f64> = Vec::new();
    let mut failed = FailedPairs::default();
    for _ in 0..settings.shortcut_attempts {
        if clear.is_empty() && path.len() >= 3 {
            clear = path.iter().map(|q| checker.clearance(q)).collect();
        }
        let n = path.len();
        if n < 3 || failed.all(n) || Instant::now() >= deadline {
            return;
        }
        let i = (rng.next_u64() % n as u64) as usize;
        let j = (rng.next_u64() % n as u64) as usize;
        let (i, j) = (i.min(j), i.max(j));
        if j < i + 2 || failed.contains(n, i, j) {
            continue;
        }
        if !checker.edge_free(&path[i].clone(), &path[j].clone(), clear[i], clear[j]) {
            failed.insert(n, i, j);
            continue;
        }
        if danger_matters {
            let old = (i..j)
                .map(|k| peak_danger(land, cost, &path[k], &path[k + 1], check_step))
                .fold(0.0, f64::max);
            if peak_danger(land, cost, &path[i], &path[j], check_step) > old {
                failed.insert(n, i, j);
                continue;
            }
        }
        path.drain(i + 1..j);
        clear.drain(i + 1..j);
        failed.clear();
    }
}

/// The waypoint pairs (i, j), j >= i + 2, whose shortcut failed on the current path.
#[derive(Debug, Default)]
struct FailedPairs {
    /// Row-major over the path's n x n pairs; resized as the path shrinks.
    seen: Vec<bool>,
    count: usize,
}

impl FailedPairs {
    fn contains(&self, n: usize, i: usize, j: usize) -> bool {
        self.seen.get(i * n + j).copied().unwrap_or(false)
    }

    fn insert(&mut self, n: usize, i: usize, j: usize) {
        if self.seen.len() != n * n {
            self.seen = vec![false; n * n];
            self.count = 0;
        }
        if !self.seen[i * n + j] {
            self.seen[i * n + j] = true;
            self.count += 1;
        }
    }

    /// True when every pair of a path of `n` waypoints failed: (n - 1)(n - 2) / 2 of them.
    fn all(&self, n: usize) -> bool {
        self.seen.len() == n * n && self.count == (n - 1) * (n - 2) / 2
    }

    fn clear(&mut self) {
        self.seen.clear();
        self.count = 0;
    }
}
