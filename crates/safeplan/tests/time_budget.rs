//! The safe planner under a time budget (`planning/safe.rs`): the searches run in the order its
//! module doc gives while `max_time` lasts, a plan keeps its invariants whatever the clock did,
//! and a budget spent before any solution ends `budget_exhausted` cleanly. No assertion reads
//! a duration (the machine may be loaded): budgets are either beyond any search or spent
//! before the first check.

use safeplan::ik::{solve_with, IkGoal, IkMethod, IkSettings};
use safeplan::planning::backwards::{goal_postures, plan_with_backwards};
use safeplan::planning::portfolio::Others;
use safeplan::planning::{
    improve_plan, plan_best_first, plan_safe, smooth, smooth_until, Deadline, Landscape, Origin,
    PlannerSettings, Sample, SceneLandscape, SearchReport, Status, DENSE_STEP,
};

mod common;
use common::handover::{cost, problem, START};

/// The order of `plan_safe`'s searches: (origin, two_stage).
const ORDER: [(Origin, bool); 5] = [
    (Origin::DangerBlind, false),
    (Origin::Searched, true),
    (Origin::PaperStages, true),
    (Origin::GoalPosture, false),
    (Origin::GoalPosture, true),
];

/// Smaller budgets than the defaults keep the tests in seconds.
fn settings(max_time: f64) -> PlannerSettings {
    PlannerSettings { max_expansions: 20_000, improve_iterations: 300, max_time, ..Default::default() }
}

fn order(searches: &[SearchReport]) -> Vec<(Origin, bool)> {
    searches.iter().map(|s| (s.origin, s.two_stage)).collect()
}

#[test]
fn without_a_budget_every_search_runs_in_the_documented_order() {
    let p = problem();
    let c = cost(&p);
    for backwards in [false, true] {
        let safe = plan_safe(&p, &START, &c, &settings(1e9), backwards, &IkSettings::default()).unwrap();
        assert_eq!(order(&safe.searches), ORDER.to_vec(), "backwards {backwards}");
        assert!(safe.searches.iter().all(|s| s.status == Status::Solved), "{:?}", safe.searches);
        assert_eq!(safe.result.status, Status::Solved);
        // The paper preset runs its search alone.
        let paper = PlannerSettings { max_expansions: 20_000, ..PlannerSettings::paper() };
        let alone = plan_safe(&p, &START, &c, &paper, backwards, &IkSettings::default()).unwrap();
        assert_eq!(order(&alone.searches), vec![(Origin::Searched, true)]);
    }
}

#[test]
fn a_budget_spent_before_any_solution_ends_budget_exhausted_cleanly() {
    let p = problem();
    let c = cost(&p);
    for backwards in [false, true] {
        // 1 ns: spent at the danger-blind search's first check, so nothing else starts.
        let safe = plan_safe(&p, &START, &c, &settings(1e-9), backwards, &IkSettings::default()).unwrap();
        assert_eq!(safe.result.status, Status::BudgetExhausted);
        assert_eq!(order(&safe.searches), vec![(Origin::DangerBlind, false)]);
        assert_eq!(safe.searches[0].status, Status::BudgetExhausted);
        assert!(safe.improvement.is_none() && safe.backwards.is_none());
        assert_eq!(safe.result.path[0], START.to_vec());
        // The path returned is measured all the same.
        let along = safe.result.along_path;
        assert!(along.samples > 0 && along.max_danger.is_finite() && !along.collision);
        // The paper preset too: its search stops at its first check.
        let paper = PlannerSettings { max_time: 1e-9, ..PlannerSettings::paper() };
        let alone = plan_safe(&p, &START, &c, &paper, backwards, &IkSettings::default()).unwrap();
        assert_eq!(alone.result.status, Status::BudgetExhausted);
        assert!(alone.result.along_path.samples > 0);
    }
}

#[test]
fn under_any_budget_the_searches_run_in_that_order_and_a_solved_plan_is_certified() {
    let p = problem();
    let c = cost(&p);
    for max_time in [2e-4, 1e-3, 3e-3, 1e-2, 3e-2] {
        for backwards in [false, true] {
            let safe =
                plan_safe(&p, &START, &c, &settings(max_time), backwards, &IkSettings::default()).unwrap();
            let ran = order(&safe.searches);
            assert!(!ran.is_empty() && ORDER.starts_with(&ran), "{max_time} s: {ran:?}");
            let solved =
                |o: Origin| safe.searches.iter().any(|s| s.origin == o && s.status == Status::Solved);
            let r = &safe.result;
            if solved(Origin::DangerBlind) || solved(Origin::Searched) {
                assert_eq!(r.status, Status::Solved, "{max_time} s: {:?}", safe.searches);
            }
            assert!(r.along_path.samples > 0 && r.along_path.max_danger.is_finite());
            if r.status != Status::Solved {
                continue;
            }
            assert_eq!(r.path[0], START.to_vec());
            assert!(!r.along_path.collision && r.along_path.step <= DENSE_STEP + 1e-12);
            let end = r.waypoints.last().expect("a solved path has waypoints").sample;
            assert!(end.measures.goal_distance <= p.goal_tolerance + 1e-9);
            // The peak guarantee, where the danger-blind search solved: its plan, as searched,
            // is a candidate, and no choice is above its peak (or it is the plan returned).
            if let (true, Some(im)) = (solved(Origin::DangerBlind), &safe.improvement) {
                let blind = im.candidates.iter().find(|c| c.origin == Origin::DangerBlind && !c.improved);
                let peak = blind.expect("the danger-blind plan is a candidate").max_danger;
                assert!(r.along_path.max_danger <= peak + 1e-12, "{max_time} s");
            }
        }
    }
}

