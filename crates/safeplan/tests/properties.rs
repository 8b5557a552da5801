//! Property tests (proptest) of the invariants users rely on: the hierarchical distance equals
//! brute force, trajectories stay within their limits, and planned paths are collision-free
//! when checked densely. Seeded (the same cases on every run); the case count is a knob:
//! SAFEPLAN_PROPERTY_CASES (default 32; planning runs a quarter of it).

use std::sync::Arc;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use safeplan::cost::Cost;
use safeplan::geometry::*;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{rpy, Pose, Vec3};
use safeplan::planning::{plan_best_first, Goal, PlannerSettings, Problem, SmoothingSettings};
use safeplan::robot::{builtin, Robot};
use safeplan::trajectory::{time_path, KinematicLimits, TrajectorySettings};

/// Seed of every property (issue 16).
const SEED: u64 = 16;
/// Largest joint step between two dense checks of a planned path [rad] (issue 16).
const DENSE_STEP: f64 = 0.01;
/// Sampling period of the dense trajectory check [s].
const DENSE_PERIOD: f64 = 1e-3;
/// Relative slack on the limits in the dense trajectory check.
const LIMIT_SLACK: f64 = 1e-6;

fn config(divisor: u32) -> Config {
    let cases = std::env::var("SAFEPLAN_PROPERTY_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(32);
    Config {
        cases: (cases / divisor).max(1),
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    }
}

fn robots() -> [Robot; 3] {
    [builtin::planar3().unwrap(), builtin::puma560().unwrap(), builtin::crs_a465().unwrap()]
}

/// `tests/data/merged_arm.urdf`: moving links with URDF links merged into them, each a part
/// an allowed contact may name.
fn merged_arm() -> Robot {
    use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
    let urdf = include_str!("../../../tests/data/merged_arm.urdf");
    let options = safeplan::robot::RobotOptions { gross_joints: 3, ..Default::default() };
    from_urdf(urdf, "base", "hand", UrdfDefaults::default(), options).unwrap()
}

/// The link names an allowed contact may give: a URDF robot's `<link>` names, else its links.
fn contact_names(robot: &Robot) -> Vec<String> {
    if robot.urdf_links.is_empty() {
        robot.links.iter().map(|l| l.name.clone()).collect()
    } else {
        robot.urdf_links.iter().map(|(n, _)| n.clone()).collect()
    }
}

/// Lets the (obstacle, name) pairs that `mask` marks touch (obstacle by obstacle, name by
/// name, `mask` read cyclically).
fn allow(env: &mut Environment, robot: &Robot, mask: &[bool]) {
    let names = contact_names(robot);
    let pairs =
        (0..env.obstacles.len()).flat_map(|o| names.iter().map(move |n| (format!("o{o}"), n.clone())));
    let contacts: Vec<_> = pairs.zip(mask.iter().cycle()).filter(|(_, &m)| m).map(|(p, _)| p).collect();
    env.allow_contacts(robot, &contacts, "allowed_contacts").unwrap();
}

fn point(half: f64) -> impl Strategy<Value = Vec3> {
    [-half..half, -half..half, -half..half]
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (point(1.0), 0.02..0.3).prop_map(|(center, radius)| Shape::Sphere { center, radius }),
        (point(1.0), point(0.4), 0.02..0.15).prop_map(|(a, d, radius)| Shape::Capsule {
            a,
            b: safeplan::math::add(a, d),
            radius
        }),
        (point(1.0), point(3.0), [0.01..0.4, 0.01..0.4, 0.01..0.4]).prop_map(|(c, r, half_extents)| {
            Shape::Cuboid { pose: Pose::new(rpy(r[0], r[1], r[2]), c), half_extents }
        }),
    ]
}

/// A configuration as fractions of each joint's range (continuous joints: of one turn).
fn within_limits(robot: &Robot, fractions: &[f64]) -> Vec<f64> {
    let turn = std::f64::consts::TAU;
    robot
        .joints
        .iter()
        .zip(fractions)
        .map(|(j, f)| {
            let (lo, hi) = (j.limits.lower.max(-turn), j.limits.upper.min(turn));
            lo + f * (hi - lo)
        })
        .collect()
}

fn environment(shapes: &[Shape], settings: &TreeSettings) -> Environment {
    let obstacles = shapes
        .iter()
        .enumerate()
        .map(|(i, s)| Obstacle::from_shapes(format!("o{i}"), std::slice::from_ref(s), settings).unwrap())
        .collect();
    Environment::new(obstacles, vec![]).unwrap()
}

