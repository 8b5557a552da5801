//! What fuzzing and the property tests found (issue 16), each pinned as a test that fails
//! today and is ignored until its fix is merged: run them with `cargo test -- --ignored`.
//! Inputs past the size limits are skipped by the fuzz targets meanwhile
//! (`fuzz/src/known_issues.rs`).

use safeplan::geometry::*;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::Pose;
use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
use safeplan::robot::{builtin, JointKind, JointLimits, RobotOptions};
use safeplan::trajectory::{time_path, KinematicLimits, TrajectorySettings};

#[test]
#[ignore = "issue 16: coordinates above 1e6 m are accepted (size limits, fixed on another branch)"]
fn a_sphere_at_minus_f64_max_is_refused_or_gets_a_finite_root_ball() {
    let spheres =
        [[0.0, 0.0, -f64::MAX], [0.0, 0.0, 0.0]].map(|center| Shape::Sphere { center, radius: 0.1 });
    if let Ok(tree) = SphereTree::from_shapes(&spheres, &TreeSettings::default()) {
        assert!(tree.root().radius.is_finite(), "{:?}", tree.root());
    }
}

#[test]
#[ignore = "issue 16: a 1e20 m object (size limits, fixed on another branch)"]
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
#[ignore = "issue 16: coordinates above 1e6 m are accepted (here a robot's tool offset)"]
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
#[ignore = "issue 16: coordinates above 1e6 m are accepted (here a DH offset)"]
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
#[ignore = "found by fuzzing (issue 16 follow-up): subnormal link masses are accepted"]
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
#[ignore = "found by the trajectory property (issue 16 follow-up): engine fix pending"]
fn a_path_with_a_subnormal_joint_move_times_to_a_finite_duration_and_samples() {
    let limits = KinematicLimits {
        max_velocity: vec![1.0; 2],
        max_acceleration: vec![1.0; 2],
        max_jerk: vec![10.0; 2],
    };
    let settings = TrajectorySettings { tolerance: 0.0, ..TrajectorySettings::default() };
    let trajectory = time_path(&[0.0, 0.0, 1.0, 5e-324], 2, &limits, 1.0, &settings).unwrap();
    assert!(trajectory.duration().is_finite(), "duration {}", trajectory.duration());
    // Today this panics with "capacity overflow".
    trajectory.sample(Some(1e-3)).unwrap();
}
