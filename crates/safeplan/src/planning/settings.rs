//! Settings of the best-first planner. Paper values cite their table; the rest are ours.

use crate::cost::{Criterion, Weights};
use crate::error::{Error, Result};
use crate::planning::deadline::Deadline;
use crate::planning::scene::{Goal, DEFAULT_GOAL_TOLERANCE, DEFAULT_POSTURE_HALF_WIDTH};
use crate::planning::smoothing::SmoothingSettings;

/// Which neighbours of a grid cell the search visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Neighbourhood {
    /// The 2n cells one step along one joint.
    Axis,
    /// All 3^n - 1 cells around (diagonals included).
    Full,
}

impl Neighbourhood {
    /// "axis" or "full".
    pub fn as_str(self) -> &'static str {
        match self {
            Neighbourhood::Axis => "axis",
            Neighbourhood::Full => "full",
        }
    }

    /// The neighbourhood called `name`.
    pub fn parse(name: &str) -> Result<Neighbourhood> {
        match name {
            "full" => Ok(Neighbourhood::Full),
            "axis" => Ok(Neighbourhood::Axis),
            other => Err(Error::input("neighbourhood", other, "expected 'full' (3^n - 1) or 'axis' (2n)")),
        }
    }
}

/// The weights of the two stages (Sec. 3) and the switch condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stages {
    /// Stage 1, danger minimisation: W_D > W_G.
    pub stage1: Weights,
    /// Stage 2, goal seeking: W_G > W_D.
    pub stage2: Weights,
    /// Switch to stage 2 once the danger criterion is below this (Sec. 3).
    pub threshold: f64,
}

impl Stages {
    /// Table 1 (planar arm, Sec. 5): 0.2/0/0.8 then 0.9/0/0.1. Threshold ours.
    pub const TABLE_1: Stages = Stages {
        stage1: Weights::new(0.2, 0.0, 0.8),
        stage2: Weights::new(0.9, 0.0, 0.1),
        threshold: DEFAULT_THRESHOLD,
    };
    /// Table 2 (PUMA560, Sec. 5): 0.1/0.2/0.7 then 0.7/0.2/0.1. Threshold ours.
    pub const TABLE_2: Stages = Stages {
        stage1: Weights::new(0.1, 0.2, 0.7),
        stage2: Weights::new(0.7, 0.2, 0.1),
        threshold: DEFAULT_THRESHOLD,
    };

    /// Checks the threshold against the danger criterion: the product criterion lies in
    /// [0, 1] for safe configurations (Sec. 2.1.2), so its threshold must be at most 1.
    pub fn validate_for(&self, criterion: Criterion) -> Result<()> {
        if criterion == Criterion::Product && self.threshold > 1.0 {
            return Err(Error::input(
                "stages.threshold",
                self.threshold,
                "the product criterion lies in [0, 1] for safe configurations (Sec. 2.1.2): the threshold must be in (0, 1]",
            ));
        }
        Ok(())
    }

    /// Checks the weights and the stage rule of Sec. 3 (W_D > W_G in stage 1, W_G > W_D in
    /// stage 2) and that the threshold is positive.
    pub fn validate(&self) -> Result<()> {
        self.stage1.validate("stages.stage1")?;
        self.stage2.validate("stages.stage2")?;
        if self.stage1.danger <= self.stage1.goal {
            return Err(Error::input(
                "stages.stage1.danger",
                self.stage1.danger,
                format!("stage 1 needs W_D > W_G = {} (Sec. 3)", self.stage1.goal),
            ));
        }
        if self.stage2.goal <= self.stage2.danger {
            return Err(Error::input(
                "stages.stage2.goal",
                self.stage2.goal,
                format!("stage 2 needs W_G > W_D = {} (Sec. 3)", self.stage2.danger),
            ));
        }
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(Error::input("stages.threshold", self.threshold, "must be > 0"));
        }
        Ok(())
    }
}

