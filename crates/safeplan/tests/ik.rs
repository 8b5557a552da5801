//! Inverse kinematics on seeded random configurations (the count is a knob:
//! SAFEPLAN_IK_CASES): the closed form returns the configuration a pose came from, covers what
//! the numeric solver finds, and refuses bad goals by name.

mod common;

use common::Rng;
use safeplan::ik::{closed_form_applies, solve_all, solve_numeric, spherical_wrist, IkGoal, IkSettings};
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{axis_angle, mat_mul, mat_vec, rpy, transpose, Mat3, Pose};
use safeplan::robot::builtin::{crs_a465, puma560};
use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
use safeplan::robot::{InertiaMeasure, JointKind, JointLimits, Robot, RobotOptions};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn cases() -> usize {
    common::cases("SAFEPLAN_IK_CASES", 200)
}

fn random_q(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    robot.joints.iter().map(|j| rng.uniform(j.limits.lower.max(-PI), j.limits.upper.min(PI))).collect()
}

fn same(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).rem_euclid(TAU);
        d.min(TAU - d) <= tol
    })
}

fn pose_goal(robot: &Robot, q: &[f64]) -> IkGoal {
    let f = forward_kinematics(robot, q).unwrap();
    IkGoal { position: f.tool.translation, orientation: Some(f.tool.rotation) }
}

fn assert_reaches(robot: &Robot, goal: &IkGoal, q: &[f64]) {
    let f = forward_kinematics(robot, q).unwrap();
    let p = safeplan::math::distance(f.tool.translation, goal.position);
    assert!(p < 1e-9, "{}: position off by {p} at {q:?}", robot.name);
    if let Some(r) = goal.orientation {
        let e =
            safeplan::math::norm(safeplan::math::rotation_log(&mat_mul(&r, &transpose(&f.tool.rotation))));
        assert!(e < 1e-9, "{}: orientation off by {e} at {q:?}", robot.name);
    }
    assert!(robot.within_limits(q), "{}: {q:?} outside the limits", robot.name);
}

fn wide(robot: Robot) -> Robot {
    let limits: Vec<_> =
        robot.joints.iter().map(|j| JointLimits { lower: -PI, upper: PI, ..j.limits }).collect();
    robot.with_limits(&limits).unwrap()
}

/// Craig's PUMA 560 (modified DH, Craig 1986, ch. 3) with a 0.1 m tool along z: a user's arm,
/// typed here, with a spherical wrist the engine must find by geometry.
fn craig_puma() -> Robot {
    let table = [
        (0.0, 0.0, 0.0),
        (0.0, -FRAC_PI_2, 0.0),
        (0.4318, 0.0, 0.15005),
        (0.0203, -FRAC_PI_2, 0.4318),
        (0.0, FRAC_PI_2, 0.0),
        (0.0, -FRAC_PI_2, 0.0),
    ];
    let rows = dh_rows(&table);
    let options = RobotOptions {
        inertia_measure: InertiaMeasure::Sagittal { frame: 1, axis: [0.0, 0.0, 1.0] },
        gross_joints: 3,
        tool: Pose::from_translation([0.0, 0.0, 0.1]),
        home: None,
        allow_massless: false,
        allow_lumped_inertia: false,
    };
    from_dh("craig_puma", DhConvention::Modified, &rows, options).unwrap()
}

/// Revolute rows of (a, alpha, d), each link a 1 kg point-like body, limits +-pi.
fn dh_rows(table: &[(f64, f64, f64)]) -> Vec<DhRow> {
    table
        .iter()
        .map(|&(a, alpha, d)| DhRow {
            a,
            alpha,
            d,
            theta: 0.0,
            kind: JointKind::Revolute,
            mass: 1.0,
            com: [0.0; 3],
            inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
            limits: JointLimits {
                lower: -PI,
                upper: PI,
                max_velocity: 1.0,
                max_acceleration: 1.0,
                max_jerk: 1.0,
            },
            collision: Vec::new(),
        })
        .collect()
}

/// An arm with a shoulder offset (standard DH, roughly a KUKA KR 16's geometry, ours): axes
/// 1 and 2 are skew, 0.26 m apart, so joint 2 is not eliminated in one step and the elbow
/// comes from a degree-4 trigonometric polynomial.
fn offset_shoulder() -> Robot {
    let table = [
        (0.26, -FRAC_PI_2, 0.675),
        (0.68, 0.0, 0.0),
        (0.035, -FRAC_PI_2, 0.0),
        (0.0, FRAC_PI_2, 0.67),
        (0.0, -FRAC_PI_2, 0.0),
        (0.0, 0.0, 0.158),
    ];
    let rows = dh_rows(&table);
    let options = RobotOptions {
        inertia_measure: InertiaMeasure::Sagittal { frame: 1, axis: [0.0, 0.0, 1.0] },
        gross_joints: 3,
        tool: Pose::IDENTITY,
        home: None,
        allow_massless: false,
        allow_lumped_inertia: false,
    };
    from_dh("offset_shoulder", DhConvention::Standard, &rows, options).unwrap()
}

