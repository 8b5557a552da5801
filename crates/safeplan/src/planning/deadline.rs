//! The wall-clock end of a plan call: `PlannerSettings::max_time` after the call began (a
//! leaf: the settings give a step what it leaves, `PlannerSettings::within`). Every
//! step of the safe planner (reach bound, IK, goal-posture settling, each search, smoothing,
//! the portfolio) is given what it leaves; what runs past the deadline is what follows a
//! step's last check (`safe` module doc), for which a call keeps back a reserve.

use std::time::Instant;

/// `max_time` [s] from the moment it was made.
#[derive(Debug, Clone, Copy)]
pub struct Deadline {
    start: Instant,
    max_time: f64,
}

/// Ours: the share of a finite `max_time` a whole plan call keeps back (`Deadline::reserving`)
/// for what runs past its steps' last checks (a search's set-up and its last expansion, the
/// portfolio's choice, the result's assembly): ~0.05-0.1 ms on the PUMA hand-over, where a 3 ms
/// budget without it ended 3.03-3.08 ms after the call began (`bench planner`).
pub const RESERVE_SHARE: f64 = 0.05;
/// Ours: the most a call keeps back [s] (`RESERVE_SHARE` of 20 ms): a long budget loses no
/// more than this to the reserve.
pub const RESERVE_MAX: f64 = 1e-3;

impl Deadline {
    /// The deadline `max_time` [s] from now.
    pub fn after(max_time: f64) -> Deadline {
        Deadline { start: Instant::now(), max_time }
    }

    /// The deadline of a whole plan call of `max_time` [s]: its steps end by `max_time` less
    /// min(`RESERVE_SHARE` x `max_time`, `RESERVE_MAX`), which leaves what runs past their
    /// last checks its time. An infinite `max_time` keeps none back; one that is not > 0 (or
    /// NaN) is kept as it is, for validation to refuse.
    pub fn reserving(max_time: f64) -> Deadline {
        if !(max_time.is_finite() && max_time > 0.0) {
            return Deadline::after(max_time);
        }
        Deadline::after(max_time - (RESERVE_SHARE * max_time).min(RESERVE_MAX))
    }

    /// A deadline that never passes (a step run on its own, with no budget of its own).
    pub fn never() -> Deadline {
        Deadline::after(f64::INFINITY)
    }

    /// The time left [s], at least the least positive number: a budget a step may be given
    /// (`PlannerSettings::validate` wants one > 0), after which it stops at its first check.
    /// A `max_time` that is not > 0 (or NaN) is returned as it is, for the step's own
    /// validation to refuse with the value the caller gave.
    pub fn left(&self) -> f64 {
        if self.max_time.is_nan() || self.max_time <= 0.0 {
            return self.max_time;
        }
        (self.max_time - self.start.elapsed().as_secs_f64()).max(f64::MIN_POSITIVE)
    }

    /// This deadline `seconds` [s] earlier: the end of a step that leaves its successor time.
    pub fn earlier_by(&self, seconds: f64) -> Deadline {
        Deadline { start: self.start, max_time: self.max_time - seconds.max(0.0) }
    }

    /// Whether the time is spent.
    pub fn passed(&self) -> bool {
        self.start.elapsed().as_secs_f64() > self.max_time
    }

    /// The wall time since it was made [ns].
    pub fn elapsed_ns(&self) -> u64 {
        self.start.elapsed().as_nanos() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spent_deadline_leaves_a_positive_budget_and_an_open_one_never_passes() {
        let spent = Deadline::after(1e-9);
        std::thread::sleep(std::time::Duration::from_millis(1));
        assert!(spent.passed());
        assert_eq!(spent.left(), f64::MIN_POSITIVE);
        // An invalid budget reaches the step's validation as it was given.
        assert_eq!(Deadline::after(-1.0).left(), -1.0);
        assert!(Deadline::after(f64::NAN).left().is_nan());
        let open = Deadline::never();
        assert!(!open.passed());
        assert_eq!(open.left(), f64::INFINITY);
        assert!(Deadline::after(1e9).left() > 1e8);
        assert!(Deadline::after(1.0).earlier_by(2.0).passed());
        assert!(!Deadline::after(1.0).earlier_by(-5.0).passed());
    }

    #[test]
    fn a_call_keeps_back_its_reserve_of_a_finite_budget_and_none_of_an_infinite_one() {
        // 5 % of a short budget, at most 1 ms of a long one.
        let short = Deadline::reserving(0.003).left();
        assert!(short <= 0.003 * (1.0 - RESERVE_SHARE) && short > 0.0025, "{short}");
        let long = Deadline::reserving(10.0).left();
        assert!(long <= 10.0 - RESERVE_MAX && long > 9.9, "{long}");
        assert_eq!(Deadline::reserving(f64::INFINITY).left(), f64::INFINITY);
        // Invalid budgets reach validation as given.
        assert_eq!(Deadline::reserving(0.0).left(), 0.0);
        assert_eq!(Deadline::reserving(-2.0).left(), -2.0);
        assert!(Deadline::reserving(f64::NAN).left().is_nan());
    }
}