/// Ours: stage 1 ends when the product danger criterion is below 0.05 (it is 1 at I_max and
/// D_min, eq. 8; an arm at its largest inertia keeps it below 0.05 beyond about 0.8 m of CoM
/// distance with the default D_min and D_max).
pub const DEFAULT_THRESHOLD: f64 = 0.05;

/// Ours: the node budget of a search, about 10 s of the PUMA560's search on this machine.
pub const DEFAULT_MAX_EXPANSIONS: usize = 200_000;
/// Ours: the improvement's budget of trial moves, a few tenths of a second on this machine
/// (0.1-0.4 s on the benchmark's PUMA560, CRS A465 and Panda scenes), well within the paper's
/// "several seconds at most" for the global planner (Sec. 2).
pub const DEFAULT_IMPROVE_ITERATIONS: usize = 4_000;
/// Ours: stage 1 halves the start's danger before seeking the goal (when the start is below
/// the paper's threshold its stage 1 ends at once, and stage 2 weighs danger little).
pub const DEFAULT_RELATIVE_THRESHOLD: f64 = 0.5;
/// Ours: a relative stage 1 may use a tenth of the node budget.
pub const STAGE1_SHARE: f64 = 0.1;
/// Ours: the offset of the progress rule (`PlannerSettings::progress_rule`): stage 2 keeps
/// (D + CLIMB_OFFSET) * goal distance from rising on a danger climb. Without it a parent of
/// no danger at all (a CoM beyond the criterion's reach) would forbid every climb short of the
/// goal; the larger it is, the more a climb from a low danger is let through. Chosen on the
/// safety benchmark's development seeds 5 and 7 (40 scenes each, not the seeds 1 and 2 it
/// reports) from 0.01, 0.003 and 0.001: 0.01 moved few plans (mean median 0.636 -> 0.645 /
/// 0.617 -> 0.616), 0.001 lowered the mean most (0.608 / 0.605) but took the length median
/// to 1.58 / 1.74; 0.003 gave 0.626 / 0.605 with length 1.49 / 1.72 (main 1.42 / 1.65).
pub const CLIMB_OFFSET: f64 = 0.003;
/// Ours: the safe planner returns a path at most 3 times as long as the shortest of its
/// candidates (`planning::portfolio`), so a safer route is not an unbounded detour; a
/// backstop, since the portfolio's rule prices the length itself (P * M^2 * L). Chosen on the
/// safety benchmark's development seeds 5 and 7 (not the seeds 1 and 2 it reports) among 2.5,
/// 3 and 4: 2.5 refused the lower-peak routes the rule pays for, 4 let the median length
/// exceed the 1.5x of the danger-blind plan's on seed 7.
pub const DEFAULT_LENGTH_BOUND: f64 = 3.0;
/// Ours: shortcuts are checked at a quarter of the paper's 0.1 rad grid [rad].
pub const DEFAULT_CHECK_STEP: f64 = 0.025;

