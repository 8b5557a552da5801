//! # safeplan
//!
//! The engine of safeplan: motion planning for robot arms near people that keeps the harm of
//! a collision small, after Kulić & Croft, "Safe motion planning for human-robot interaction:
//! design and experiments". Equations are cited as "eq. N" of that paper.
//!
//! ```
//! let robot = safeplan::robot::builtin::puma560().unwrap();
//! let frames = safeplan::kinematics::forward_kinematics(&robot, &robot.home).unwrap();
//! let mp = safeplan::inertia::mass_properties(&robot, &frames);
//! assert!((mp.mass - 23.45).abs() < 1e-12);
//! ```
#![warn(missing_docs)]
// Matrix code reads best with explicit row and column indices.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod cost;
pub mod dynamics;
pub mod error;
pub mod geometry;
pub mod ik;
pub mod inertia;
pub mod kinematics;
pub mod limits;
pub mod math;
pub mod online;
pub mod planning;
pub mod robot;
pub mod trajectory;

pub use error::{Error, Result};
pub use robot::Robot;
