//! The backwards search of Sec. 4 (Fig. 4): when the goal lies within the obstacles'
//! influence distance, take the IK solutions of the goal, pick the one with the lowest danger,
//! search backwards from it until obstacle influence is minimal (the intermediate location,
//! IL), then search forwards from the start to the IL with the posture potential (eq. 12)
//! added, and join the two paths into one that is continuous in joint space.

use crate::cost::{danger, Cost, Weights};
use crate::error::Result;
use crate::ik::{solve_all, IkGoal, IkSettings};
use crate::planning::best_first::best_first;
use crate::planning::deadline::Deadline;
pub use crate::planning::goal_candidate::Candidate;
use crate::planning::landscape::Landscape;
use crate::planning::path_metrics::measure_along;
use crate::planning::plan::{plan_best_first_along, unreachable, Along};
use crate::planning::result::{PathMetrics, PlanResult, Status, Waypoint};
use crate::planning::scene::{Goal, Posture, Problem, SceneLandscape};
use crate::planning::settings::PlannerSettings;
use crate::planning::smoothing::SmoothingSettings;

/// What the combined search did (Fig. 4).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BackwardsReport {
    /// Whether the backwards search was used.
    pub used: bool,
    /// Why (or why not).
    pub reason: String,
    /// The IK solutions of the goal.
    pub candidates: Vec<Candidate>,
    /// Index of the chosen candidate.
    pub chosen: Option<usize>,
    /// The intermediate location.
    pub intermediate: Option<Vec<f64>>,
    /// Index of the IL in the joined path.
    pub intermediate_index: Option<usize>,
    /// Nodes expanded by the backwards search.
    pub backward_expansions: usize,
    /// Nodes expanded by the forwards search.
    pub forward_expansions: usize,
}

/// Weights of the backwards search (ours): descend the obstacle potential toward clearance.
const BACKWARD_WEIGHTS: Weights = Weights::new(1.0, 1.0, 0.0);

fn candidates(problem: &Problem, start: &[f64], cost: &Cost, ik: &IkSettings) -> Result<Vec<Candidate>> {
    let Goal::Position(p) = problem.goal else { return Ok(Vec::new()) };
    let sols = solve_all(
        &problem.robot,
        &IkGoal { position: p, orientation: None },
        start,
        problem.active_joints,
        ik,
    )?;
    let mut land = SceneLandscape::new(problem);
    Ok(sols
        .into_iter()
        .map(|q| {
            let s = land.sample(&q);
            let dc = danger(&cost.danger, s.measures.inertia, s.measures.com_distance);
            Candidate { q, danger: dc, clearance: s.measures.obstacle_distance, collision: s.collision }
        })
        .collect())
}

/// The IK solutions of a position goal (none for other goals); with the improvement on
/// (`improve_iterations` > 0), each settled in the goal set first (the improved planner's goal
/// postures: the lowest danger the goal-set descent reaches from each branch). Within
/// `settings.max_time` [s]: the numeric IK stops at its first start past it, and the
/// solutions not settled by then stay as IK gave them.
pub fn goal_postures(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    ik: &IkSettings,
) -> Result<Vec<Candidate>> {
    let deadline = Deadline::after(settings.max_time);
    let ik = IkSettings { max_time: ik.max_time.min(settings.max_time), ..*ik };
    let mut cands = candidates(problem, start, cost, &ik)?;
    if settings.improve_iterations > 0 {
        crate::planning::improve::settle_candidates(problem, cost, &settings.within(&deadline), &mut cands);
    }
    Ok(cands)
}

/// The index of the collision-free candidate with the lowest danger.
pub fn lowest_danger(cands: &[Candidate]) -> Option<usize> {
    (0..cands.len())
        .filter(|&i| !cands[i].collision)
        .min_by(|&a, &b| cands[a].danger.total_cmp(&cands[b].danger))
}

/// The forward search alone, with what `deadline` leaves, its wall time counted from the call.
struct ForwardOnly<'a> {
    problem: &'a Problem,
    start: &'a [f64],
    cost: &'a Cost,
    settings: &'a PlannerSettings,
    smoothing: Option<&'a SmoothingSettings>,
    deadline: &'a Deadline,
    along: Along,
}

