//! Self-collision certified along edges, not only at their samples: a planar arm whose last
//! link passes through its first between two free samples one grid step apart is refused by
//! the grid search's edge check and never returned by RRT-Connect, and seeded random edges
//! the certified check accepts are free of self-collision when checked by brute force every
//! 0.001 rad.

mod common;

use std::sync::Arc;

use common::Rng;
use safeplan::cost::{Cost, Weights};
use safeplan::geometry::{
    self_distance_brute_force, Environment, Excluded, RobotGeometry, Shape, TreeSettings,
};
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{Pose, IDENTITY};
use safeplan::planning::{
    plan_rrt_connect, Goal, Landscape, Problem, SamplingSettings, SceneLandscape, Status,
};
use safeplan::robot::{Joint, JointKind, JointLimits, Link, Robot, RobotOptions};

/// Radius of the links' capsules [m].
const RADIUS: f64 = 0.005;
/// Link 2 folded back along link 1, its tip 0.005 m short of link 0's end: rotating joint 2
/// from pi - 0.05 to pi + 0.05 (one grid step of 0.1 rad) sweeps the tip through link 0's end
/// cap, while at both ends the tip is 0.0225 m beside it.
const FOLD_A: [f64; 3] = [0.0, 0.0, std::f64::consts::PI - 0.05];
const FOLD_B: [f64; 3] = [0.0, 0.0, std::f64::consts::PI + 0.05];

/// A planar arm, all three joints about z: link 0 1 m along x, link 1 0.445 m, link 2 0.45 m,
/// capsules of `RADIUS`. The only checked pair is (0, 2).
fn planar_arm() -> Robot {
    let limits =
        JointLimits { lower: -3.3, upper: 3.3, max_velocity: 1.0, max_acceleration: 1.0, max_jerk: 1.0 };
    let lengths = [1.0, 0.445, 0.45];
    let joints = (0..3)
        .map(|i| Joint {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            pre: Pose::new(IDENTITY, [if i == 0 { 0.0 } else { lengths[i - 1] }, 0.0, 0.0]),
            axis: [0.0, 0.0, 1.0],
            post: Pose::IDENTITY,
            offset: 0.0,
            limits,
        })
        .collect();
    let links = (0..3)
        .map(|i| Link {
            name: format!("l{i}"),
            mass: 1.0,
            com: [0.5 * lengths[i], 0.0, 0.0],
            inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
            collision: vec![Shape::Capsule { a: [0.0; 3], b: [lengths[i], 0.0, 0.0], radius: RADIUS }],
        })
        .collect();
    Robot::new("planar", joints, links, RobotOptions::default()).unwrap()
}

fn problem(robot: Robot, goal: &[f64], self_collision: bool) -> Problem {
    let geometry = Arc::new(RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap());
    Problem {
        active_joints: robot.dof(),
        robot: Arc::new(robot),
        geometry,
        environment: Arc::new(Environment::new(Vec::new(), Vec::new()).unwrap()),
        excluded: Excluded::none(),
        goal: Goal::Configuration(goal.to_vec()),
        goal_tolerance: 0.05,
        posture: None,
        self_collision,
        clearance_margin: 0.0,
        floor: None,
    }
}

fn self_collides_at(p: &Problem, q: &[f64]) -> bool {
    let frames = forward_kinematics(&p.robot, q).unwrap();
    self_distance_brute_force(&p.geometry, &frames.links[1..]).collision
}

/// True when a configuration every `step` (max-norm) along a -> b self-collides.
fn dense_self_collision(p: &Problem, a: &[f64], b: &[f64], step: f64) -> bool {
    let span = a.iter().zip(b).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max);
    let n = ((span / step).ceil() as usize).max(1);
    (0..=n).any(|k| {
        let t = k as f64 / n as f64;
        let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
        self_collides_at(p, &q)
    })
}

#[test]
fn a_grid_edge_whose_links_pass_through_each_other_is_refused() {
    let p = problem(planar_arm(), &FOLD_B, true);
    assert_eq!(p.geometry.self_pairs, vec![(0, 2)]);
    let mut land = SceneLandscape::new(&p);
    let (sa, sb) = (land.sample(&FOLD_A), land.sample(&FOLD_B));
    assert!(!sa.collision && !sb.collision, "both samples are free");
    assert!(!self_collides_at(&p, &FOLD_A) && !self_collides_at(&p, &FOLD_B));
    assert!(dense_self_collision(&p, &FOLD_A, &FOLD_B, 0.001), "the links cross mid-edge");
    let (ca, cb) = (sa.measures.obstacle_distance, sb.measures.obstacle_distance);
    assert!(!land.edge_is_free(&FOLD_A, &FOLD_B, ca, cb));
    assert!(!land.edge_is_free(&FOLD_B, &FOLD_A, cb, ca));
    // Checked at its samples only (self-collision off), the same edge is accepted: no obstacle.
    let off = problem(planar_arm(), &FOLD_B, false);
    let mut land = SceneLandscape::new(&off);
    assert!(land.edge_is_free(&FOLD_A, &FOLD_B, ca, cb));
    // A nearby edge that stays on one side of link 0 is certified.
    let side = [0.0, 0.0, std::f64::consts::PI - 0.15];
    let mut land = SceneLandscape::new(&p);
    let s = land.sample(&side);
    assert!(land.edge_is_free(&side, &FOLD_A, s.measures.obstacle_distance, ca));
}

