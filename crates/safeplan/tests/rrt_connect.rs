//! RRT-Connect over all joints: the same seed gives the same path, every returned path is free
//! when checked by brute force over the finest balls every 0.01 rad, and the shortcuts never
//! raise the peak danger.

use std::sync::Arc;

use safeplan::cost::{Cost, DangerCriterion, DangerSettings, Weights};
use safeplan::geometry::{
    robot_distance_brute_force, DistanceScratch, Environment, Excluded, Human, HumanRegion, Obstacle,
    RobotGeometry, Shape, TreeSettings,
};
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{rpy, Pose};
use safeplan::planning::{
    max_inertia, path_objective, plan_rrt_connect, Goal, Problem, SamplingSettings, Status,
};
use safeplan::robot::builtin::puma560;

/// Stage-1 weights of Table 2 (W_G, W_O, W_D).
const STAGE1: Weights = Weights::new(0.1, 0.2, 0.7);
const START: [f64; 6] = [-1.2, -0.4, 0.3, 0.0, 0.4, 0.0];
const GOAL: [f64; 6] = [1.3, -0.6, 0.6, 0.5, -0.3, 0.2];

fn problem(with_person: bool) -> Problem {
    let robot = Arc::new(puma560().unwrap());
    let settings = TreeSettings::default();
    let geometry = Arc::new(RobotGeometry::from_robot(&robot, &settings).unwrap());
    let pillar = Shape::Cylinder {
        pose: Pose::new(rpy(0.0, 0.0, 0.0), [0.7, 0.0, 0.0]),
        radius: 0.08,
        half_height: 0.6,
    };
    let shelf = Shape::Cuboid {
        pose: Pose::new(rpy(0.0, 0.0, 0.4), [0.5, 0.0, 0.35]),
        half_extents: [0.2, 0.5, 0.02],
    };
    let obstacles = vec![
        Obstacle::from_shapes("pillar", &[pillar], &settings).unwrap(),
        Obstacle::from_shapes("shelf", &[shelf], &settings).unwrap(),
    ];
    let humans = if with_person {
        let torso = Shape::Capsule { a: [-0.2, 0.9, -0.2], b: [-0.2, 0.9, 0.3], radius: 0.16 };
        vec![Human {
            name: "person".into(),
            regions: vec![HumanRegion::from_shapes("torso", &[torso], &settings).unwrap()],
            com: [-0.2, 0.9, 0.0],
            points: Vec::new(),
        }]
    } else {
        Vec::new()
    };
    let environment = Arc::new(Environment::new(obstacles, humans).unwrap());
    Problem {
        robot,
        geometry,
        environment,
        excluded: Excluded::none(),
        goal: Goal::Configuration(GOAL.to_vec()),
        goal_tolerance: 0.05,
        active_joints: 6,
        posture: None,
        self_collision: false,
        clearance_margin: 0.0,
        floor: None,
    }
}

fn cost(problem: &Problem) -> Cost {
    Cost {
        danger: DangerSettings {
            criterion: DangerCriterion::Product { max_inertia: max_inertia(&problem.robot, 2_000) },
            min_distance: 0.3,
            max_distance: 1.5,
        },
        danger_scale: 30.0,
        ..Default::default()
    }
}

fn dense(path: &[Vec<f64>], step: f64) -> Vec<Vec<f64>> {
    let mut out = vec![path[0].clone()];
    for w in path.windows(2) {
        let span = w[0].iter().zip(&w[1]).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
        let n = ((span / step).ceil() as usize).max(1);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            out.push(w[0].iter().zip(&w[1]).map(|(a, b)| a + t * (b - a)).collect());
        }
    }
    out
}

#[test]
fn the_same_seed_gives_the_same_free_path() {
    let p = problem(false);
    let c = cost(&p);
    let settings = SamplingSettings { seed: 11, ..Default::default() };
    let a = plan_rrt_connect(&p, &START, &c, &settings, 0.025, &STAGE1).unwrap();
    let b = plan_rrt_connect(&p, &START, &c, &settings, 0.025, &STAGE1).unwrap();
    assert_eq!(a.status, Status::Solved);
    assert_eq!(a.path, b.path);
    assert_eq!(a.path.first().unwrap().as_slice(), START);
    assert_eq!(a.path.last().unwrap().as_slice(), GOAL);
    assert_eq!(a.waypoints.len(), a.path.len());
    let mut scratch = DistanceScratch::new(&p.geometry);
    for seed in [11, 12, 13] {
        let r = plan_rrt_connect(
            &p,
            &START,
            &c,
            &SamplingSettings { seed, ..Default::default() },
            0.025,
            &STAGE1,
        )
        .unwrap();
        assert_eq!(r.status, Status::Solved, "seed {seed}");
        for q in dense(&r.path, 0.01) {
            let frames = forward_kinematics(&p.robot, &q).unwrap();
            let d = robot_distance_brute_force(
                &p.geometry,
                &frames.links[1..],
                &p.environment,
                &p.excluded,
                &mut scratch,
            );
            assert!(!d.collision, "seed {seed}: {q:?}");
        }
    }
}