impl ForwardOnly<'_> {
    fn run(&self, mut report: BackwardsReport) -> Result<(PlanResult, BackwardsReport)> {
        let settings = self.settings.within(self.deadline);
        let mut r = plan_best_first_along(
            self.problem,
            self.start,
            self.cost,
            &settings,
            self.smoothing,
            self.along,
        )?;
        r.nanoseconds = self.deadline.elapsed_ns();
        report.forward_expansions = r.expansions;
        Ok((r, report))
    }
}

/// Plans with the combined backwards-forwards search of Fig. 4, the whole call (IK, the
/// goal-posture settling, both searches, the dense measure) within `settings.max_time`.
pub fn plan_with_backwards(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    smoothing: Option<&SmoothingSettings>,
    ik: &IkSettings,
) -> Result<(PlanResult, BackwardsReport)> {
    plan_with_backwards_along(problem, start, cost, settings, smoothing, ik, Along::Measured)
}

/// `plan_with_backwards` with `along_path` measured as `along` says.
pub(crate) fn plan_with_backwards_along(
    problem: &Problem,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    smoothing: Option<&SmoothingSettings>,
    ik: &IkSettings,
    along: Along,
) -> Result<(PlanResult, BackwardsReport)> {
    let deadline = Deadline::after(settings.max_time);
    problem.validate()?;
    problem.robot.check_configuration(start, "start")?;
    if let Some(r) = unreachable(problem, start, cost)? {
        let report =
            BackwardsReport { reason: "the goal is beyond the arm's reach".into(), ..Default::default() };
        return Ok((r, report));
    }
    let cands = goal_postures(problem, start, cost, &settings.within(&deadline), ik)?;
    let chosen = lowest_danger(&cands);
    let forward = ForwardOnly { problem, start, cost, settings, smoothing, deadline: &deadline, along };
    let mut report = BackwardsReport {
        used: false,
        reason: String::new(),
        candidates: cands.clone(),
        chosen,
        intermediate: None,
        intermediate_index: None,
        backward_expansions: 0,
        forward_expansions: 0,
    };
    let Some(ci) = chosen else {
        report.reason = if cands.is_empty() && deadline.passed() {
            "the time budget ran out before IK found a solution of the goal: forward search only".into()
        } else {
            "no collision-free IK solution of the goal: forward search only".into()
        };
        return forward.run(report);
    };
    if cands[ci].clearance > cost.influence_distance {
        report.reason = format!(
            "the goal configuration is {:.3} m from obstacles, outside the influence distance {:.3} m: forward search only",
            cands[ci].clearance, cost.influence_distance
        );
        return forward.run(report);
    }
    // Backwards: from the chosen goal configuration until obstacle influence vanishes.
    let back_problem =
        Problem { goal: Goal::Clearance(cost.influence_distance), posture: None, ..problem.clone() };
    let back_settings = PlannerSettings {
        two_stage: false,
        single_stage: Some(BACKWARD_WEIGHTS),
        ..settings.within(&deadline)
    };
    let back = {
        let mut land = SceneLandscape::new(&back_problem);
        best_first(&mut land, &cands[ci].q, cost, &back_settings, problem.active_joints)?
    };
    report.backward_expansions = back.expansions;
    if back.status != Status::Solved {
        report.reason = format!("the backwards search ended {}: forward search only", back.status.as_str());
        return forward.run(report);
    }
    let il = back.path.last().cloned().unwrap_or_else(|| cands[ci].q.clone());
    // Forwards: to the IL's tool position, with the posture potential centred on the IL.
    let posture = Posture {
        center: il.clone(),
        half_width: settings.posture_half_width,
        joints: problem.active_joints,
    };
    let il_tool = back.waypoints.last().map_or([0.0; 3], |w| w.sample.tool);
    let fwd_problem = Problem { goal: Goal::Position(il_tool), posture: Some(posture), ..problem.clone() };
    // Its path is measured below, joined to the backwards one.
    let fwd_settings = settings.within(&deadline);
    let fwd = plan_best_first_along(&fwd_problem, start, cost, &fwd_settings, smoothing, Along::Unmeasured)?;
    report.forward_expansions = fwd.expansions;
    if fwd.status != Status::Solved {
        // No route to the IL: the forward search's own (partial, checked) path, not joined to
        // the backwards leg by an unchecked connector, and no time spent measuring one.
        report.reason =
            format!("the forward search to the IL ended {}: its own path, not joined", fwd.status.as_str());
        let along_path = if along.measures(fwd.status, &deadline) {
            measure_along(problem, cost, &fwd.path)
        } else {
            PathMetrics::UNMEASURED
        };
        // D_G of its waypoints is the distance to the segment's goal, not to the IL.
        let mut waypoints = fwd.waypoints.clone();
        if let Goal::Position(g) = problem.goal {
            let stage2 = settings.stages.stage2;
            for (i, w) in waypoints.iter_mut().enumerate() {
                let mut s = w.sample;
                s.measures.goal_distance = crate::math::distance(s.tool, g);
                let late = fwd.stage2_index.is_some_and(|k| i > k) || !settings.two_stage;
                *w = Waypoint::new(cost, if late { &stage2 } else { &settings.stages.stage1 }, s);
            }
        }
        let result = PlanResult {
            waypoints,
            expansions: back.expansions + fwd.expansions,
            evaluations: back.evaluations + fwd.evaluations,
            nanoseconds: deadline.elapsed_ns(),
            along_path,
            ..fwd
        };
        return Ok((result, report));
    }
    report.used = true;
    report.reason = format!(
        "the goal configuration is {:.3} m from obstacles, within the influence distance {:.3} m",
        cands[ci].clearance, cost.influence_distance
    );
    let (path, stage2_index, il_index) = join(&fwd, &back, &il, settings.resolution);
    let mut land = SceneLandscape::new(&fwd_problem);
    let stage2 = settings.stages.stage2;
    let weights_at = |i: usize| {
        if stage2_index.is_some_and(|s| i > s) || !settings.two_stage {
            stage2
        } else {
            settings.stages.stage1
        }
    };
    let waypoints: Vec<Waypoint> = path
        .iter()
        .enumerate()
        .map(|(i, q)| {
            // The forward leg's samples are this landscape's already (a sample is a function
            // of the configuration): only the connector and the backwards leg are measured.
            let mut s = match fwd.waypoints.get(i) {
                Some(w) => w.sample,
                None => land.sample(q),
            };
            // D_G is the distance to the segment's goal, not to the IL.
            if let Goal::Position(g) = problem.goal {
                s.measures.goal_distance = crate::math::distance(s.tool, g);
            }
            Waypoint::new(cost, &weights_at(i), s)
        })
        .collect();
    report.intermediate = Some(il);
    report.intermediate_index = Some(il_index);
    let status = Status::Solved;
    let along_path = if along.measures(status, &deadline) {
        measure_along(problem, cost, &path)
    } else {
        PathMetrics::UNMEASURED
    };
    let result = PlanResult {
        status,
        path,
        waypoints,
        stage2_index,
        expansions: back.expansions + fwd.expansions,
        evaluations: back.evaluations + fwd.evaluations,
        nanoseconds: deadline.elapsed_ns(),
        along_path,
    };
    Ok((result, report))
}

/// Forward path, a straight joint-space connector to the IL in steps of at most `resolution`,
/// then the backwards path reversed (IL to goal).
fn join(
    fwd: &PlanResult,
    back: &PlanResult,
    il: &[f64],
    resolution: f64,
) -> (Vec<Vec<f64>>, Option<usize>, usize) {
    let mut path = fwd.path.clone();
    if let Some(end) = path.last().cloned() {
        let span = end.iter().zip(il).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let n = (span / resolution).ceil() as usize;
        for k in 1..=n {
            let t = k as f64 / n as f64;
            path.push(end.iter().zip(il).map(|(a, b)| a + t * (b - a)).collect());
        }
    }
    let il_index = path.len() - 1;
    path.extend(back.path.iter().rev().skip(1).cloned());
    (path, fwd.stage2_index, il_index)
}
