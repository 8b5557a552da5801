//! The result of a plan: failure is data, with a status that says why.

use crate::cost::{Cost, Terms, Weights};
use crate::planning::landscape::Sample;

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The goal was reached.
    Solved,
    /// The reachable free space was exhausted without reaching the goal.
    NoPath,
    /// Stage 1 could not bring the danger below the threshold (Sec. 3): "the user should be
    /// notified that a safe path cannot be found".
    NoSafePath,
    /// The node or time budget ran out.
    BudgetExhausted,
    /// The potential-field planner stopped in a local minimum away from the goal.
    LocalMinimum,
    /// The goal position is beyond the arm's reach (`planning::reach`): found from a bound on
    /// the tool's distance from the first joint, before any IK or search.
    Unreachable,
}

impl Status {
    /// The status as a snake_case word.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::NoPath => "no_path",
            Status::NoSafePath => "no_safe_path",
            Status::BudgetExhausted => "budget_exhausted",
            Status::LocalMinimum => "local_minimum",
            Status::Unreachable => "unreachable",
        }
    }
}

/// The metrics of one waypoint of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// The measures at this waypoint.
    pub sample: Sample,
    /// Every cost term.
    pub terms: Terms,
    /// J (eq. 11) with the weights of the stage the waypoint belongs to.
    pub cost: f64,
}

impl Waypoint {
    /// The metrics of `sample` under `weights`.
    pub fn new(cost: &Cost, weights: &Weights, sample: Sample) -> Waypoint {
        let terms = cost.terms(&sample.measures);
        Waypoint { sample, terms, cost: cost.total(weights, &terms) }
    }
}

/// A planned path with its metrics, counters and timing.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// How the search ended.
    pub status: Status,
    /// Configurations from start to goal (or to the best node reached when not solved).
    pub path: Vec<Vec<f64>>,
    /// Metrics per waypoint of `path`.
    pub waypoints: Vec<Waypoint>,
    /// Index in `path` where stage 2 began, when it did.
    pub stage2_index: Option<usize>,
    /// Nodes expanded (or iterations, for the potential field).
    pub expansions: usize,
    /// Configurations evaluated.
    pub evaluations: usize,
    /// Wall time [ns].
    pub nanoseconds: u64,
    /// Danger and clearance along the whole path, every edge resampled
    /// (`planning::path_metrics`), not only at the waypoints.
    pub along_path: PathMetrics,
}

/// Metrics of a path measured densely: every edge resampled at most `step` apart (max-norm),
/// waypoints included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMetrics {
    /// The largest danger criterion at any sample (the `danger` term of the waypoints).
    pub max_danger: f64,
    /// The danger criterion's mean over the samples (a path that lingers where danger is low
    /// lowers it; the integral over the path is this times its length).
    pub mean_danger: f64,
    /// The smallest obstacle distance D_O at any sample [m].
    pub min_clearance: f64,
    /// Whether any sample is in collision.
    pub collision: bool,
    /// Configurations measured.
    pub samples: usize,
    /// The largest joint step between two samples [rad] (0: not measured yet).
    pub step: f64,
}

impl PathMetrics {
    /// Before measurement: NaN metrics, no samples.
    pub const UNMEASURED: PathMetrics = PathMetrics {
        max_danger: f64::NAN,
        mean_danger: f64::NAN,
        min_clearance: f64::NAN,
        collision: false,
        samples: 0,
        step: 0.0,
    };
}
