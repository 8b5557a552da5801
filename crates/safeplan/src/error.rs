//! The engine's one error enum. Every variant names the field and the offending value.

use thiserror::Error;

/// Result alias used across the engine.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong in the engine. Searches that find no path are not errors:
/// they return a result with a status.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A robot model that is not physically or structurally valid.
    #[error("model error: {field} = {value}: {reason}")]
    Model {
        /// Dotted path of the offending field, e.g. `links[2].mass`.
        field: String,
        /// The offending value, printed.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A URDF document that cannot be read.
    #[error("URDF error: {0}")]
    Urdf(String),
    /// An argument of a call (a configuration, a limit, a setting) that is out of range.
    #[error("invalid argument: {field} = {value}: {reason}")]
    Input {
        /// Name of the argument or field.
        field: String,
        /// The offending value, printed.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A scene (obstacles, people, geometry) that is not valid.
    #[error("scene error: {field} = {value}: {reason}")]
    Scene {
        /// Name of the offending field.
        field: String,
        /// The offending value, printed.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
}

impl Error {
    /// A model error for `field` with `value`.
    pub fn model(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Error::Model { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    /// An input error for `field` with `value`.
    pub fn input(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Error::Input { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    /// A scene error for `field` with `value`.
    pub fn scene(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Error::Scene { field: field.into(), value: value.to_string(), reason: reason.into() }
    }
}
