//! How searches end on a real scene: a configuration goal reached exactly, each status named
//! for what happened (`solved`, `no_path`, `budget_exhausted`, `unreachable`), and the path's
//! metrics measured between waypoints, not only at them.

use std::sync::Arc;

use safeplan::cost::{Cost, DangerCriterion, DangerSettings, Weights};
use safeplan::geometry::{Environment, Excluded, Obstacle, RobotGeometry, Shape, TreeSettings};
use safeplan::math::Pose;
use safeplan::planning::{
    max_inertia, measure_along, plan_best_first, plan_potential_field, plan_with_backwards, Goal,
    PlannerSettings, PotentialFieldSettings, Problem, Reach, Status, DENSE_STEP,
};
use safeplan::robot::builtin::puma560;

fn problem(goal: Goal, obstacles: Vec<Obstacle>) -> Problem {
    let robot = Arc::new(puma560().unwrap());
    let geometry = Arc::new(RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap());
    let environment = Arc::new(Environment::new(obstacles, Vec::new()).unwrap());
    let settings = PlannerSettings::default();
    Problem {
        robot,
        geometry,
        environment,
        excluded: Excluded::default(),
        goal_tolerance: settings.tolerance_for(&goal),
        goal,
        active_joints: 3,
        posture: None,
        self_collision: true,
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
        ..Default::default()
    }
}

fn block(center: [f64; 3], half: [f64; 3]) -> Obstacle {
    let shape = Shape::Cuboid { pose: Pose::from_translation(center), half_extents: half };
    Obstacle::from_shapes("block", &[shape], &TreeSettings::default()).unwrap()
}

const START: [f64; 6] = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0];

fn one_stage() -> PlannerSettings {
    PlannerSettings {
        two_stage: false,
        single_stage: Some(Weights::new(0.7, 0.2, 0.0)),
        ..Default::default()
    }
}

#[test]
fn a_configuration_goal_off_the_grid_is_reached_exactly_through_checked_edges() {
    // Off the 0.1 rad grid in the searched joints, and a wrist joint moved as well.
    let goal = vec![0.437, 0.561, -0.833, 0.0, 0.29, 0.0];
    let p = problem(Goal::Configuration(goal.clone()), vec![block([0.5, -0.5, 0.0], [0.1, 0.1, 0.1])]);
    let settings = one_stage();
    for smoothing in [None, settings.smoothing_settings()] {
        let r = plan_best_first(&p, &START, &cost(&p), &settings, smoothing.as_ref()).unwrap();
        assert_eq!(r.status, Status::Solved);
        assert_eq!(r.path.last(), Some(&goal), "the path ends exactly on the goal");
        assert_eq!(r.waypoints.last().unwrap().sample.measures.goal_distance, 0.0);
        assert!(!r.along_path.collision);
    }
}

#[test]
fn a_goal_beyond_the_reach_is_unreachable_before_any_search() {
    let p = problem(Goal::Position([3.0, 0.0, 0.2]), Vec::new());
    let reach = Reach::of(&p.robot);
    assert!(reach.radius > 0.8 && reach.radius < 1.2, "the PUMA reaches about 0.9 m: {}", reach.radius);
    let c = cost(&p);
    let r = plan_best_first(&p, &START, &c, &PlannerSettings::default(), None).unwrap();
    assert_eq!((r.status, r.expansions, r.path.len()), (Status::Unreachable, 0, 1));
    let (b, report) =
        plan_with_backwards(&p, &START, &c, &PlannerSettings::default(), None, &Default::default()).unwrap();
    assert_eq!((b.status, report.candidates.len()), (Status::Unreachable, 0));
    let f = plan_potential_field(&p, &START, &c, &PotentialFieldSettings::default(), None).unwrap();
    assert_eq!(f.status, Status::Unreachable);
    // Just inside the bound the search runs: within reach is not "unreachable".
    let inside = [reach.center[0] + reach.radius - 0.2, 0.0, reach.center[2]];
    let p = problem(Goal::Position(inside), Vec::new());
    let settings = PlannerSettings { max_expansions: 50, ..one_stage() };
    let r = plan_best_first(&p, &START, &c, &settings, None).unwrap();
    assert_ne!(r.status, Status::Unreachable);
    assert!(r.expansions > 0);
}

#[test]
fn a_goal_within_reach_walled_in_gives_no_path_and_a_small_budget_gives_budget_exhausted() {
    // The goal inside a closed box: reachable by the bound, never by a free path. With two
    // searched joints the free grid is small enough to exhaust.
    let goal = [0.5, 0.15, 0.0];
    let walls = vec![block([0.5, 0.15, 0.0], [0.12, 0.12, 0.12])];
    let mut p = problem(Goal::Position(goal), walls);
    p.active_joints = 2;
    let c = cost(&p);
    let settings = PlannerSettings { active_joints: Some(2), ..one_stage() };
    let r = plan_best_first(&p, &START, &c, &settings, None).unwrap();
    assert_eq!(r.status, Status::NoPath);
    let small = PlannerSettings { max_expansions: 5, ..settings };
    let r = plan_best_first(&p, &START, &c, &small, None).unwrap();
    assert_eq!((r.status, r.expansions), (Status::BudgetExhausted, 5));
}

#[test]
fn the_dense_metrics_bound_every_waypoint_and_every_resampled_configuration() {
    let p = problem(Goal::Position([0.45, 0.30, 0.05]), vec![block([0.2, 0.45, 0.35], [0.08, 0.08, 0.08])]);
    let c = cost(&p);
    let settings = PlannerSettings::default();
    let r = plan_best_first(&p, &START, &c, &settings, settings.smoothing_settings().as_ref()).unwrap();
    assert!(r.path.len() > 2);
    let a = r.along_path;
    assert_eq!(a.step, DENSE_STEP);
    assert!(a.samples > r.path.len());
    for w in &r.waypoints {
        assert!(a.max_danger >= w.terms.danger);
        assert!(a.min_clearance <= w.sample.measures.obstacle_distance);
    }
    assert_eq!(measure_along(&p, &c, &r.path), a, "measured the same way twice");
}

#[test]
fn the_potential_field_also_ends_exactly_on_a_configuration_goal() {
    let goal = vec![0.437, 0.561, -0.833, 0.0, 0.29, 0.0];
    let p = problem(Goal::Configuration(goal.clone()), Vec::new());
    let r = plan_potential_field(&p, &START, &cost(&p), &PotentialFieldSettings::default(), None).unwrap();
    assert_eq!(r.status, Status::Solved);
    assert_eq!(r.path.last(), Some(&goal));
}
