//! What the integration tests share: a small seeded generator, case counts read from the
//! environment, and the hand-over scene (`handover`). Each test binary uses part of it.
#![allow(dead_code)]

pub mod handover;

use safeplan::math::{SplitMix64, Vec3};
use safeplan::robot::Robot;

/// The engine's SplitMix64 from a seed, so the cases are the same on every run and the tests
/// need no crate.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        let mut g = SplitMix64(self.0);
        let z = g.next_u64();
        self.0 = g.0;
        z
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// A point in the cube [-half, half]^3.
    pub fn point(&mut self, half: f64) -> Vec3 {
        [self.uniform(-half, half), self.uniform(-half, half), self.uniform(-half, half)]
    }
    /// A configuration within the robot's limits, clipped to [-3, 3] rad.
    pub fn q(&mut self, robot: &Robot) -> Vec<f64> {
        robot.joints.iter().map(|j| self.uniform(j.limits.lower.max(-3.0), j.limits.upper.min(3.0))).collect()
    }
    /// `n` values in [-1, 1).
    pub fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-1.0, 1.0)).collect()
    }
}

/// The number of random cases: the environment variable `var`, else `default`.
pub fn cases(var: &str, default: usize) -> usize {
    std::env::var(var).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}