/// The PUMA560 with each joint's frame turned so that its axis is not z (as a URDF may give
/// it): the same arm, so the same solutions, reached through the axis folding.
fn tilted_puma() -> Robot {
    let mut robot = wide(puma560().unwrap());
    for (i, j) in robot.joints.iter_mut().enumerate() {
        let d: Mat3 = rpy(0.3 * i as f64 + 0.1, -0.2, 0.7);
        // pre Rz post = (pre D^T) rot(D e_z) (D post).
        j.pre = j.pre.compose(&Pose::from_rotation(transpose(&d)));
        j.axis = mat_vec(&d, [0.0, 0.0, 1.0]);
        j.post = Pose::from_rotation(d).compose(&j.post);
    }
    Robot::new(
        "tilted_puma",
        robot.joints.clone(),
        robot.links.clone(),
        RobotOptions {
            inertia_measure: robot.inertia_measure,
            gross_joints: 3,
            tool: robot.tool,
            home: Some(robot.home.clone()),
            allow_massless: true,
            allow_lumped_inertia: true,
        },
    )
    .unwrap()
}

fn arms() -> Vec<Robot> {
    vec![
        puma560().unwrap(),
        crs_a465().unwrap(),
        wide(puma560().unwrap()),
        craig_puma(),
        tilted_puma(),
        offset_shoulder(),
    ]
}

#[test]
fn every_arm_here_has_a_spherical_wrist_and_the_closed_form() {
    for robot in arms() {
        assert!(spherical_wrist(&robot).is_some(), "{}", robot.name);
        assert!(closed_form_applies(&robot, true, 6), "{}", robot.name);
        assert!(closed_form_applies(&robot, false, 3), "{}", robot.name);
        assert!(!closed_form_applies(&robot, true, 3), "{}", robot.name);
    }
    // Three parallel axes cannot place a point in space: the numeric solver answers.
    let planar = safeplan::robot::builtin::planar3().unwrap();
    assert!(spherical_wrist(&planar).is_none() && !closed_form_applies(&planar, false, 3));
}

#[test]
fn the_configuration_a_pose_came_from_is_among_its_solutions() {
    let mut rng = Rng(11);
    for robot in arms() {
        for _ in 0..cases() {
            let q = random_q(&robot, &mut rng);
            let goal = pose_goal(&robot, &q);
            let sols = solve_all(&robot, &goal, &robot.home, 6, &IkSettings::default()).unwrap();
            assert!(sols.len() <= 8, "{}: {} solutions", robot.name, sols.len());
            // 1e-5: near a singularity (q5 near 0 or pi, an elbow near straight) joint values are
            // ill-conditioned while the pose is met to 1e-9.
            assert!(sols.iter().any(|s| same(s, &q, 1e-5)), "{}: {q:?} not in {sols:?}", robot.name);
            for s in &sols {
                assert_reaches(&robot, &goal, s);
            }
        }
    }
}

#[test]
fn the_arm_configuration_a_position_came_from_is_among_its_solutions() {
    let mut rng = Rng(12);
    for robot in arms() {
        for _ in 0..cases() {
            let q = random_q(&robot, &mut rng);
            let goal = IkGoal { orientation: None, ..pose_goal(&robot, &q) };
            // The wrist holds the reference's values, which are q's.
            let mut reference = q.clone();
            reference[..3].copy_from_slice(&robot.home[..3]);
            let sols = solve_all(&robot, &goal, &reference, 3, &IkSettings::default()).unwrap();
            assert!(sols.len() <= 4, "{}: {} solutions", robot.name, sols.len());
            // 1e-5: near a singularity (q5 near 0 or pi, an elbow near straight) joint values are
            // ill-conditioned while the pose is met to 1e-9.
            assert!(sols.iter().any(|s| same(s, &q, 1e-5)), "{}: {q:?} not in {sols:?}", robot.name);
            for s in &sols {
                assert_reaches(&robot, &goal, s);
                assert_eq!(&s[3..], &q[3..]);
            }
        }
    }
}