proptest! {
    #![proptest_config(config(1))]

    #[test]
    fn distance_equals_brute_force_and_the_collision_flags_agree(
        robot in 0..4usize,
        levels in 1..=5usize,
        shapes in prop::collection::vec(shape(), 0..4),
        fractions in prop::collection::vec(0.0..=1.0f64, 6),
        masked in any::<bool>(),
        mask in prop::collection::vec(prop::bool::weighted(0.3), 1..40),
    ) {
        let robot = &if robot < 3 { robots()[robot].clone() } else { merged_arm() };
        let settings = TreeSettings { levels, ..TreeSettings::default() };
        let geometry = RobotGeometry::from_robot(robot, &settings).unwrap();
        let mut env = environment(&shapes, &settings);
        if masked {
            allow(&mut env, robot, &mask);
        }
        let frames = forward_kinematics(robot, &within_limits(robot, &fractions)).unwrap();
        let links = &frames.links[1..];
        let mut scratch = DistanceScratch::new(&geometry);
        let fast = robot_distance(&geometry, links, &env, &Excluded::none(), &mut scratch);
        let slow = robot_distance_brute_force(&geometry, links, &env, &Excluded::none(), &mut scratch);
        prop_assert_eq!(fast.collision, slow.collision, "{:?} vs {:?}", fast, slow);
        prop_assert!(
            fast.distance == slow.distance || (fast.distance - slow.distance).abs() <= 1e-12,
            "{:?} vs {:?}", fast, slow
        );
        let fast = self_distance(&geometry, links, &mut scratch);
        let slow = self_distance_brute_force(&geometry, links);
        prop_assert_eq!(fast.collision, slow.collision);
        prop_assert!((fast.distance - slow.distance).abs() <= 1e-12, "{:?} vs {:?}", fast, slow);
    }

    #[test]
    fn trajectories_stay_within_their_velocity_acceleration_and_jerk_limits(
        dof in 1..=4usize,
        points in prop::collection::vec(-2.0..2.0f64, 8..=24),
        velocity in prop::collection::vec(0.5..4.0f64, 4),
        acceleration in prop::collection::vec(1.0..15.0f64, 4),
        jerk in prop::collection::vec(10.0..200.0f64, 4),
        speed in 0.05..=1.0f64,
        tolerance in prop_oneof![Just(0.0), 0.0..0.2f64],
    ) {
        let n = points.len() / dof;
        let path = &points[..n * dof];
        let limits = KinematicLimits {
            max_velocity: velocity[..dof].to_vec(),
            max_acceleration: acceleration[..dof].to_vec(),
            max_jerk: jerk[..dof].to_vec(),
        };
        let settings = TrajectorySettings { tolerance, ..TrajectorySettings::default() };
        let trajectory = time_path(path, dof, &limits, speed, &settings).unwrap();
        let s = trajectory.sample(Some(DENSE_PERIOD)).unwrap();
        for (i, _) in s.t.iter().enumerate() {
            for j in 0..dof {
                let k = i * dof + j;
                let slack = 1.0 + LIMIT_SLACK;
                prop_assert!(s.qd[k].abs() <= limits.max_velocity[j] * speed * slack, "t {} joint {}", s.t[i], j);
                prop_assert!(s.qdd[k].abs() <= limits.max_acceleration[j] * speed.powi(2) * slack);
                prop_assert!(s.qddd[k].abs() <= limits.max_jerk[j] * speed.powi(3) * slack);
            }
        }
    }
}

/// Every `DENSE_STEP` along each straight move of `path`, brute force finds no collision.
fn first_dense_collision(problem: &Problem, path: &[Vec<f64>]) -> Option<Vec<f64>> {
    let (robot, geometry, env) = (&problem.robot, &problem.geometry, &problem.environment);
    let mut scratch = DistanceScratch::new(geometry);
    for pair in path.windows(2) {
        let span = pair[0].iter().zip(&pair[1]).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
        let steps = (span / DENSE_STEP).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let q: Vec<f64> = pair[0].iter().zip(&pair[1]).map(|(a, b)| a + t * (b - a)).collect();
            let frames = forward_kinematics(robot, &q).unwrap();
            let d = robot_distance_brute_force(
                geometry,
                &frames.links[1..],
                env,
                &problem.excluded,
                &mut scratch,
            );
            let s =
                problem.self_collision && self_distance_brute_force(geometry, &frames.links[1..]).collision;
            if d.collision || s {
                return Some(q);
            }
        }
    }
    None
}

proptest! {
    #![proptest_config(config(4))]

    #[test]
    fn planned_paths_are_collision_free_when_checked_densely(
        shapes in prop::collection::vec(shape(), 1..4),
        goal in point(1.0),
        start in prop::collection::vec(0.0..=1.0f64, 3),
        smooth in any::<bool>(),
    ) {
        let robot = Arc::new(builtin::planar3().unwrap());
        let settings = TreeSettings::default();
        let geometry = Arc::new(RobotGeometry::from_robot(&robot, &settings).unwrap());
        let problem = Problem {
            robot: Arc::clone(&robot),
            geometry,
            environment: Arc::new(environment(&shapes, &settings)),
            excluded: Excluded::none(),
            goal: Goal::Position([goal[0], goal[1], 0.0]),
            goal_tolerance: 0.05,
            active_joints: 3,
            posture: None,
            self_collision: true,
            clearance_margin: 0.0,
            floor: None,
        };
        let start = within_limits(&robot, &start);
        let planner = PlannerSettings { max_expansions: 3000, ..PlannerSettings::default() };
        let smoothing = smooth.then(SmoothingSettings::default);
        // A start in collision is refused cleanly; nothing to check then.
        let Ok(r) = plan_best_first(&problem, &start, &Cost::default(), &planner, smoothing.as_ref())
        else { return Ok(()) };
        let hit = first_dense_collision(&problem, &r.path);
        prop_assert!(hit.is_none(), "{:?}: the path collides at {:?}", r.status, hit);
    }
}