#[test]
fn a_portfolio_with_no_time_left_chooses_among_the_searched_plans_as_they_were_searched() {
    let p = problem();
    let c = cost(&p);
    let s = settings(1e9);
    let sm = s.smoothing_settings();
    let searched = plan_best_first(&p, &START, &c, &s, sm.as_ref()).unwrap();
    let blind = plan_best_first(&p, &START, &c, &s.danger_blind(), sm.as_ref()).unwrap();
    assert_eq!((searched.status, blind.status), (Status::Solved, Status::Solved));
    let spent = PlannerSettings { max_time: f64::MIN_POSITIVE, ..s.clone() };
    let mut result = searched.clone();
    let others = Others { blind: Some(&blind), ..Default::default() };
    let im = improve_plan(&p, &c, &spent, &mut result, others).unwrap().expect("both solved");
    assert_eq!(im.iterations, 0);
    // Each searched plan once, as searched; no straight legs were drawn.
    let mut origins: Vec<(Origin, bool)> = im.candidates.iter().map(|c| (c.origin, c.improved)).collect();
    origins.sort_by_key(|o| o.0.as_str());
    assert_eq!(origins, vec![(Origin::DangerBlind, false), (Origin::Searched, false)]);
    assert_eq!(result.status, Status::Solved);
    assert!(result.path == searched.path || result.path == blind.path);
    assert!(result.along_path.max_danger <= blind.along_path.max_danger + 1e-12);
}

#[test]
fn a_passed_deadline_leaves_the_smoothing_ik_and_settling_undone() {
    let p = problem();
    let c = cost(&p);
    let grid = plan_best_first(&p, &START, &c, &settings(1e9), None).unwrap();
    let mut land = SceneLandscape::new(&p);
    let samples: Vec<Sample> = grid.path.iter().map(|q| land.sample(q)).collect();
    let sm = settings(1e9).smoothing_settings().expect("smoothing is on by default");
    let passed = Deadline::after(-1.0);
    let (kept, _) = smooth_until(&mut land, &c, &grid.path, &samples, &sm, &passed).unwrap();
    assert_eq!(kept, grid.path);
    let (open, _) = smooth_until(&mut land, &c, &grid.path, &samples, &sm, &Deadline::never()).unwrap();
    assert_eq!(open, smooth(&mut land, &c, &grid.path, &samples, &sm).unwrap().0);
    assert!(open.len() < grid.path.len(), "the smoother shortcuts this path");
    // The numeric IK starts no start past its time; with time it finds the solutions.
    let robot = &p.robot;
    let goal = IkGoal { position: [0.45, 0.30, 0.05], orientation: None };
    let none = IkSettings { max_time: -1.0, ..IkSettings::default() };
    assert!(solve_with(robot, &goal, &START, 3, &none, IkMethod::Numeric).unwrap().is_empty());
    assert!(!solve_with(robot, &goal, &START, 3, &IkSettings::default(), IkMethod::Numeric)
        .unwrap()
        .is_empty());
    // Goal postures past the deadline stay the IK solutions, unsettled.
    let ik = IkSettings::default();
    let raw = goal_postures(&p, &START, &c, &PlannerSettings { improve_iterations: 0, ..settings(1e9) }, &ik);
    let late = PlannerSettings { max_time: f64::MIN_POSITIVE, ..settings(1e9) };
    assert_eq!(goal_postures(&p, &START, &c, &late, &ik).unwrap(), raw.unwrap());
    let settled = goal_postures(&p, &START, &c, &settings(1e9), &ik).unwrap();
    assert!(settled.iter().zip(goal_postures(&p, &START, &c, &late, &ik).unwrap()).any(|(a, b)| a.q != b.q));
}

#[test]
fn a_forward_leg_that_does_not_reach_the_il_returns_its_own_path_not_one_joined_to_the_goal() {
    // Too few expansions for the forward leg (the backwards one takes 2 here): the result is
    // the forward search's own partial path (checked edges only), not that path joined to the
    // backwards leg by a straight connector nobody checked, and no time is spent joining it.
    let p = problem();
    let c = cost(&p);
    let s = PlannerSettings { max_expansions: 40, ..PlannerSettings::paper() };
    let sm = s.smoothing_settings();
    let (r, b) = plan_with_backwards(&p, &START, &c, &s, sm.as_ref(), &IkSettings::default()).unwrap();
    assert_ne!(r.status, Status::Solved);
    assert!(b.backward_expansions > 0 && b.forward_expansions == 40, "{b:?}");
    assert!(!b.used && b.reason.contains("forward search to the IL"), "{}", b.reason);
    let goal = &b.candidates[b.chosen.expect("a goal posture")].q;
    assert_ne!(r.path.last().unwrap(), goal, "the path ends in the goal posture: joined");
    assert_eq!(r.path.len(), r.waypoints.len());
    assert_eq!(r.expansions, b.backward_expansions + b.forward_expansions);
}

#[test]
fn a_bad_two_stage_setting_is_an_error_whatever_the_budget() {
    // The danger-blind search runs first and single-stage: the two-stage settings are still
    // checked before it, so a 1 ns budget (spent after it) gives the error a long one gives.
    let p = problem();
    let c = cost(&p);
    for max_time in [1e-9, 10.0] {
        let mut s = settings(max_time);
        s.stages.threshold = 2.0;
        let err = plan_safe(&p, &START, &c, &s, true, &IkSettings::default()).unwrap_err();
        assert!(err.to_string().contains("stages.threshold"), "{err}");
    }
}
