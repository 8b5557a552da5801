//! The safe planner's entry point, `plan_safe`: the searches (`plan`, and `backwards` with the
//! backwards search of Sec. 4), then the portfolio of improved candidates (`portfolio`). Above
//! `plan` and `backwards`, so neither imports the other's caller.
//!
//! `settings.max_time` bounds the whole call (`Deadline`): reach bound, IK, goal-posture
//! settling, every search with its smoothing, the portfolio. The default planner is anytime:
//! each step gets what the deadline leaves, and once it has passed no further search or
//! improvement starts; what still runs is the dense measure of a solved search's path, the
//! portfolio's entry of the solved plans as searched (a sample per waypoint) and the choice.
//! What runs past a step's last check is kept small: a search stops when its next expansion
//! would end past the deadline (the mean expansion so far, the clock read every expansion), a
//! goal-posture settling reads it once a sweep of its directions, a backwards search whose
//! forward leg did not reach the IL returns that leg without joining and measuring it; and the
//! call's deadline keeps back `deadline::RESERVE_SHARE` of a finite `max_time` (at most
//! `RESERVE_MAX`) for the rest (a search's set-up, the portfolio's choice, the result), so a
//! 3 ms budget on the PUMA hand-over ends at ~2.9-3.0 ms. The order puts first what a tight
//! budget most needs:
//!
//! 1. the danger-blind search (one stage, W_D = 0): the quickest to solve (on the PUMA
//!    hand-over 36 expansions, a third to two thirds of the paper preset's time, measured in
//!    one run; the fastest two-stage search with the default's self-collision check, ~620
//!    expansions, takes 1.6 times the paper preset's, over 3 ms), so a tight budget still
//!    returns a solved path, and the plan whose dense peak danger bounds every choice of the
//!    portfolio;
//! 2. the two-stage search (backwards when asked, Sec. 4). With a relative stage-1 threshold
//!    its stage 1 gets a tenth of what is left (`PlannerSettings::stage1_time`), then falls back
//!    to the paper's threshold, so under a tight budget it is the quicker of the two two-stage
//!    searches (from the hand-over's reversed start, given 5 ms, ~620 expansions; unbudgeted
//!    20 509, its relative stage 1 chasing its preference; the paper's threshold alone,
//!    forwards, 1 404);
//! 3. the two-stage search with the paper's threshold alone;
//! 4. for a position goal, the danger-blind and the two-stage search to the goal posture of
//!    least danger;
//! 5. the portfolio (`portfolio::improve_plan`), improving candidates while time remains; the
//!    searched plans it has no time to improve enter as searched.
//!
//! `SafePlan::searches` lists the searches that ran. **The peak guarantee** (the returned
//! path's dense peak danger is never above the danger-blind plan's) holds when the
//! danger-blind search solved; where the budget ran out before it did, whatever solved is
//! returned with no such bound. Without a time budget (`max_time` beyond what the searches
//! take, as the benchmarks set it) the order changes nothing: each search is deterministic,
//! none reads another's result, and no decision depends on the clock.

use crate::cost::Cost;
use crate::error::Result;
use crate::ik::IkSettings;
use crate::planning::backwards::{goal_postures, lowest_danger, plan_with_backwards_along, BackwardsReport};
use crate::planning::deadline::Deadline;
use crate::planning::path_metrics::measure_along;
use crate::planning::plan::{beyond_reach, plan_best_first_along, Along};
use crate::planning::portfolio::{improve_plan, ImproveReport, Origin, Others};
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
    /// Every search that ran, in the order it ran (module doc); under a tight `max_time` the
    /// later ones are missing. The peak guarantee holds where the `DangerBlind` one solved.
    pub searches: Vec<SearchReport>,
}

/// One search the safe planner ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchReport {
    /// Which search: the origin its plan enters the portfolio with (`Origin`).
    pub origin: Origin,
    /// Whether it searched in two stages (`PlannerSettings::two_stage`): the danger-blind
    /// searches do not.
    pub two_stage: bool,
    /// How it ended.
    pub status: Status,
    /// Nodes it expanded.
    pub expansions: usize,
    /// Its wall time [ns].
    pub nanoseconds: u64,
}

impl SearchReport {
    fn of(origin: Origin, two_stage: bool, r: &PlanResult) -> SearchReport {
        SearchReport {
            origin,
            two_stage,
            status: r.status,
            expansions: r.expansions,
            nanoseconds: r.nanoseconds,
        }
    }
}

