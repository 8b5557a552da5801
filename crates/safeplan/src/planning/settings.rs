//! Settings of the best-first planner. Paper values cite their table; the rest are ours.

use crate::cost::Weights;
use crate::error::{Error, Result};

/// Which neighbours of a grid cell the search visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Neighbourhood {
    /// The 2n cells one step along one joint.
    Axis,
    /// All 3^n - 1 cells around (diagonals included).
    Full,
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
    /// Stop after this much time [s] (ours: 10 s).
    pub max_time: f64,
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
            max_expansions: 200_000,
            max_time: 10.0,
        }
    }
}

impl PlannerSettings {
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
        if self.two_stage {
            self.stages.validate()
        } else {
            self.single_weights().validate("single_stage")
        }
    }

    /// The weights of a single-stage search.
    pub fn single_weights(&self) -> Weights {
        self.single_stage.unwrap_or(self.stages.stage1)
    }
}
