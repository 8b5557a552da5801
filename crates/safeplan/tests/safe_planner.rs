//! The safe planner as the engine plans it (`plan_safe`): the search, then the portfolio of
//! improved candidates, whose choice is never above the danger-blind plan's peak danger; with
//! the paper preset, the paper's algorithm alone.

use std::sync::Arc;

use safeplan::cost::{Cost, DangerCriterion, DangerSettings};
use safeplan::geometry::{
    Environment, Excluded, Human, HumanRegion, Obstacle, RobotGeometry, Shape, TreeSettings,
};
use safeplan::ik::IkSettings;
use safeplan::math::{Pose, Vec3};
use safeplan::planning::portfolio::SCOUT_SHARE;
use safeplan::planning::{
    max_inertia, plan_best_first, plan_safe, plan_with_backwards, Goal, Origin, PlannerSettings, Problem,
    Status,
};
use safeplan::robot::builtin::puma560;

fn capsule(a: Vec3, b: Vec3, radius: f64) -> Shape {
    Shape::Capsule { a, b, radius }
}

fn region(name: &str, shapes: &[Shape]) -> HumanRegion {
    HumanRegion::from_shapes(name, shapes, &TreeSettings::default()).unwrap()
}

/// A seated person at x = 0.95 m facing the robot (-x); their right is +y.
fn person() -> Human {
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

fn problem() -> Problem {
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

fn cost(problem: &Problem) -> Cost {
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
const START: [f64; 6] = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0];

/// Smaller budgets than the defaults keep the test in seconds; the guarantee holds for any.
fn settings() -> PlannerSettings {
    PlannerSettings { max_expansions: 20_000, improve_iterations: 1_500, ..Default::default() }
}

#[test]
fn the_safe_plan_is_never_above_the_danger_blind_plans_peak_and_reports_its_candidates() {
    let (p, s) = (problem(), settings());
    let c = cost(&p);
    for backwards in [false, true] {
        let safe = plan_safe(&p, &START, &c, &s, backwards, &IkSettings::default()).unwrap();
        let smoothing = s.smoothing_settings();
        let blind = plan_best_first(&p, &START, &c, &s.danger_blind(), smoothing.as_ref()).unwrap();
        assert_eq!((safe.result.status, blind.status), (Status::Solved, Status::Solved));
        assert!(safe.result.along_path.max_danger <= blind.along_path.max_danger + 1e-12);
        assert!(!safe.result.along_path.collision);
        let im = safe.improvement.expect("the default safe planner improves");
        let unimproved = im.candidates.iter().find(|c| c.origin == Origin::DangerBlind && !c.improved);
        assert_eq!(unimproved.map(|c| c.max_danger), Some(blind.along_path.max_danger));
        let chosen = im.candidates[im.chosen];
        assert_eq!(chosen.max_danger, safe.result.along_path.max_danger);
        let shortest = im.candidates.iter().map(|c| c.length).fold(f64::INFINITY, f64::min);
        assert!(chosen.length <= s.length_bound * shortest + 1e-9);
        assert_eq!(backwards, safe.backwards.is_some());
        // Each improved candidate had at most its scout share; only the chosen one the rest.
        let scout = (s.improve_iterations as f64 * SCOUT_SHARE).ceil() as usize;
        let improved = im.candidates.iter().filter(|c| c.improved).count();
        assert!(im.iterations <= improved * scout + (s.improve_iterations - scout), "{}", im.iterations);
    }
}

#[test]
fn the_safe_planner_with_the_paper_preset_is_the_papers_search_alone() {
    let (p, s) = (problem(), PlannerSettings { max_expansions: 20_000, ..PlannerSettings::paper() });
    let c = cost(&p);
    let safe = plan_safe(&p, &START, &c, &s, true, &IkSettings::default()).unwrap();
    let smoothing = s.smoothing_settings();
    let (alone, _) =
        plan_with_backwards(&p, &START, &c, &s, smoothing.as_ref(), &IkSettings::default()).unwrap();
    assert!(safe.improvement.is_none());
    assert_eq!(safe.result.path, alone.path);
    assert_eq!(safe.result.stage2_index, alone.stage2_index);
}
