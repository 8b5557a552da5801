//! The hand-over scene of the paper's simulations (Sec. 5) on a PUMA560: a seated person in
//! front of the arm, a box beside them, and a hand-over at the person's right hand. Shared by
//! `paper_claims` and `safe_planner`.

use std::sync::Arc;

use safeplan::cost::{Cost, DangerCriterion, DangerSettings};
use safeplan::geometry::{
    Environment, Excluded, Human, HumanRegion, Obstacle, RobotGeometry, Shape, TreeSettings,
};
use safeplan::math::{Pose, Vec3};
use safeplan::planning::{max_inertia, Goal, Problem};
use safeplan::robot::builtin::puma560;

fn capsule(a: Vec3, b: Vec3, radius: f64) -> Shape {
    Shape::Capsule { a, b, radius }
}

fn region(name: &str, shapes: &[Shape]) -> HumanRegion {
    HumanRegion::from_shapes(name, shapes, &TreeSettings::default()).unwrap()
}

/// A seated person at x = 0.95 m facing the robot (-x); their right is +y.
pub fn person() -> Human {
    let regions = vec![
        region("head", &[Shape::Sphere { center: [0.95, 0.0, 0.45], radius: 0.11 }]),
        region("torso", &[capsule([0.95, 0.0, -0.15], [0.95, 0.0, 0.25], 0.16)]),
        region("right_upper_arm", &[capsule([0.95, 0.2, 0.2], [0.85, 0.25, -0.05], 0.05)]),
        region("right_forearm", &[capsule([0.85, 0.25, -0.05], [0.66, 0.27, 0.0], 0.04)]),
        region("right_hand", &[Shape::Sphere { center: [0.58, 0.27, 0.0], radius: 0.05 }]),
        region("left_upper_arm", &[capsule([0.95, -0.2, 0.2], [0.95, -0.25, -0.1], 0.05)]),
        region("left_forearm", &[capsule([0.95, -0.25, -0.1], [0.75, -0.25, -0.15], 0.04)]),
        region("thighs", &[capsule([0.95, 0.0, -0.25], [0.55, 0.0, -0.25], 0.14)]),
    ];
    Human {
        name: "person".into(),
        regions,
        com: [0.92, 0.0, -0.05],
        points: vec![("right_hand".into(), [0.55, 0.25, 0.0])],
    }
}

/// The hand-over problem: reach the person's right hand (excluded from the obstacles) with the
/// first three joints, past the box.
pub fn problem() -> Problem {
    let robot = Arc::new(puma560().unwrap());
    let geometry = Arc::new(RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap());
    let table = Obstacle::from_shapes(
        "box",
        &[Shape::Cuboid {
            pose: Pose::from_translation([0.45, -0.55, -0.25]),
            half_extents: [0.2, 0.15, 0.2],
        }],
        &TreeSettings::default(),
    )
    .unwrap();
    let environment = Arc::new(Environment::new(vec![table], vec![person()]).unwrap());
    Problem {
        robot,
        geometry,
        environment,
        excluded: Excluded::region(0, "right_hand"),
        goal: Goal::Position([0.45, 0.30, 0.05]),
        goal_tolerance: 0.05,
        active_joints: 3,
        posture: None,
        self_collision: false,
        clearance_margin: 0.0,
        floor: None,
    }
}

/// The product criterion (eq. 8) on the paper's distance band.
pub fn cost(problem: &Problem) -> Cost {
    Cost {
        danger: DangerSettings {
            criterion: DangerCriterion::Product { max_inertia: max_inertia(&problem.robot, 20_000) },
            min_distance: 0.3,
            max_distance: 1.5,
        },
        // K of eq. 11 puts the product criterion on the scale of the goal term (Sec. 5).
        danger_scale: 30.0,
        ..Default::default()
    }
}

/// Upper arm raised a little, forearm forward: a posture of moderate inertia.
pub const START: [f64; 6] = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0];