/// The safe planner, as `SafePlanner()` plans in Python: with `settings.improve_iterations` =
/// 0 (`PlannerSettings::paper`), the paper's algorithm alone: the two-stage search (with the
/// backwards search of Sec. 4 when `backwards`, else forwards only) and its smoother. Else, in
/// the order of the module doc and while `max_time` lasts: the danger-blind search of the same
/// problem, the two-stage search, with a relative stage-1 threshold the two-stage search with
/// the paper's threshold alone, for a position goal the danger-blind and the two-stage search
/// to its goal posture of least danger (`posture_plan`), and the portfolio of improved
/// candidates (`planning::portfolio`), whose choice never has a higher dense peak danger than
/// the danger-blind plan when that search solved.
pub fn plan_safe(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    backwards: bool,
    ik: &IkSettings,
) -> Result<SafePlan> {
    // Every search's settings are checked before any runs: whether a bad two-stage setting is
    // an error must not depend on whether the budget lasted past the danger-blind search.
    settings.validate(problem.robot.dof())?;
    cost.validate()?;
    if settings.two_stage {
        settings.stages.validate_for(cost.criterion())?;
    }
    let deadline = Deadline::reserving(settings.max_time);
    let run = Searches { problem, start, cost, settings, ik, deadline: &deadline };
    // The paper's algorithm, or a goal beyond reach, which the search answers before any IK.
    if settings.improve_iterations == 0 || beyond_reach(problem) {
        let (result, report) = run.two_stage(settings, backwards, Along::Measured)?;
        let searches = vec![SearchReport::of(Origin::Searched, settings.two_stage, &result)];
        return Ok(SafePlan { result, backwards: report, improvement: None, searches });
    }
    let blind = run.one(&settings.danger_blind(), problem)?;
    let mut searches = vec![SearchReport::of(Origin::DangerBlind, false, &blind)];
    if deadline.passed() {
        return Ok(run.finish(blind, None, None, searches));
    }
    let (mut result, report) = run.two_stage(settings, backwards, Along::UnlessCut)?;
    searches.push(SearchReport::of(Origin::Searched, settings.two_stage, &result));
    // The paper's stage 1 (absolute threshold alone): a second, often shorter, safe route.
    let paper = if settings.two_stage && settings.relative_threshold > 0.0 && !deadline.passed() {
        let p = run.one(&PlannerSettings { relative_threshold: 0.0, ..settings.clone() }, problem)?;
        searches.push(SearchReport::of(Origin::PaperStages, true, &p));
        Some(p)
    } else {
        None
    };
    // The lowest-danger goal posture (ours): the peak of most paths is at their end, where the
    // searches arrive in whatever posture the route gives; the danger-blind route to the goal
    // posture of least danger (every IK branch settled in the goal set) is one more candidate.
    let posture = if deadline.passed() { None } else { run.posture_plan(report.as_ref(), &mut searches)? };
    let others = Others {
        blind: Some(&blind),
        paper: paper.as_ref(),
        posture: posture.as_ref().map(|p| &p.0),
        staged_posture: posture.as_ref().and_then(|p| p.1.as_ref()),
    };
    let improvement = improve_plan(problem, cost, &settings.within(&deadline), &mut result, others)?;
    Ok(run.finish(result, report, improvement, searches))
}

/// The searches of one `plan_safe` call, each given what `deadline` leaves.
struct Searches<'a> {
    problem: &'a Problem,
    start: &'a [f64],
    cost: &'a Cost,
    settings: &'a PlannerSettings,
    ik: &'a IkSettings,
    deadline: &'a Deadline,
}

impl Searches<'_> {
    /// The two-stage search under `settings`, backwards (Sec. 4) when `backwards`.
    fn two_stage(
        &self,
        settings: &PlannerSettings,
        backwards: bool,
        along: Along,
    ) -> Result<(PlanResult, Option<BackwardsReport>)> {
        let (problem, start, cost) = (self.problem, self.start, self.cost);
        let (within, smoothing) = (settings.within(self.deadline), settings.smoothing_settings());
        if backwards {
            let (r, b) =
                plan_with_backwards_along(problem, start, cost, &within, smoothing.as_ref(), self.ik, along)?;
            Ok((r, Some(b)))
        } else {
            Ok((plan_best_first_along(problem, start, cost, &within, smoothing.as_ref(), along)?, None))
        }
    }

    /// One forward search of `problem` under `settings`.
    fn one(&self, settings: &PlannerSettings, problem: &Problem) -> Result<PlanResult> {
        let smoothing = settings.smoothing_settings();
        let within = settings.within(self.deadline);
        plan_best_first_along(problem, self.start, self.cost, &within, smoothing.as_ref(), Along::UnlessCut)
    }

    /// The danger-blind and (while time remains) the two-stage search from the start to the
    /// collision-free goal posture of least danger of a position goal: the backwards search's
    /// settled IK solutions when it ran, else those found here (their time is in the
    /// danger-blind search's `nanoseconds`). `None` for other goals or when no posture is free.
    fn posture_plan(
        &self,
        backwards: Option<&BackwardsReport>,
        searches: &mut Vec<SearchReport>,
    ) -> Result<Option<(PlanResult, Option<PlanResult>)>> {
        let (problem, settings) = (self.problem, self.settings);
        if !matches!(problem.goal, Goal::Position(_)) {
            return Ok(None);
        }
        let found_at = Deadline::after(0.0);
        let found;
        let cands = match backwards {
            Some(b) if !b.candidates.is_empty() => &b.candidates,
            _ => {
                found =
                    goal_postures(problem, self.start, self.cost, &settings.within(self.deadline), self.ik)?;
                &found
            }
        };
        let Some(i) = lowest_danger(cands) else { return Ok(None) };
        // Finding the posture counts as the danger-blind search's time.
        let found_ns = found_at.elapsed_ns();
        let goal = Goal::Configuration(cands[i].q.clone());
        let to_posture = Problem { goal_tolerance: settings.tolerance_for(&goal), goal, ..problem.clone() };
        let mut blind = self.one(&settings.danger_blind(), &to_posture)?;
        blind.nanoseconds += found_ns;
        searches.push(SearchReport::of(Origin::GoalPosture, false, &blind));
        if self.deadline.passed() {
            return Ok(Some((blind, None)));
        }
        let staged = self.one(settings, &to_posture)?;
        searches.push(SearchReport::of(Origin::GoalPosture, settings.two_stage, &staged));
        Ok(Some((blind, Some(staged))))
    }

    /// The plan returned: `result` measured densely when its search left it unmeasured (one
    /// the budget cut), with the whole call's wall time.
    fn finish(
        &self,
        mut result: PlanResult,
        backwards: Option<BackwardsReport>,
        improvement: Option<ImproveReport>,
        searches: Vec<SearchReport>,
    ) -> SafePlan {
        if result.along_path.samples == 0 {
            result.along_path = measure_along(self.problem, self.cost, &result.path);
        }
        result.nanoseconds = self.deadline.elapsed_ns();
        SafePlan { result, backwards, improvement, searches }
    }
}