#[test]
fn shortcuts_never_raise_the_peak_danger() {
    let p = problem(true);
    let c = cost(&p);
    let peak = |path: &[Vec<f64>]| {
        let qs: Vec<f64> = dense(path, 0.025).into_iter().flatten().collect();
        safeplan::planning::evaluate(&p, &qs, &c).unwrap().iter().map(|w| w.terms.danger).fold(0.0, f64::max)
    };
    for seed in [1, 2, 3] {
        let raw = SamplingSettings { seed, shortcut_attempts: 0, ..Default::default() };
        let cut = SamplingSettings { seed, ..Default::default() };
        let a = plan_rrt_connect(&p, &START, &c, &raw, 0.025, &STAGE1).unwrap();
        let b = plan_rrt_connect(&p, &START, &c, &cut, 0.025, &STAGE1).unwrap();
        assert_eq!((a.status, b.status), (Status::Solved, Status::Solved));
        assert!(b.path.len() <= a.path.len());
        assert!(peak(&b.path) <= peak(&a.path) + 1e-9, "seed {seed}");
    }
}

#[test]
fn bad_settings_and_a_position_goal_are_errors() {
    let mut p = problem(false);
    let c = cost(&p);
    let bad = SamplingSettings { step: -1.0, ..Default::default() };
    assert!(plan_rrt_connect(&p, &START, &c, &bad, 0.025, &STAGE1).is_err());
    p.goal = Goal::Position([0.4, 0.2, 0.3]);
    assert!(plan_rrt_connect(&p, &START, &c, &SamplingSettings::default(), 0.025, &STAGE1).is_err());
}

#[test]
fn the_anytime_optimisation_lowers_the_cost_and_keeps_the_path_free_and_no_more_dangerous() {
    let p = problem(true);
    let c = cost(&p);
    let peak = |path: &[Vec<f64>]| {
        let qs: Vec<f64> = dense(path, 0.025).into_iter().flatten().collect();
        safeplan::planning::evaluate(&p, &qs, &c).unwrap().iter().map(|w| w.terms.danger).fold(0.0, f64::max)
    };
    let mut scratch = DistanceScratch::new(&p.geometry);
    for seed in [5, 6] {
        let plain = SamplingSettings { seed, ..Default::default() };
        let better = SamplingSettings { seed, improve_iterations: 300, max_time: 60.0, ..Default::default() };
        let a = plan_rrt_connect(&p, &START, &c, &plain, 0.025, &STAGE1).unwrap();
        let b = plan_rrt_connect(&p, &START, &c, &better, 0.025, &STAGE1).unwrap();
        assert_eq!(b.status, Status::Solved);
        // A counted budget: the same seed gives the same optimised path.
        let again = plan_rrt_connect(&p, &START, &c, &better, 0.025, &STAGE1).unwrap();
        assert_eq!(again.path, b.path, "seed {seed}");
        let (ja, jb) = (
            path_objective(&p, &c, &STAGE1, &a.path, 0.025),
            path_objective(&p, &c, &STAGE1, &b.path, 0.025),
        );
        assert!(jb < ja, "seed {seed}: {jb} vs {ja}");
        assert!(peak(&b.path) <= peak(&a.path) + 1e-9, "seed {seed}");
        assert_eq!(b.path.last().unwrap().as_slice(), GOAL);
        for q in dense(&b.path, 0.01) {
            let frames = forward_kinematics(&p.robot, &q).unwrap();
            let d = robot_distance_brute_force(
                &p.geometry,
                &frames.links[1..],
                &p.environment,
                &p.excluded,
                &mut scratch,
            );
            assert!(!d.collision, "seed {seed}: {q:?}");
        }
    }
}
