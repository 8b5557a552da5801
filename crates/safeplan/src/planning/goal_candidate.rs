//! An IK solution of a goal as the backwards search (Fig. 4) and the improvement's goal-set
//! settling both see it: its own module so that neither imports the other for it.

/// One IK solution of the goal with what decided the choice.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The configuration.
    pub q: Vec<f64>,
    /// Its danger criterion.
    pub danger: f64,
    /// Its obstacle distance D_O [m].
    pub clearance: f64,
    /// Whether it collides (then it is never chosen).
    pub collision: bool,
}
