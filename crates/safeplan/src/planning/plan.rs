//! Planning one segment of a task on a real scene: checks, the two-stage best-first search,
//! smoothing per stage, the safe planner (`plan_safe`: the search, then the portfolio of
//! improved candidates), and the baselines on the same cost code.

use crate::cost::{Cost, Weights};
use crate::error::{Error, Result};
use crate::planning::best_first::best_first;
use crate::planning::deadline::Deadline;
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::path_metrics::{measure_along, measure_path, DENSE_STEP};
use crate::planning::potential_field::{potential_field, PotentialFieldSettings};
use crate::planning::reach::Reach;
use crate::planning::result::{PlanResult, Status, Waypoint};
use crate::planning::scene::{Goal, Problem, SceneLandscape};
use crate::planning::segment::span;
use crate::planning::settings::PlannerSettings;
use crate::planning::smoothing::{smooth, smooth_until, SmoothingSettings};

fn check_start(problem: &Problem, land: &mut SceneLandscape, start: &[f64]) -> Result<()> {
    problem.validate()?;
    problem.robot.check_configuration(start, "start")?;
    let s = land.sample(start);
    if s.collision {
        return Err(Error::input("start", format!("{start:?}"), "the start configuration is in collision"));
    }
    Ok(())
}

/// Whether the goal is a position beyond the arm's reach (`Reach`): no IK or search can
/// reach it.
pub(crate) fn beyond_reach(problem: &Problem) -> bool {
    let Goal::Position(goal) = problem.goal else { return false };
    !Reach::of(&problem.robot).may_reach(goal, problem.goal_tolerance)
}

/// The result `unreachable` when the goal is a position beyond the arm's reach (`Reach`):
/// the path is the start alone. `None` when the goal may be reachable.
pub fn unreachable(problem: &Problem, start: &[f64], cost: &Cost) -> Result<Option<PlanResult>> {
    if !beyond_reach(problem) {
        return Ok(None);
    }
    let clock = std::time::Instant::now();
    let mut land = SceneLandscape::new(problem);
    check_start(problem, &mut land, start)?;
    let sample = land.sample(start);
    let path = vec![start.to_vec()];
    Ok(Some(PlanResult {
        status: Status::Unreachable,
        along_path: measure_along(problem, cost, &path),
        path,
        waypoints: vec![Waypoint::new(cost, &Weights::new(1.0, 1.0, 1.0), sample)],
        stage2_index: None,
        expansions: 0,
        evaluations: land.samples,
        nanoseconds: clock.elapsed().as_nanos() as u64,
    }))
}

/// Best-first (two-stage unless `settings.two_stage` is false) from `start`, then, when
/// `smoothing` is given, each stage's stretch shortcut on its own so the switch stays put.
/// The whole call (checks, search, smoothing) keeps to `settings.max_time` (`Deadline`), but
/// for the dense measure of the path it returns.
pub fn plan_best_first(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    smoothing: Option<&SmoothingSettings>,
) -> Result<PlanResult> {
    plan_best_first_along(problem, start, cost, settings, smoothing, Along::Measured)
}

/// `plan_best_first` with `along_path` measured as `along` says.
pub(crate) fn plan_best_first_along(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    smoothing: Option<&SmoothingSettings>,
    along: Along,
) -> Result<PlanResult> {
    on_scene(problem, start, cost, settings.max_time, along, |land, deadline| {
        search_and_smooth(land, start, cost, settings, smoothing, problem.active_joints, deadline)
    })
}

fn search_and_smooth(
    land: &mut SceneLandscape,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    smoothing: Option<&SmoothingSettings>,
    active: usize,
    deadline: &Deadline,
) -> Result<PlanResult> {
    let mut result = best_first(land, start, cost, &settings.within(deadline), active)?;
    // The smoother leaves the dense measure that follows its time.
    let smoothed_by = deadline.earlier_by(measure_time(&result, land.samples));
    if let Some(sm) = smoothing.filter(|_| !smoothed_by.passed()) {
        smooth_result(land, cost, settings, sm, &mut result, &smoothed_by)?;
    }
    Ok(result)
}

/// What the dense measure of `result`'s path takes [s], estimated high: its samples
/// `DENSE_STEP` apart (shortcuts do not add to them) at the search's own time per sample it
/// measured (`measured`: the landscape's count, not the evaluations, which count the cells
/// the search's memory answered too; a search's sample also certified an edge, as a dense
/// one does not).
fn measure_time(result: &PlanResult, measured: usize) -> f64 {
    let samples: f64 = result.path.windows(2).map(|w| (span(&w[0], &w[1]) / DENSE_STEP).ceil()).sum();
    let per_evaluation = result.nanoseconds as f64 * 1e-9 / measured.max(1) as f64;
    (samples + 1.0) * per_evaluation
}

