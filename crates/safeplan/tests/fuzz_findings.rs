//! What fuzzing and the property tests found (issue 16), each pinned as a test that fails
//! today and was ignored until its fix was merged; all are fixed and run now.
//! Inputs past the size limits are skipped by the fuzz targets meanwhile
//! (`fuzz/src/known_issues.rs`).

use safeplan::geometry::*;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::Pose;
use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
use safeplan::robot::{builtin, JointKind, JointLimits, RobotOptions};
use safeplan::trajectory::{time_path, KinematicLimits, TrajectorySettings};

#[test]
fn a_sphere_at_minus_f64_max_is_refused_or_gets_a_finite_root_ball() {
    let spheres =
        [[0.0, 0.0, -f64::MAX], [0.0, 0.0, 0.0]].map(|center| Shape::Sphere { center, radius: 0.1 });
    if let Ok(tree) = SphereTree::from_shapes(&spheres, &TreeSettings::default()) {
        assert!(tree.root().radius.is_finite(), "{:?}", tree.root());
    }
}

#[test]
fn a_capsule_1e20_m_long_is_refused_or_measured_alike_by_the_hierarchy_and_brute_force() {
    let robot = builtin::puma560().unwrap();
    let mut failures = Vec::new();
    for levels in 1..=4 {
        let settings = TreeSettings { levels, ..TreeSettings::default() };
        let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
        for k in 0..500 {
            let t = k as f64 / 500.0;
            let (u, w) = ((7.0 * t).fract(), (13.0 * t).fract());
            let capsule = Shape::Capsule {
                a: [2.2e-308, 0.41, -1e20],
                b: [-1.5 + 3.0 * u, 1.5 - 3.0 * w, 0.14],
                radius: 0.06,
            };
            let Ok(long) = Obstacle::from_shapes("long", &[capsule], &settings) else { continue };
            let env = Environment::new(vec![long], vec![]).unwrap();
            let q = [-3.0 + 6.0 * t, -1.5 + 3.0 * w, -1.9, 3.0 * u, -1.8, 0.0];
            let frames = forward_kinematics(&robot, &q).unwrap();
            let mut scratch = DistanceScratch::new(&geometry);
            let links = &frames.links[1..];
            let fast = robot_distance(&geometry, links, &env, &Excluded::none(), &mut scratch);
            let slow = robot_distance_brute_force(&geometry, links, &env, &Excluded::none(), &mut scratch);
            if fast.collision != slow.collision || (fast.distance - slow.distance).abs() > 1e-12 {
                failures.push(format!("levels {levels}, t {t}: {fast:?} vs {slow:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{} disagreements, first: {}", failures.len(), failures[0]);
}

fn a_row() -> DhRow {
    DhRow {
        a: 0.3,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
        mass: 1.0,
        com: [0.0; 3],
        inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
        limits: JointLimits {
            lower: -1.0,
            upper: 1.0,
            max_velocity: 1.0,
            max_acceleration: 1.0,
            max_jerk: 10.0,
        },
        collision: vec![],
    }
}

#[test]
fn a_tool_offset_near_f64_max_is_refused() {
    let row = a_row();
    let tool = Pose::from_translation([f64::MAX, f64::MAX, 0.0]);
    let options = RobotOptions { tool, gross_joints: 1, ..RobotOptions::default() };
    let built = from_dh("far tool", DhConvention::Standard, &[row], options);
    if let Ok(robot) = built {
        let frames = forward_kinematics(&robot, &[0.5]).unwrap();
        let p = frames.tool.translation;
        assert!(p.iter().all(|v| v.is_finite()), "the model was accepted and FK gives {p:?}");
    }
}

#[test]
fn a_prismatic_offset_near_f64_max_is_refused() {
    let mut row = a_row();
    row.kind = JointKind::Prismatic;
    row.d = -f64::MAX;
    row.mass = 10.0; // 10 kg at -f64::MAX m: the first moment overflows
    let options = RobotOptions { gross_joints: 1, ..RobotOptions::default() };
    if let Ok(robot) = from_dh("far slide", DhConvention::Standard, &[row], options) {
        let frames = forward_kinematics(&robot, &[0.5]).unwrap();
        let mp = safeplan::inertia::mass_properties(&robot, &frames);
        assert!(mp.com.iter().all(|v| v.is_finite()), "the model was accepted and its CoM is {:?}", mp.com);
    }
}

#[test]
fn a_prismatic_offset_near_f64_max_is_refused_naming_the_dh_field_in_both_conventions() {
    let mut row = a_row();
    row.kind = JointKind::Prismatic;
    row.d = -f64::MAX;
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        let options = RobotOptions { gross_joints: 1, ..RobotOptions::default() };
        let err = from_dh("far slide", convention, &[row.clone()], options).unwrap_err();
        assert!(err.to_string().contains("dh[0].d"), "{err}");
    }
}

#[test]
fn a_dh_length_or_com_past_the_coordinate_limit_is_refused() {
    let mut long = a_row();
    long.a = 2e6;
    let mut far_com = a_row();
    far_com.com = [0.0, 0.0, -1e300];
    for (row, field) in [(long, "dh[0].a"), (far_com, "links[0] (link1).com")] {
        let options = RobotOptions { gross_joints: 1, ..RobotOptions::default() };
        let err = from_dh("far", DhConvention::Standard, &[row], options).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn a_joint_with_a_prismatic_offset_past_the_coordinate_limit_is_refused_however_built() {
    let mut row = a_row();
    row.kind = JointKind::Prismatic;
    let options = RobotOptions { gross_joints: 1, ..RobotOptions::default() };
    let robot = from_dh("slide", DhConvention::Standard, &[row], options.clone()).unwrap();
    let mut joints = robot.joints.clone();
    joints[0].offset = 1e7;
    let err = safeplan::robot::Robot::new("slide", joints, robot.links.clone(), options).unwrap_err();
    assert!(err.to_string().contains("joints[0] (joint1).offset"), "{err}");
}

#[test]
fn links_of_subnormal_mass_are_refused_or_give_a_finite_centre_of_mass() {
    let mut row = a_row();
    row.mass = 5e-324;
    let options = RobotOptions { gross_joints: 1, ..RobotOptions::default() };
    if let Ok(robot) = from_dh("feather", DhConvention::Standard, &[row], options) {
        let frames = forward_kinematics(&robot, &[0.5]).unwrap();
        let mp = safeplan::inertia::mass_properties(&robot, &frames);
        assert!(mp.com.iter().all(|v| v.is_finite()), "mass {:e} kg: CoM {:?}", mp.mass, mp.com);
    }
}

#[test]
fn a_path_with_a_subnormal_joint_move_times_to_a_finite_duration_and_samples() {
    let limits = KinematicLimits {
        max_velocity: vec![1.0; 2],
        max_acceleration: vec![1.0; 2],
        max_jerk: vec![10.0; 2],
    };
    let settings = TrajectorySettings { tolerance: 0.0, ..TrajectorySettings::default() };
    let trajectory = time_path(&[0.0, 0.0, 1.0, 5e-324], 2, &limits, 1.0, &settings).unwrap();
    assert!(trajectory.duration().is_finite(), "duration {}", trajectory.duration());
    // This panicked with "capacity overflow" while the duration was inf.
    trajectory.sample(Some(1e-3)).unwrap();
}

fn unit_limits(dof: usize) -> KinematicLimits {
    KinematicLimits {
        max_velocity: vec![1.0; dof],
        max_acceleration: vec![1.0; dof],
        max_jerk: vec![10.0; dof],
    }
}

#[test]
fn a_joint_moving_a_tiny_or_subnormal_distance_beside_a_1_rad_move_takes_the_single_joint_duration() {
    let settings = TrajectorySettings { tolerance: 0.0, ..TrajectorySettings::default() };
    let single = time_path(&[0.0, 1.0], 1, &unit_limits(1), 1.0, &settings).unwrap().duration();
    for tiny in [1e-13, 1e-300, 2.2e-308, 1e-320, 5e-324, -5e-324, -1e-300] {
        let trajectory = time_path(&[0.0, 0.0, 1.0, tiny], 2, &unit_limits(2), 1.0, &settings).unwrap();
        let duration = trajectory.duration();
        assert!((duration - single).abs() <= 1e-12, "{tiny:e}: {duration} vs {single}");
        let samples = trajectory.sample(Some(1e-3)).unwrap();
        let all = samples.q.iter().chain(&samples.qd).chain(&samples.qdd).chain(&samples.qddd);
        assert!(all.into_iter().all(|v| v.is_finite()), "{tiny:e}: non-finite samples");
        let (lo, hi) = (tiny.min(0.0), tiny.max(0.0));
        assert!(samples.q.iter().skip(1).step_by(2).all(|q| (lo..=hi).contains(q)), "{tiny:e}");
        assert_eq!(&samples.q[samples.q.len() - 2..], &[1.0, tiny], "{tiny:e}");
    }
}

#[test]
fn a_tiny_or_subnormal_joint_move_between_blended_corners_times_to_a_finite_duration() {
    let settings = TrajectorySettings { tolerance: 1e-2, ..TrajectorySettings::default() };
    for tiny in [1e-300, 1e-320, 5e-324] {
        // Three corners, so the ends where the segments meet are softened (unequal ends).
        let path = [0.0, 0.0, 1.0, tiny, 0.0, 2.0 * tiny];
        let trajectory = time_path(&path, 2, &unit_limits(2), 1.0, &settings).unwrap();
        let duration = trajectory.duration();
        assert!(duration.is_finite() && duration > 0.0 && duration < 10.0, "{tiny:e}: {duration}");
        let samples = trajectory.sample(Some(1e-3)).unwrap();
        assert!(samples.q.iter().all(|v| v.is_finite()), "{tiny:e}");
    }
}
