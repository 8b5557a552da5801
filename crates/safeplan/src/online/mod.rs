//! The per-step work of the online loop (Fig. 1's safety control module): the robot's link
//! balls at one configuration against a moving person given as plain primitives, with no
//! sphere tree rebuilt when the person moves; `timing` runs the step in a timed loop.

pub mod person;
pub mod safety_step;
pub mod timing;

pub use person::{person_distance, BodyBox, BodyCapsule, Nearest};
pub use safety_step::{PersonFrame, SafetyMeasures, SafetyWorkspace};
pub use timing::time_steps;
