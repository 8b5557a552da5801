//! A ball (solid sphere): the element every sphere hierarchy is made of.

use crate::error::{Error, Result};
use crate::math::{distance, Vec3};

/// A solid sphere of `radius` [m] around `center` [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Centre [m].
    pub center: Vec3,
    /// Radius [m], finite and > 0.
    pub radius: f64,
}

impl Ball {
    /// A ball from its centre [m] and radius [m].
    pub fn new(center: Vec3, radius: f64) -> Ball {
        Ball { center, radius }
    }

    /// Checks that the centre is finite and the radius finite and > 0; `field` names it in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        if !self.center.iter().all(|v| v.is_finite()) {
            return Err(Error::scene(
                format!("{field}.center"),
                format!("{:?}", self.center),
                "must be finite",
            ));
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::scene(format!("{field}.radius"), self.radius, "must be finite and > 0"));
        }
        Ok(())
    }

    /// True when `other` lies inside this ball (up to `slack` [m]).
    pub fn contains(&self, other: &Ball, slack: f64) -> bool {
        distance(self.center, other.center) + other.radius <= self.radius + slack
    }
}
