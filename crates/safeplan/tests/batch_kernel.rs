//! The lane kernel of `batch::mass_properties_batch` equals the scalar path
//! (`forward_kinematics_into` + `mass_properties` + `inertia_measure`) configuration by
//! configuration, for the built-in arms and for a chain with every joint kind the engine accepts.

use safeplan::batch::{mass_properties_batch, MassPropertiesOut, LANES};
use safeplan::inertia::{inertia_measure, mass_properties};
use safeplan::kinematics::{forward_kinematics_into, Frames};
use safeplan::math::{rotate_symmetric, rpy, Pose};
use safeplan::robot::{builtin, InertiaMeasure, Joint, JointKind, JointLimits, Link, Robot, RobotOptions};

/// Largest difference allowed between the kernel and the scalar path [kg m^2], [m].
const TOLERANCE: f64 = 1e-12;
/// Largest relative difference allowed for `mixed_chain`, whose prismatic joints make values of
/// 100s of kg m^2.
const RELATIVE_TOLERANCE: f64 = 1e-14;
/// Configurations per seeded batch.
const CONFIGURATIONS: usize = 2_003;
/// Joint values are drawn from [-SPREAD, SPREAD] [rad] or [m].
const SPREAD: f64 = 4.0;

fn random_q(dof: usize, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = safeplan::math::Lcg(seed);
    (0..n * dof).map(|_| (rng.unit() * 2.0 - 1.0) * SPREAD).collect()
}

fn assert_batch_equals_scalar_path(robot: &Robot, q: &[f64]) {
    assert_batch_within(robot, q, |_| TOLERANCE);
}

fn assert_batch_within(robot: &Robot, q: &[f64], tolerance: impl Fn(f64) -> f64) {
    let n = q.len() / robot.dof();
    let (mut com, mut ib, mut m) = (vec![0.0; 3 * n], vec![0.0; 9 * n], vec![0.0; n]);
    let out = MassPropertiesOut { com: &mut com, base_inertia: &mut ib, measure: &mut m };
    mass_properties_batch(robot, q, out).expect("valid batch");
    let mut frames = Frames::new(robot);
    for (i, qi) in q.chunks_exact(robot.dof()).enumerate() {
        forward_kinematics_into(robot, qi, &mut frames);
        let mp = mass_properties(robot, &frames);
        let measure = inertia_measure(robot, &frames, &mp.base_inertia);
        let close = |got: f64, want: f64, what: &str| {
            assert!((got - want).abs() <= tolerance(want), "{} row {i} {what}: {got} vs {want}", robot.name);
        };
        for k in 0..3 {
            close(com[3 * i + k], mp.com[k], "com");
            for c in 0..3 {
                close(ib[9 * i + 3 * k + c], mp.base_inertia[k][c], "base_inertia");
            }
        }
        close(m[i], measure, "measure");
    }
}

#[test]
fn batch_equals_the_scalar_path_for_the_built_in_arms() {
    for robot in [builtin::planar3(), builtin::puma560(), builtin::crs_a465()] {
        let robot = robot.expect("built-in model is valid");
        assert_batch_equals_scalar_path(&robot, &random_q(robot.dof(), CONFIGURATIONS, 17));
    }
}

#[test]
fn batch_equals_the_scalar_path_when_n_is_not_a_multiple_of_the_lane_count() {
    let robot = builtin::puma560().expect("built-in model is valid");
    for n in [0, 1, LANES - 1, LANES + 1, 2 * LANES + 3, 8 * LANES - 1] {
        assert_batch_equals_scalar_path(&robot, &random_q(robot.dof(), n, 100 + n as u64));
    }
}

#[test]
fn batch_equals_the_scalar_path_for_the_max_eigenvalue_measure() {
    let robot = builtin::crs_a465().expect("built-in model is valid");
    let robot = robot.with_inertia_measure(InertiaMeasure::MaxEigenvalue).expect("valid measure");
    assert_batch_equals_scalar_path(&robot, &random_q(robot.dof(), CONFIGURATIONS, 5));
}

#[test]
fn batch_equals_the_scalar_path_for_any_axis_prismatic_joints_and_full_inertias() {
    let robot = mixed_chain();
    for measure in
        [InertiaMeasure::MaxEigenvalue, InertiaMeasure::Sagittal { frame: 2, axis: [0.3, -1.0, 0.5] }]
    {
        let robot = robot.with_inertia_measure(measure).expect("valid measure");
        let q = random_q(robot.dof(), CONFIGURATIONS, 23);
        assert_batch_within(&robot, &q, |want| RELATIVE_TOLERANCE * want.abs().max(1.0));
    }
}

#[test]
fn batch_keeps_huge_joint_angles_on_the_slow_sin_cos_path() {
    let robot = builtin::planar3().expect("built-in model is valid");
    let mut q = random_q(robot.dof(), 4 * LANES, 3);
    q[1] = 3.0e7;
    q[5] = -1.0e5;
    assert_batch_equals_scalar_path(&robot, &q);
}

/// Revolute joints about x, y, z and an oblique axis, two prismatic joints, non-trivial `pre`
/// and `post` transforms and full (non-diagonal) link inertias.
fn mixed_chain() -> Robot {
    let s = 1.0 / 3f64.sqrt();
    let axes =
        [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [s, -s, s], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.6, 0.0, 0.8]];
    let kinds = [
        JointKind::Revolute,
        JointKind::Prismatic,
        JointKind::Revolute,
        JointKind::Revolute,
        JointKind::Revolute,
        JointKind::Prismatic,
    ];
    let joints = (0..6)
        .map(|i| {
            let f = i as f64;
            Joint {
                name: format!("joint{i}"),
                kind: kinds[i],
                pre: if i % 2 == 0 {
                    Pose::new(rpy(0.2 * f, -0.3, 0.1 + f), [0.1, -0.05 * f, 0.2])
                } else {
                    Pose::IDENTITY
                },
                axis: axes[i],
                post: if i == 3 {
                    Pose::IDENTITY
                } else {
                    Pose::new(rpy(-0.4, 0.1 * f, 0.7), [0.0, 0.15, 0.05 * f])
                },
                offset: 0.1 * f - 0.2,
                limits: JointLimits {
                    lower: -5.0,
                    upper: 5.0,
                    max_velocity: 1.0,
                    max_acceleration: 1.0,
                    max_jerk: 1.0,
                },
            }
        })
        .collect();
    let links = (0..6)
        .map(|i| {
            let f = i as f64;
            let principal = [[0.02 + 0.01 * f, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, 0.04]];
            Link {
                name: format!("link{i}"),
                mass: 1.0 + 0.5 * f,
                com: [0.05 * f, -0.02, 0.1],
                inertia: rotate_symmetric(&rpy(0.3 * f, 0.5, -0.2), &principal),
                collision: Vec::new(),
            }
        })
        .collect();
    Robot::new("mixed", joints, links, RobotOptions::default()).expect("valid chain")
}