/// Whether `on_scene` measures the returned path densely (`PlanResult::along_path`).
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Along {
    /// Measured.
    Measured,
    /// Left `PathMetrics::UNMEASURED`: a path joined into a longer one and measured there
    /// (the backwards search's forward leg), so its own dense measure (a tenth of the plan's
    /// time) is not taken twice.
    Unmeasured,
    /// Measured unless the search did not solve and its time is spent: one search of the safe
    /// planner, which measures the result it returns (`safe::plan_safe`), so a search the
    /// budget cut costs no measure past the deadline.
    UnlessCut,
}

impl Along {
    /// Whether a result of `status` is measured when `deadline` is where it is now.
    pub(crate) fn measures(self, status: Status, deadline: &Deadline) -> bool {
        match self {
            Along::Measured => true,
            Along::Unmeasured => false,
            Along::UnlessCut => status == Status::Solved || !deadline.passed(),
        }
    }
}

/// How each planner of this file runs: the result `unreachable` when the goal is out of
/// reach; else `plan` on the scene's landscape once the start is checked, given the deadline
/// `max_time` [s] from the call, with the landscape's evaluations, (when `along` says so)
/// the measures along the returned path, and the whole call's wall time.
fn on_scene(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    max_time: f64,
    along: Along,
    plan: impl FnOnce(&mut SceneLandscape, &Deadline) -> Result<PlanResult>,
) -> Result<PlanResult> {
    let deadline = Deadline::after(max_time);
    if let Some(r) = unreachable(problem, start, cost)? {
        return Ok(r);
    }
    let mut land = SceneLandscape::new(problem);
    check_start(problem, &mut land, start)?;
    let mut result = plan(&mut land, &deadline)?;
    result.evaluations = land.samples;
    if along.measures(result.status, &deadline) {
        result.along_path = measure_path(&mut land, cost, &result.path, DENSE_STEP);
    }
    result.nanoseconds = deadline.elapsed_ns();
    Ok(result)
}

fn weights_of(settings: &PlannerSettings, stage2: bool) -> Weights {
    match (settings.two_stage, stage2) {
        (false, _) => settings.single_weights(),
        (true, true) => settings.stages.stage2,
        (true, false) => settings.stages.stage1,
    }
}

fn smooth_result(
    land: &mut SceneLandscape,
    cost: &Cost,
    settings: &PlannerSettings,
    sm: &SmoothingSettings,
    result: &mut PlanResult,
    deadline: &Deadline,
) -> Result<()> {
    let samples: Vec<Sample> = result.waypoints.iter().map(|w| w.sample).collect();
    let split = result.stage2_index.unwrap_or(result.path.len() - 1);
    let (p1, s1) = smooth_until(land, cost, &result.path[..=split], &samples[..=split], sm, deadline)?;
    let (mut path, mut all) = (p1, s1);
    let mut stage2_index = None;
    if result.stage2_index.is_some() {
        let (p2, s2) = smooth_until(land, cost, &result.path[split..], &samples[split..], sm, deadline)?;
        stage2_index = Some(path.len() - 1);
        path.extend(p2.into_iter().skip(1));
        all.extend(s2.into_iter().skip(1));
    }
    let boundary = stage2_index.unwrap_or(usize::MAX);
    result.waypoints = all
        .iter()
        .enumerate()
        .map(|(i, s)| Waypoint::new(cost, &weights_of(settings, i > boundary), *s))
        .collect();
    result.path = path;
    result.stage2_index = stage2_index;
    Ok(())
}

/// Khatib's potential-field planner on the same scene and cost code; with `smoothing`, its
/// dense descent is shortcut by the same smoother as the grid paths (same bounds).
pub fn plan_potential_field(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PotentialFieldSettings,
    smoothing: Option<&SmoothingSettings>,
) -> Result<PlanResult> {
    on_scene(problem, start, cost, f64::INFINITY, Along::Measured, |land, _| {
        let mut r = potential_field(land, start, cost, settings, problem.active_joints)?;
        if let Some(sm) = smoothing {
            let samples: Vec<Sample> = r.waypoints.iter().map(|w| w.sample).collect();
            let (path, all) = smooth(land, cost, &r.path, &samples, sm)?;
            let weights = Weights::new(settings.attractive_gain, settings.repulsive_gain, 0.0);
            r.waypoints = all.iter().map(|s| Waypoint::new(cost, &weights, *s)).collect();
            r.path = path;
        }
        Ok(r)
    })
}

/// Every measure and term at each configuration of `qs` (rows of `dof` values), for plots.
pub fn evaluate(problem: &Problem, qs: &[f64], cost: &Cost) -> Result<Vec<Waypoint>> {
    let mut land = SceneLandscape::new(problem);
    let dof = land.dof();
    crate::batch::check_batch(&problem.robot, qs)?;
    let w = Weights::new(1.0, 1.0, 1.0);
    Ok(qs.chunks_exact(dof).map(|q| Waypoint::new(cost, &w, land.sample(q))).collect())
}
