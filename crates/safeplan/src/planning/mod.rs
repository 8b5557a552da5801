//! Search: best-first over a grid of the gross-motion joints (Sec. 2.1, 3) in two stages,
//! smoothing, the safe planner's portfolio of improved paths, and the baselines (best-first without danger, Khatib's potential field).
//!
//! The searches see the world only through a [`Landscape`]: a function from a configuration
//! to the measured quantities of the cost (eqs. 9-12) and a certified edge check.

pub mod backwards;
pub mod best_first;
pub mod deadline;
pub mod goal_candidate;
pub mod improve;
pub mod landscape;
pub mod memo;
pub mod orientation;
pub mod path_metrics;
pub mod plan;
pub mod portfolio;
pub mod potential_field;
pub mod reach;
pub mod result;
pub mod rrt_connect;
pub mod safe;
pub mod scene;
pub mod segment;
pub mod settings;
pub mod smoothing;

pub use backwards::{plan_with_backwards, BackwardsReport, Candidate};
pub use best_first::best_first;
pub use deadline::Deadline;
pub use improve::{improve, ImproveSettings, Improved};
pub use landscape::{Landscape, Sample};
pub use orientation::hold_orientation;
pub use path_metrics::{measure_along, measure_path, DENSE_STEP};
pub use plan::{evaluate, plan_best_first, plan_potential_field};
pub use portfolio::{improve_plan, CandidateReport, ImproveReport, Origin};
pub use potential_field::{potential_field, PotentialFieldSettings};
pub use reach::Reach;
pub use result::{PathMetrics, PlanResult, Status, Waypoint};
pub use rrt_connect::{path_objective, plan_rrt_connect, SamplingSettings};
pub use safe::{plan_safe, SafePlan, SearchReport};
pub use scene::{max_inertia, Goal, Posture, Problem, SceneLandscape};
pub use settings::{
    Neighbourhood, PlannerSettings, Stages, DEFAULT_CHECK_STEP, DEFAULT_IMPROVE_ITERATIONS,
    DEFAULT_LENGTH_BOUND, DEFAULT_MAX_EXPANSIONS, DEFAULT_THRESHOLD,
};
pub use smoothing::{smooth, smooth_until, SmoothingSettings};
