//! The paper's simulation claims (Sec. 5) on a PUMA560 scene built in the engine: a seated
//! person in front of the arm, a box beside them, and a hand-over at the person's right hand.
//! The claims are the published algorithm's: every plan here uses `PlannerSettings::paper()`.

use safeplan::cost::Weights;
use safeplan::planning::{
    plan_best_first, Goal, PlanResult, PlannerSettings, Problem, SmoothingSettings, Status,
};

mod common;
use common::handover::{cost, problem, START};

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

fn no_danger() -> PlannerSettings {
    PlannerSettings {
        two_stage: false,
        single_stage: Some(Weights::new(0.7, 0.2, 0.0)),
        ..PlannerSettings::paper()
    }
}

fn inertia(r: &PlanResult, from: f64) -> f64 {
    let skip = (r.waypoints.len() as f64 * from) as usize;
    mean(r.waypoints.iter().skip(skip).map(|w| w.sample.measures.inertia))
}

fn com_distance(r: &PlanResult, from: f64) -> f64 {
    let skip = (r.waypoints.len() as f64 * from) as usize;
    mean(r.waypoints.iter().skip(skip).map(|w| w.sample.measures.com_distance))
}

#[test]
fn safe_path_keeps_the_com_farther_and_the_inertia_lower_than_best_first_without_danger() {
    // Sec. 5, Fig. 9: "the danger criterion pushes the CoM of the robot away from the person
    // along the majority of the path, as well as significantly reducing the robot's inertia".
    let p = problem();
    let c = cost(&p);
    let sm = SmoothingSettings::default();
    let safe = plan_best_first(&p, &START, &c, &PlannerSettings::paper(), Some(&sm)).unwrap();
    let plain = plan_best_first(&p, &START, &c, &no_danger(), Some(&sm)).unwrap();
    assert_eq!(safe.status, Status::Solved);
    assert_eq!(plain.status, Status::Solved);
    assert!(
        inertia(&safe, 0.0) < 0.95 * inertia(&plain, 0.0),
        "{} vs {}",
        inertia(&safe, 0.0),
        inertia(&plain, 0.0)
    );
    assert!(com_distance(&safe, 0.0) > com_distance(&plain, 0.0) + 0.1);
    // Near the person: the last third of each path.
    assert!(inertia(&safe, 0.67) < inertia(&plain, 0.67));
    assert!(com_distance(&safe, 0.67) > com_distance(&plain, 0.67));
}

#[test]
fn two_stage_search_expands_fewer_nodes_than_one_stage_with_the_same_terms() {
    let p = problem();
    let c = cost(&p);
    let two = plan_best_first(&p, &START, &c, &PlannerSettings::paper(), None).unwrap();
    let one = plan_best_first(
        &p,
        &START,
        &c,
        &PlannerSettings { two_stage: false, ..PlannerSettings::paper() },
        None,
    )
    .unwrap();
    assert_eq!(two.status, Status::Solved);
    assert!(two.expansions * 2 < one.expansions, "{} vs {}", two.expansions, one.expansions);
}

#[test]
fn no_planner_returns_a_path_that_collides_between_waypoints() {
    let p = problem();
    let c = cost(&p);
    let mut land = safeplan::planning::SceneLandscape::new(&p);
    for settings in [PlannerSettings::paper(), no_danger()] {
        let r = plan_best_first(&p, &START, &c, &settings, Some(&SmoothingSettings::default())).unwrap();
        for pair in r.path.windows(2) {
            for k in 0..=20 {
                let t = k as f64 / 20.0;
                let q: Vec<f64> = pair[0].iter().zip(&pair[1]).map(|(a, b)| a + t * (b - a)).collect();
                assert!(!safeplan::planning::Landscape::sample(&mut land, &q).collision);
            }
        }
    }
}

/// Fig. 10: the goal is the person's hand, close to the forearm, torso and legs, so it lies
/// within the obstacles' influence distance; the initial pose is the reverse of the final one.
fn enclosed_goal_problem() -> Problem {
    let mut p = problem();
    p.goal = Goal::Position([0.53, 0.27, 0.02]);
    p
}

const REVERSED_START: [f64; 6] = [0.0, 2.9, -2.7, 0.0, 0.0, 0.0];

#[test]
fn backwards_search_expands_fewer_nodes_and_joins_a_continuous_free_path() {
    use safeplan::ik::IkSettings;
    use safeplan::planning::plan_with_backwards;
    let p = enclosed_goal_problem();
    let c = cost(&p);
    let settings = PlannerSettings { max_expansions: 300_000, max_time: 60.0, ..PlannerSettings::paper() };
    let (back, report) =
        plan_with_backwards(&p, &REVERSED_START, &c, &settings, None, &IkSettings::default()).unwrap();
    assert!(report.used, "{}", report.reason);
    assert_eq!(back.status, Status::Solved);
    let forward = plan_best_first(&p, &REVERSED_START, &c, &settings, None).unwrap();
    println!(
        "backwards + forwards: {} + {} expansions; forward only: {} ({})",
        report.backward_expansions,
        report.forward_expansions,
        forward.expansions,
        forward.status.as_str()
    );
    assert!(back.expansions < forward.expansions);
    // Continuous in joint space: no step larger than the grid resolution.
    for pair in back.path.windows(2) {
        let step = pair[0].iter().zip(&pair[1]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(step <= settings.resolution + 1e-9, "step {step}");
    }
    let mut land = safeplan::planning::SceneLandscape::new(&p);
    for pair in back.path.windows(2) {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let q: Vec<f64> = pair[0].iter().zip(&pair[1]).map(|(a, b)| a + t * (b - a)).collect();
            assert!(!safeplan::planning::Landscape::sample(&mut land, &q).collision);
        }
    }
    // The chosen IK solution has the lowest danger among the collision-free candidates.
    let chosen = report.chosen.unwrap();
    for cand in report.candidates.iter().filter(|c| !c.collision) {
        assert!(report.candidates[chosen].danger <= cand.danger);
    }
    // Sec. 5: "posture correction is performed during low danger sections of the path".
    let zero_at = back.waypoints.iter().position(|w| w.terms.posture == 0.0).unwrap();
    let peak = back
        .waypoints
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.terms.danger.total_cmp(&b.1.terms.danger))
        .unwrap()
        .0;
    println!("posture zero at waypoint {zero_at}, danger peaks at {peak} of {}", back.path.len());
    assert!(zero_at <= peak);
}