#[test]
fn a_puma_pose_has_all_eight_branches_when_the_limits_allow() {
    let robot = wide(puma560().unwrap());
    let goal = pose_goal(&robot, &[1.2, 0.6, -0.9, 1.5, 0.7, -0.2]);
    let sols = solve_all(&robot, &goal, &robot.home, 6, &IkSettings::default()).unwrap();
    assert_eq!(sols.len(), 8, "{sols:?}");
    // The wrist flip of each: q4 + pi, -q5, q6 + pi.
    for s in &sols {
        let flip = [s[0], s[1], s[2], s[3] + PI, -s[4], s[5] + PI];
        assert!(sols.iter().any(|o| same(o, &flip, 1e-6)), "flip of {s:?} missing");
    }
}

#[test]
fn the_closed_form_covers_every_numeric_solution() {
    let mut rng = Rng(13);
    let settings = IkSettings { starts: 200, patience: 200, ..IkSettings::default() };
    let (mut tried, mut compared) = (0, 0);
    for robot in arms() {
        for _ in 0..(cases() / 20).max(3) {
            let q = random_q(&robot, &mut rng);
            let goal = pose_goal(&robot, &q);
            let closed = solve_all(&robot, &goal, &robot.home, 6, &settings).unwrap();
            let numeric = solve_numeric(&robot, &goal, &robot.home, 6, &settings);
            tried += 1;
            compared += usize::from(!numeric.is_empty());
            for n in &numeric {
                // Near an elbow or wrist singularity branches draw close: the same within 1e-4.
                assert!(
                    closed.iter().any(|c| same(c, n, 1e-4)),
                    "{}: numeric {n:?} not in {closed:?}",
                    robot.name
                );
            }
        }
    }
    // Not vacuous: the numeric solver (which may miss a pose within the limits) found most.
    assert!(2 * compared > tried, "numeric answers in {compared} of {tried}");
}

#[test]
fn a_wrist_singular_pose_still_returns_the_pose() {
    // q5 = 0: axes 4 and 6 line up, q4 + q6 is all that matters.
    let robot = puma560().unwrap();
    let goal = pose_goal(&robot, &[0.3, 0.4, -0.5, 0.8, 0.0, -0.3]);
    let sols = solve_all(&robot, &goal, &robot.home, 6, &IkSettings::default()).unwrap();
    assert!(!sols.is_empty());
    for s in &sols {
        assert_reaches(&robot, &goal, s);
    }
}

#[test]
fn a_goal_beyond_the_reach_has_no_solution() {
    let robot = puma560().unwrap();
    for orientation in [None, Some(safeplan::math::IDENTITY)] {
        let goal = IkGoal { position: [3.0, 0.0, 0.0], orientation };
        let joints = if orientation.is_some() { 6 } else { 3 };
        assert!(solve_all(&robot, &goal, &robot.home, joints, &IkSettings::default()).unwrap().is_empty());
    }
}

#[test]
fn bad_goals_are_refused_by_name() {
    let robot = puma560().unwrap();
    let s = IkSettings::default();
    let err = |g: IkGoal| solve_all(&robot, &g, &robot.home, 6, &s).unwrap_err().to_string();
    let nan = err(IkGoal { position: [f64::NAN, 0.0, 0.3], orientation: None });
    assert!(nan.contains("goal.position"), "{nan}");
    let squashed = [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0]];
    let e = err(IkGoal { position: [0.3, 0.0, 0.3], orientation: Some(squashed) });
    assert!(e.contains("goal.orientation") && e.contains("rotation"), "{e}");
    let mut nan_rotation = axis_angle([0.0, 0.0, 1.0], 0.3);
    nan_rotation[1][1] = f64::NAN;
    let e = err(IkGoal { position: [0.3, 0.0, 0.3], orientation: Some(nan_rotation) });
    assert!(e.contains("goal.orientation"), "{e}");
    let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    let e = err(IkGoal { position: [0.3, 0.0, 0.3], orientation: Some(mirror) });
    assert!(e.contains("reflection"), "{e}");
}

#[test]
fn the_numeric_solver_is_used_where_the_closed_form_does_not_apply() {
    // Orientation with the wrist alone moving: no closed form here, the numeric one answers.
    let robot = puma560().unwrap();
    let q = [0.3, 0.4, -0.5, 0.8, 0.6, -0.3];
    let goal = pose_goal(&robot, &q);
    assert!(!closed_form_applies(&robot, true, 5));
    let mut reference = q.to_vec();
    reference[5] = 0.0;
    let goal = IkGoal { orientation: None, ..goal };
    let sols = solve_all(&robot, &goal, &reference, 5, &IkSettings::default()).unwrap();
    assert!(!sols.is_empty());
}