#[test]
fn rrt_connect_never_returns_an_edge_through_the_fold() {
    let weights = Weights::new(0.1, 0.2, 0.7);
    // Every motion from FOLD_A to FOLD_B crosses q2 = pi, where link 2's tip is 0.005 m from
    // joint 1, inside link 0's end cap, whatever q0 and q1: there is no free path, and the
    // direct edge (free samples at both ends) is the one the search tries first.
    let p = problem(planar_arm(), &FOLD_B, true);
    let settings = SamplingSettings { seed: 5, max_expansions: 2_000, ..Default::default() };
    let r = plan_rrt_connect(&p, &FOLD_A, &Cost::default(), &settings, 0.025, &weights).unwrap();
    assert_ne!(r.status, Status::Solved, "{:?}", r.path);
    // Between seeded folded configurations that are connected, every returned edge (search,
    // shortcuts) is free when checked every 0.001 rad.
    let mut rng = Rng(8);
    let mut solved = 0;
    for seed in 0..6 {
        let start = [rng.uniform(-0.3, 0.3), rng.uniform(-0.6, 0.6), rng.uniform(2.2, 3.0)];
        let goal = [rng.uniform(-0.3, 0.3), rng.uniform(-0.6, 0.6), rng.uniform(2.2, 3.0)];
        let p = problem(planar_arm(), &goal, true);
        if self_collides_at(&p, &start) || self_collides_at(&p, &goal) {
            continue;
        }
        let settings = SamplingSettings { seed, max_expansions: 5_000, ..Default::default() };
        let r = plan_rrt_connect(&p, &start, &Cost::default(), &settings, 0.025, &weights).unwrap();
        if r.status != Status::Solved {
            continue;
        }
        solved += 1;
        for w in r.path.windows(2) {
            assert!(!dense_self_collision(&p, &w[0], &w[1], 0.001), "{:?} -> {:?}", w[0], w[1]);
        }
    }
    assert!(solved >= 3, "{solved} solved");
}

#[test]
fn certified_edges_are_free_when_checked_every_millirad() {
    let p = problem(planar_arm(), &FOLD_B, true);
    let mut land = SceneLandscape::new(&p);
    let mut rng = Rng(12);
    let (mut accepted, mut refused_colliding) = (0, 0);
    for _ in 0..150 {
        // Folded configurations, where link 2 is near link 0, and steps up to 0.3 rad.
        let a = [rng.uniform(-0.3, 0.3), rng.uniform(-0.5, 0.5), rng.uniform(2.6, 3.3)];
        let b: Vec<f64> = a.iter().map(|v| (v + rng.uniform(-0.3, 0.3)).clamp(-3.3, 3.3)).collect();
        let (sa, sb) = (land.sample(&a), land.sample(&b));
        if sa.collision || sb.collision {
            continue;
        }
        let free = land.edge_is_free(&a, &b, sa.measures.obstacle_distance, sb.measures.obstacle_distance);
        let colliding = dense_self_collision(&p, &a, &b, 0.001);
        if free {
            assert!(!colliding, "accepted edge {a:?} -> {b:?} self-collides");
            accepted += 1;
        } else if colliding {
            refused_colliding += 1;
        }
    }
    assert!(accepted >= 20 && refused_colliding >= 5, "{accepted} accepted, {refused_colliding} refused");
}

#[test]
fn the_scaled_self_clearance_is_the_self_distance_over_the_scale() {
    use safeplan::geometry::{self_clearance_scaled, DistanceScratch};
    let mut rng = Rng(3);
    let (mut free, mut colliding) = (0, 0);
    // The PUMA at random, and the planar arm folded (link 2 near link 0).
    for k in 0..400 {
        let robot = if k % 2 == 0 { safeplan::robot::builtin::puma560().unwrap() } else { planar_arm() };
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
        assert!(!geometry.self_pairs.is_empty());
        let mut scratch = DistanceScratch::new(&geometry);
        let q =
            if k % 2 == 0 { rng.q(&robot) } else { vec![0.0, rng.uniform(-0.5, 0.5), rng.uniform(2.9, 3.3)] };
        let frames = forward_kinematics(&robot, &q).unwrap();
        let links = &frames.links[1..];
        let slow = self_distance_brute_force(&geometry, links);
        let ones = vec![1.0; geometry.self_pairs.len()];
        let twos = vec![2.0; geometry.self_pairs.len()];
        let s1 = self_clearance_scaled(&geometry, links, &ones, f64::INFINITY, &mut scratch);
        let s2 = self_clearance_scaled(&geometry, links, &twos, f64::INFINITY, &mut scratch);
        let capped = self_clearance_scaled(&geometry, links, &ones, 0.05, &mut scratch);
        if slow.collision {
            colliding += 1;
            assert!(s1 < 0.0 && s2 < 0.0 && capped < 0.0);
        } else {
            free += 1;
            assert!((s1 - slow.distance).abs() < 1e-12, "{s1} vs {}", slow.distance);
            assert!((s2 - 0.5 * slow.distance).abs() < 1e-12);
            assert!((capped - slow.distance.min(0.05)).abs() < 1e-12);
        }
        // Pairs of scale 0 are skipped: nothing is left to bound.
        let zeros = vec![0.0; geometry.self_pairs.len()];
        assert_eq!(self_clearance_scaled(&geometry, links, &zeros, 1.0, &mut scratch), 1.0);
    }
    assert!(free > 20 && colliding > 5, "{free} free, {colliding} colliding");
}
