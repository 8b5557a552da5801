//! The safe planner's entry point, `plan_safe`: the search (`plan`, or `backwards` with the
//! backwards search of Sec. 4), then the portfolio of improved candidates (`portfolio`). Above
//! `plan` and `backwards`, so neither imports the other's caller.

use std::time::Instant;

use crate::cost::Cost;
use crate::error::Result;
use crate::ik::IkSettings;
use crate::planning::backwards::{goal_postures, lowest_danger, plan_with_backwards, BackwardsReport};
use crate::planning::plan::plan_best_first;
use crate::planning::portfolio::{improve_plan, ImproveReport, Others};
use crate::planning::result::{PlanResult, Status};
use crate::planning::scene::{Goal, Problem};
use crate::planning::settings::PlannerSettings;

/// What the safe planner returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SafePlan {
    /// The plan.
    pub result: PlanResult,
    /// What the combined backwards-forwards search did (Sec. 4), when it was asked for.
    pub backwards: Option<BackwardsReport>,
    /// What the portfolio of improved candidates did (`planning::portfolio`), when it ran.
    pub improvement: Option<ImproveReport>,
}

/// The safe planner, as `SafePlanner()` plans in Python: the two-stage search (with the
/// backwards search of Sec. 4 when `backwards`, else forwards only) and its smoother; then,
/// when `settings.improve_iterations` > 0, the danger-blind search of the same problem and,
/// with a relative stage-1 threshold, the two-stage search with the paper's threshold alone,
/// and, for a position goal, the danger-blind and the two-stage search to its goal posture of
/// least danger (`posture_plan`), each with what `max_time` leaves, and the portfolio of improved candidates (`planning::portfolio`),
/// whose choice never has a higher dense peak danger than the danger-blind plan. With
/// `improve_iterations` = 0 (`PlannerSettings::paper`) this is the paper's algorithm alone.
pub fn plan_safe(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    backwards: bool,
    ik: &IkSettings,
) -> Result<SafePlan> {
    let smoothing = settings.smoothing_settings();
    let (mut result, report) = if backwards {
        let (r, b) = plan_with_backwards(problem, start, cost, settings, smoothing.as_ref(), ik)?;
        (r, Some(b))
    } else {
        (plan_best_first(problem, start, cost, settings, smoothing.as_ref())?, None)
    };
    if settings.improve_iterations == 0 || result.status == Status::Unreachable {
        return Ok(SafePlan { result, backwards: report, improvement: None });
    }
    let left = (settings.max_time - result.nanoseconds as f64 * 1e-9).max(f64::MIN_POSITIVE);
    let blind_settings = PlannerSettings { max_time: left, ..settings.danger_blind() };
    let blind = plan_best_first(problem, start, cost, &blind_settings, smoothing.as_ref())?;
    // The paper's stage 1 (absolute threshold alone): a second, often shorter, safe route.
    let paper = if settings.two_stage && settings.relative_threshold > 0.0 {
        let left = (left - blind.nanoseconds as f64 * 1e-9).max(f64::MIN_POSITIVE);
        let ps = PlannerSettings { relative_threshold: 0.0, max_time: left, ..settings.clone() };
        Some(plan_best_first(problem, start, cost, &ps, smoothing.as_ref())?)
    } else {
        None
    };
    // The lowest-danger goal posture (ours): the peak of most paths is at their end, where the
    // searches arrive in whatever posture the route gives; the danger-blind route to the goal
    // posture of least danger (every IK branch settled in the goal set) is one more candidate.
    let spent = blind.nanoseconds + paper.as_ref().map_or(0, |p| p.nanoseconds);
    let left = (left - spent as f64 * 1e-9).max(f64::MIN_POSITIVE);
    let posture = posture_plan(problem, start, cost, settings, report.as_ref(), ik, left)?;
    let others = Others {
        blind: Some(&blind),
        paper: paper.as_ref(),
        posture: posture.as_ref().map(|p| &p.0),
        staged_posture: posture.as_ref().map(|p| &p.1),
    };
    let improvement = improve_plan(problem, cost, settings, &mut result, others)?;
    Ok(SafePlan { result, backwards: report, improvement })
}

/// The danger-blind and the two-stage search (within `max_time` [s] together) from `start` to
/// the collision-free goal posture of least danger of a position goal: the backwards search's
/// settled IK solutions when it ran, else those found here (their time is in the danger-blind
/// result's `nanoseconds`). `None` for other goals or when no posture is free.
fn posture_plan(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    backwards: Option<&BackwardsReport>,
    ik: &IkSettings,
    max_time: f64,
) -> Result<Option<(PlanResult, PlanResult)>> {
    if !matches!(problem.goal, Goal::Position(_)) {
        return Ok(None);
    }
    let clock = Instant::now();
    let found;
    let cands = match backwards {
        Some(b) if !b.candidates.is_empty() => &b.candidates,
        _ => {
            found = goal_postures(problem, start, cost, settings, ik)?;
            &found
        }
    };
    let Some(i) = lowest_danger(cands) else { return Ok(None) };
    // Finding the posture counts against the budget, as the danger-blind search's time.
    let found_ns = clock.elapsed().as_nanos() as u64;
    let max_time = (max_time - found_ns as f64 * 1e-9).max(f64::MIN_POSITIVE);
    let goal = Goal::Configuration(cands[i].q.clone());
    let to_posture = Problem { goal_tolerance: settings.tolerance_for(&goal), goal, ..problem.clone() };
    let smoothing = settings.smoothing_settings();
    let blind = PlannerSettings { max_time, ..settings.danger_blind() };
    let mut blind = plan_best_first(&to_posture, start, cost, &blind, smoothing.as_ref())?;
    blind.nanoseconds += found_ns;
    let left = (max_time - blind.nanoseconds as f64 * 1e-9).max(f64::MIN_POSITIVE);
    let staged = PlannerSettings { max_time: left, ..settings.clone() };
    let staged = plan_best_first(&to_posture, start, cost, &staged, smoothing.as_ref())?;
    Ok(Some((blind, staged)))
}