/// Settings of the best-first search.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    /// Grid step of the active joints [rad] (Sec. 2.1: 0.1 rad).
    pub resolution: f64,
    /// Neighbours visited per expansion. Ours: `Full`.
    pub neighbourhood: Neighbourhood,
    /// Joints searched over: the first `active_joints` (Sec. 3); `None` = the robot's gross joints.
    pub active_joints: Option<usize>,
    /// Stage weights and threshold.
    pub stages: Stages,
    /// Two stages (Sec. 3), or one search with `single_stage` weights throughout.
    pub two_stage: bool,
    /// Weights of the single-stage search; `None` = the stage-1 weights (the same terms with
    /// the same emphasis on danger, for comparing one stage with two).
    pub single_stage: Option<Weights>,
    /// Stop after this many expansions (ours: 200 000).
    pub max_expansions: usize,
    /// Time budget of the plan call [s] (ours: 10 s; holding a tool orientation runs after it, unbudgeted): IK, searches, smoothing and the
    /// safe planner's portfolio, which is anytime and returns the best plan it has when the
    /// budget is spent (`safe::plan_safe`: the danger-blind search first).
    pub max_time: f64,
    /// How close the tool must come to a position goal [m] (ours: 0.05 m); a configuration
    /// goal is reached within half a grid step, and the path then ends exactly on it through
    /// a checked final edge.
    pub goal_tolerance: f64,
    /// Shortcut the grid path (Sec. 3) without raising its danger or lowering its clearance.
    pub smoothing: bool,
    /// The finer joint step at which shortcuts are checked [rad] (ours: 0.025 rad).
    pub check_step: f64,
    /// Count collisions between the robot's link pairs that are not allowed to touch
    /// (`RobotGeometry::self_pairs`: not adjacent, not in contact by design, not disabled by
    /// an SRDF). Ours: on; the paper's preset (`PlannerSettings::paper`) has it off.
    pub self_collision: bool,
    /// Clearance margin [m]: a configuration closer than this to an obstacle counts as a
    /// collision, and edges are certified against obstacles grown by it (ours: 0, only
    /// overlapping balls collide). Distances and potentials stay those of the real surfaces.
    pub clearance_margin: f64,
    /// Half the width of the posture quadrant of eq. 12 [rad] (ours: pi/4, a 90 degree
    /// quadrant around the intermediate location's joint angles).
    pub posture_half_width: f64,
    /// Budget of the anytime improvement of a solved path (`planning::improve`, ours): trial
    /// moves evaluated (shortcuts and waypoint steps) per candidate path (every candidate is
    /// first improved with `portfolio::SCOUT_SHARE` of it, the one the rule chooses then with
    /// the rest), counted, not timed, so a plan is
    /// deterministic; `max_time` also bounds it. 0 = off: the paper's algorithm (`paper()`).
    pub improve_iterations: usize,
    /// Stage 1 also runs until the danger is below this fraction of the start's (ours: 0.5;
    /// 0 = off, the paper's absolute threshold alone): it ends below
    /// min(threshold, relative_threshold * D_start), within `STAGE1_SHARE` of the node and
    /// time budgets, and short of that target stage 2 starts from the lowest danger reached.
    pub relative_threshold: f64,
    /// The improved planner's path is at most this many times as long (joint-space length)
    /// as the shortest candidate path it compared (`planning::portfolio`; ours: 3, >= 1).
    /// Unused when `improve_iterations` is 0.
    pub length_bound: f64,
    /// Stage 2 takes a successor of higher danger than its parent only when it brings the goal
    /// closer by enough: when (D + `CLIMB_OFFSET`) * goal distance does not rise, so a climb of
    /// danger by a factor needs the goal distance shrunk by about the same factor (ours: on;
    /// off in `paper()`). Moves that do not raise danger are always taken; a stage 2 that finds
    /// no path under the rule runs again without it on what is left of the budget.
    pub progress_rule: bool,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            resolution: 0.1,
            neighbourhood: Neighbourhood::Full,
            active_joints: None,
            stages: Stages::TABLE_2,
            two_stage: true,
            single_stage: None,
            max_expansions: DEFAULT_MAX_EXPANSIONS,
            max_time: 10.0,
            goal_tolerance: DEFAULT_GOAL_TOLERANCE,
            smoothing: true,
            check_step: DEFAULT_CHECK_STEP,
            self_collision: true,
            clearance_margin: 0.0,
            posture_half_width: DEFAULT_POSTURE_HALF_WIDTH,
            improve_iterations: DEFAULT_IMPROVE_ITERATIONS,
            relative_threshold: DEFAULT_RELATIVE_THRESHOLD,
            length_bound: DEFAULT_LENGTH_BOUND,
            progress_rule: true,
        }
    }
}

impl PlannerSettings {
    /// The paper's algorithm exactly as published (Secs. 2-4): the search and its smoother,
    /// with no improvement after them, and no self-collision check (the paper's simulations
    /// and experiments do not model it). Every other field is the default.
    pub fn paper() -> PlannerSettings {
        PlannerSettings {
            improve_iterations: 0,
            relative_threshold: 0.0,
            self_collision: false,
            progress_rule: false,
            ..Default::default()
        }
    }

