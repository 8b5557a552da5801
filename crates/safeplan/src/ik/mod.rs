//! Inverse kinematics: every distinct solution of a goal within the joint limits.
//!
//! `solve_all` answers in closed form where the kinematic model allows it (`closed_form`:
//! three revolute joints placing a point, and a spherical wrist, found from the model by
//! `wrist`), and by multi-start damped least squares otherwise (`numeric`). Each solution is
//! checked by forward kinematics before it is returned.

mod chain;
pub mod closed_form;
mod goal;
mod numeric;
mod solve;
mod trig;
pub mod wrist;

pub use closed_form::{closed_form_applies, solve_closed_form};
pub use numeric::solve_numeric;
pub use solve::{solve_all, solve_with, IkGoal, IkMethod, IkSettings};
pub use wrist::{spherical_wrist, SphericalWrist};
