//! The safe planner as the engine plans it (`plan_safe`): the search, then the portfolio of
//! improved candidates, whose choice is never above the danger-blind plan's peak danger; with
//! the paper preset, the paper's algorithm alone.

use safeplan::ik::IkSettings;
use safeplan::planning::backwards::{goal_postures, lowest_danger};
use safeplan::planning::portfolio::SCOUT_SHARE;
use safeplan::planning::{
    measure_path, plan_best_first, plan_safe, plan_with_backwards, Goal, Landscape, Origin, PlannerSettings,
    Problem, Sample, SceneLandscape, Status, DENSE_STEP,
};

mod common;
use common::handover::{cost, problem, START};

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

/// The scene's landscape with every clearance measured exactly: the trait's own
/// `sample_below`, which ignores the cap.
struct Exact<'a>(SceneLandscape<'a>);

impl Landscape for Exact<'_> {
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn limits(&self, joint: usize) -> (f64, f64) {
        self.0.limits(joint)
    }
    fn sample(&mut self, q: &[f64]) -> Sample {
        self.0.sample(q)
    }
    fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
        self.0.edge_is_free(a, b, ca, cb)
    }
    fn at_goal(&self, q: &[f64], sample: &Sample) -> bool {
        self.0.at_goal(q, sample)
    }
}

#[test]
fn the_backwards_plans_dense_measure_is_the_exact_measure_of_its_whole_path_bit_for_bit() {
    // The forward leg is not measured on its own and the dense measure queries clearance only
    // below the least so far: neither may change a bit of what an exact measure gives.
    let (p, s) = (problem(), PlannerSettings::paper());
    let c = cost(&p);
    let smoothing = s.smoothing_settings();
    let (r, report) =
        plan_with_backwards(&p, &START, &c, &s, smoothing.as_ref(), &IkSettings::default()).unwrap();
    assert!(report.used, "{}", report.reason);
    assert_eq!(r.status, Status::Solved);
    let exact = measure_path(&mut Exact(SceneLandscape::new(&p)), &c, &r.path, DENSE_STEP);
    assert_eq!(r.along_path, exact);
    assert!(exact.min_clearance.is_finite() && exact.samples > r.path.len());
    // Each waypoint keeps the danger inputs and clearance the scene's landscape measures
    // there (the forward leg's samples are reused, not measured again).
    let mut land = SceneLandscape::new(&p);
    for (q, w) in r.path.iter().zip(&r.waypoints) {
        let (fresh, kept) = (land.sample(q), w.sample);
        assert_eq!((fresh.collision, fresh.tool), (kept.collision, kept.tool));
        let m = |s: &Sample| (s.measures.obstacle_distance, s.measures.inertia, s.measures.com_distance);
        assert_eq!(m(&fresh), m(&kept));
    }
}

#[test]
fn the_goal_posture_candidate_ends_on_the_least_danger_free_goal_posture() {
    let (p, s) = (problem(), settings());
    let c = cost(&p);
    let ik = IkSettings::default();
    let postures = goal_postures(&p, &START, &c, &s, &ik).unwrap();
    let best = lowest_danger(&postures).expect("the hand-over has a free IK solution");
    assert!(!postures[best].collision);
    for q in postures.iter().filter(|q| !q.collision) {
        assert!(postures[best].danger <= q.danger);
    }
    // The danger-blind search to it ends exactly on it (a configuration goal's final edge).
    let goal = Goal::Configuration(postures[best].q.clone());
    let to = Problem { goal_tolerance: s.tolerance_for(&goal), goal, ..p.clone() };
    let r = plan_best_first(&to, &START, &c, &s.danger_blind(), s.smoothing_settings().as_ref()).unwrap();
    assert_eq!(r.status, Status::Solved);
    assert_eq!(r.path.last(), Some(&postures[best].q));
    // The safe planner still keeps the peak rule with it.
    let safe = plan_safe(&p, &START, &c, &s, false, &ik).unwrap();
    let blind = plan_best_first(&p, &START, &c, &s.danger_blind(), s.smoothing_settings().as_ref()).unwrap();
    assert!(safe.result.along_path.max_danger <= blind.along_path.max_danger + 1e-12);
}