    /// The same search without the danger term: one stage with the stage-2 goal and obstacle
    /// weights and W_D = 0 (the paper's no-danger baseline, Sec. 5), not improved; the safe
    /// planner's danger-blind candidate (`planning::portfolio`).
    pub fn danger_blind(&self) -> PlannerSettings {
        let w = self.stages.stage2;
        PlannerSettings {
            two_stage: false,
            single_stage: Some(Weights::new(w.goal, w.obstacle, 0.0)),
            improve_iterations: 0,
            ..self.clone()
        }
    }

    /// The danger below which stage 1 ends, given the start's: the paper's threshold (Sec. 3),
    /// or with a relative threshold the lower of it and that fraction of the start's danger.
    pub fn stage1_target(&self, start_danger: f64) -> f64 {
        if self.relative_threshold > 0.0 {
            // At a start of no danger at all, stage 1 ends at once (nothing to lower).
            let relative = self.relative_threshold * start_danger;
            self.stages.threshold.min(if relative > 0.0 { relative } else { f64::MIN_POSITIVE })
        } else {
            self.stages.threshold
        }
    }

    /// The expansions stage 1 may use: all of the budget for the paper's stage 1, and
    /// `STAGE1_SHARE` of it for a relative one, a preference that must leave stage 2 its budget.
    pub fn stage1_expansions(&self) -> usize {
        if self.relative_threshold > 0.0 {
            ((self.max_expansions as f64 * STAGE1_SHARE).ceil() as usize).max(1)
        } else {
            usize::MAX
        }
    }

    /// The wall time [s] stage 1 may use, in the same way: all of `max_time` for the paper's
    /// stage 1, `STAGE1_SHARE` of it for a relative one (under a tight `max_time` a relative
    /// stage 1 would otherwise spend the whole budget chasing its preference).
    pub fn stage1_time(&self) -> f64 {
        if self.relative_threshold > 0.0 {
            self.max_time * STAGE1_SHARE
        } else {
            f64::INFINITY
        }
    }

    /// These settings with `max_time` what `deadline` leaves: a step given them ends by it.
    pub fn within(&self, deadline: &Deadline) -> PlannerSettings {
        PlannerSettings { max_time: deadline.left(), ..self.clone() }
    }

    /// Checks every range; `dof` is the robot's joint count.
    pub fn validate(&self, dof: usize) -> Result<()> {
        if !(self.resolution.is_finite() && self.resolution > 1e-4 && self.resolution <= 1.0) {
            return Err(Error::input("resolution", self.resolution, "must be in (1e-4, 1] [rad]"));
        }
        if let Some(n) = self.active_joints {
            if n == 0 || n > dof.min(8) {
                return Err(Error::input("active_joints", n, format!("must be in 1..={}", dof.min(8))));
            }
        }
        if self.max_expansions == 0 {
            return Err(Error::input("max_expansions", 0, "must be > 0"));
        }
        if !(self.max_time.is_finite() && self.max_time > 0.0) {
            return Err(Error::input("max_time", self.max_time, "must be > 0 [s]"));
        }
        self.validate_extras()?;
        if self.two_stage {
            self.stages.validate()
        } else {
            self.single_weights().validate("single_stage")
        }
    }

