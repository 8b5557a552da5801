//! Timing helpers shared by the engine's benchmark examples.

use std::time::Instant;

/// Runs of each timed closure.
pub const REPEATS: usize = 15;

/// (median, p90) over `REPEATS` runs of `f` over `n` configurations [ns per configuration].
pub fn time(n: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut per: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_nanos() as f64 / n as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    (per[REPEATS / 2], per[REPEATS * 9 / 10])
}

/// The CPU model, from /proc/cpuinfo where there is one.
pub fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name").map(|m| m.trim_start_matches([' ', '\t', ':'])));
    model.unwrap_or("unknown CPU").to_string()
}

/// `n` configurations of `robot` uniform within its joint limits (SplitMix64 from `seed`).
#[allow(dead_code)] // not every example draws its configurations here (bench_kinematics)
pub fn configurations(robot: &safeplan::Robot, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = safeplan::math::SplitMix64(seed);
    (0..n)
        .flat_map(|_| {
            robot
                .joints
                .iter()
                .map(|j| j.limits.lower + (j.limits.upper - j.limits.lower) * rng.unit())
                .collect::<Vec<_>>()
        })
        .collect()
}
