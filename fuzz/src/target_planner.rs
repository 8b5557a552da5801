//! The planner entry points with tiny budgets: best-first (with and without smoothing) and the
//! potential field, on random scenes, goals and settings. Each returns a clean error or a
//! result whose every waypoint is collision-free and within the joint limits.

use std::sync::Arc;

use safeplan::cost::Cost;
use safeplan::geometry::Excluded;
use safeplan::planning::{
    plan_best_first, plan_potential_field, Goal, Neighbourhood, PlanResult, PlannerSettings,
    PotentialFieldSettings, Problem, SmoothingSettings,
};
use safeplan::robot::Robot;

use super::input::Input;
use super::scene;

/// Ours: few enough expansions that one case takes well under a millisecond.
const MAX_EXPANSIONS: usize = 4;
/// Ours: the potential field's iteration budget per case.
const MAX_ITERATIONS: usize = 20;

/// Plans one segment with a tiny budget and checks the result.
pub fn planner_entry(data: &[u8]) {
    let mut input = Input::new(data);
    // The planar arm or the PUMA560 (the CRS is the PUMA's size and costs as much).
    let settings = scene::tree_settings(&mut input, 3);
    let arm = scene::robot_with_geometry(&mut input, 2, &settings);
    if arm.0.dof() > 3 && !input.one_in(4) {
        return; // the PUMA in one case of eight: its samples cost most
    }
    let robot = &arm.0;
    let environment = scene::environment(&mut input, &settings);
    let goal = goal(&mut input, robot);
    let active_joints = 1 + input.below(robot.dof());
    let problem = Problem {
        robot: Arc::clone(&arm.0),
        geometry: Arc::clone(&arm.1),
        environment: Arc::new(environment),
        excluded: Excluded::none(),
        goal,
        goal_tolerance: input.number(0.0, 0.2),
        active_joints,
        posture: None,
        self_collision: input.one_in(2),
        clearance_margin: 0.0,
        floor: None,
    };
    let start = scene::configuration(&mut input, robot);
    let cost = Cost::default();
    let result = if input.one_in(4) {
        let pf =
            PotentialFieldSettings { max_iterations: 1 + input.below(MAX_ITERATIONS), ..Default::default() };
        plan_potential_field(&problem, &start, &cost, &pf, None)
    } else {
        let planner = planner_settings(&mut input);
        let smoothing = input.one_in(2).then(SmoothingSettings::default);
        plan_best_first(&problem, &start, &cost, &planner, smoothing.as_ref())
    };
    if let Ok(r) = result {
        check(robot, &r);
    }
}

fn goal(input: &mut Input, robot: &Robot) -> Goal {
    match input.below(3) {
        0 => Goal::Position(input.point(-1.5, 1.5)),
        1 => Goal::Configuration(
            (0..robot.dof() + usize::from(input.one_in(8))).map(|_| input.number(-3.0, 3.0)).collect(),
        ),
        _ => Goal::Clearance(input.number(0.0, 0.5)),
    }
}

fn planner_settings(input: &mut Input) -> PlannerSettings {
    PlannerSettings {
        resolution: input.number(0.02, 0.5),
        neighbourhood: if input.one_in(2) { Neighbourhood::Axis } else { Neighbourhood::Full },
        active_joints: None,
        two_stage: !input.one_in(4),
        max_expansions: input.below(MAX_EXPANSIONS + 1),
        max_time: 0.05,
        ..PlannerSettings::default()
    }
}

fn check(robot: &Robot, r: &PlanResult) {
    assert_eq!(r.path.len(), r.waypoints.len(), "{r:?}");
    for (q, w) in r.path.iter().zip(&r.waypoints) {
        assert!(!w.sample.collision, "waypoint {q:?} collides");
        assert!(robot.within_limits(q), "waypoint {q:?} is outside the limits");
    }
}