    fn validate_extras(&self) -> Result<()> {
        let positive = [
            ("goal_tolerance", self.goal_tolerance, "[m]"),
            ("check_step", self.check_step, "[rad]"),
            ("posture_half_width", self.posture_half_width, "[rad]"),
        ];
        for (name, v, unit) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::input(name, v, format!("must be > 0 {unit}")));
            }
        }
        let r = self.relative_threshold;
        if !(r.is_finite() && (0.0..=1.0).contains(&r)) {
            return Err(Error::input("relative_threshold", r, "must be in [0, 1] (0 = off)"));
        }
        let b = self.length_bound;
        if !(b.is_finite() && b >= 1.0) {
            return Err(Error::input(
                "length_bound",
                b,
                "must be >= 1 (a multiple of the shortest candidate's length)",
            ));
        }
        let m = self.clearance_margin;
        if !(m.is_finite() && (0.0..=crate::limits::MAX_OBJECT_SIZE).contains(&m)) {
            return Err(Error::input("clearance_margin", m, "must be in [0, MAX_OBJECT_SIZE] [m]"));
        }
        Ok(())
    }

    /// The smoother's settings when `smoothing` is on: checked every `check_step`, output
    /// every grid step.
    pub fn smoothing_settings(&self) -> Option<SmoothingSettings> {
        self.smoothing
            .then_some(SmoothingSettings { check_step: self.check_step, output_step: self.resolution })
    }

    /// The tolerance of `goal`: `goal_tolerance` [m] for a position, half a grid step [rad]
    /// for a configuration.
    pub fn tolerance_for(&self, goal: &Goal) -> f64 {
        match goal {
            Goal::Position(_) => self.goal_tolerance,
            _ => 0.5 * self.resolution,
        }
    }

    /// The weights of a single-stage search.
    pub fn single_weights(&self) -> Weights {
        self.single_stage.unwrap_or(self.stages.stage1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_product_threshold_above_one_is_refused_and_a_sum_threshold_is_not() {
        let stages = Stages { threshold: 1.5, ..Stages::TABLE_2 };
        assert!(stages.validate_for(Criterion::Product).is_err());
        assert!(stages.validate_for(Criterion::Sum).is_ok());
    }

    #[test]
    fn a_configuration_goal_is_reached_within_half_a_grid_step() {
        let s = PlannerSettings { resolution: 0.2, ..Default::default() };
        assert_eq!(s.tolerance_for(&Goal::Position([0.0; 3])), DEFAULT_GOAL_TOLERANCE);
        assert_eq!(s.tolerance_for(&Goal::Configuration(vec![0.0])), 0.1);
    }

    #[test]
    fn a_negative_clearance_margin_is_refused_naming_the_field() {
        let s = PlannerSettings { clearance_margin: -0.01, ..Default::default() };
        match s.validate(6) {
            Err(Error::Input { field, .. }) => assert_eq!(field, "clearance_margin"),
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn the_paper_preset_turns_off_the_improvement_the_relative_threshold_and_self_collision_only() {
        let paper = PlannerSettings::paper();
        assert_eq!((paper.improve_iterations, paper.relative_threshold), (0, 0.0));
        assert!(!paper.self_collision && PlannerSettings::default().self_collision);
        let same = PlannerSettings {
            improve_iterations: 0,
            relative_threshold: 0.0,
            self_collision: false,
            progress_rule: false,
            ..Default::default()
        };
        assert_eq!(paper, same);
        assert_eq!(paper.stage1_target(0.02), paper.stages.threshold);
        assert_eq!(paper.stage1_expansions(), usize::MAX);
        assert_eq!(paper.stage1_time(), f64::INFINITY);
    }

    #[test]
    fn a_relative_stage_one_ends_below_the_lower_of_the_threshold_and_half_the_start() {
        let s = PlannerSettings::default();
        assert_eq!(s.stage1_target(0.02), 0.5 * 0.02);
        assert_eq!(s.stage1_target(0.5), s.stages.threshold);
        // No danger at the start: nothing to lower, stage 1 ends at once (0 < target).
        assert!(s.stage1_target(0.0) > 0.0);
        assert_eq!(s.stage1_expansions(), DEFAULT_MAX_EXPANSIONS / 10);
        // And a tenth of the time budget, so a tight max_time leaves stage 2 its share.
        let tight = PlannerSettings { max_time: 0.05, ..Default::default() };
        assert!((tight.stage1_time() - 0.005).abs() < 1e-15);
        let bad = PlannerSettings { relative_threshold: 1.5, ..Default::default() };
        assert!(bad.validate(6).is_err());
    }

    #[test]
    fn smoothing_off_gives_no_smoother_settings() {
        let s = PlannerSettings { smoothing: false, ..Default::default() };
        assert!(s.smoothing_settings().is_none());
        let on = PlannerSettings::default().smoothing_settings().expect("smoothing is on by default");
        assert_eq!(on.check_step, DEFAULT_CHECK_STEP);
    }
}
