"""The local planner's online time scaling (Fig. 1): the global path, timed once at a nominal
speed k_n, followed with a path parameter s (the nominal time) whose rate sdot in [0, 1] is
jerk-limited, so that slowing, stopping and resuming are smooth.

With q(s) the nominal trajectory, q' <= k_n v_max, |q''| <= k_n^2 a_max and
|q'''| <= k_n^3 j_max per joint (the engine's timing at speed k scales velocity, acceleration
and jerk limits by k, k^2, k^3: eq. 14). The executed motion is

    qd = q' sdot,  qdd = q'' sdot^2 + q' sddot,  qddd = q''' sdot^3 + 3 q'' sdot sddot + q' sdddot

so |sddot| <= a_s = min_j (1 - k_n^2) a_max / (k_n v_max) and
|sdddot| <= j_s = min_j (1 - k_n^3 - 3 k_n^2 a_s a_max / j_max) j_max / (k_n v_max) keep
every joint within its limits at any sdot in [0, 1] (k_n = 0.5 by default, ours).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, invalid
from ..trajectory import Trajectory, TrajectorySettings

__all__ = ["PathFollower", "rate_limits"]

#: Factor on the time-optimal stopping time (ours, measured: see ``stop_time``).
STOP_MARGIN = 1.35
#: Nominal speed factor the global path is timed at (ours: "medium", Sec. 6.1.1).
NOMINAL_SPEED = 0.5


def rate_limits(robot, k: float) -> tuple[float, float]:
    """(a_s, j_s): the bounds on sddot and sdddot above for a path timed at speed ``k``."""
    lim = robot.limits
    v, a, j = (np.asarray(lim[n], float) for n in ("max_velocity", "max_acceleration", "max_jerk"))
    a_s = float(np.min((1 - k**2) * a / (k * v)))
    j_s = float(np.min((1 - k**3 - 3 * k**2 * a_s * a / j) * j / (k * v)))
    if not (a_s > 0 and j_s > 0):
        raise invalid(InputError, "nominal_speed", k, "leaves no room to change the speed")
    return a_s, j_s


def _clamp(x: float, bound: float) -> float:
    return -bound if x < -bound else (bound if x > bound else x)


class PathFollower:
    """Follows ``trajectory`` (a ``Trajectory`` at rest at both ends) with a jerk-limited rate.

    ``step(target, dt)`` moves sdot toward ``target`` in [0, 1] and advances s; ``state``
    answers q, qd, qdd at the current s and rate."""

    def __init__(self, trajectory: Trajectory, a_s: float, j_s: float):
        self.trajectory = trajectory
        self.a_s, self.j_s = float(a_s), float(j_s)
        self.s, self.rate, self.rate_dot = 0.0, 0.0, 0.0
        self._state = None

    @classmethod
    def along(cls, path, robot, k: float = NOMINAL_SPEED, period: float = 0.01) -> PathFollower:
        traj = Trajectory.from_path(
            np.asarray(path, float), robot, k, TrajectorySettings(period, 0.1)
        )
        return cls(traj, *rate_limits(robot, k))

    @property
    def done(self) -> bool:
        return self.s >= self.trajectory.duration - 1e-9

    def stop_time(self) -> float:
        """An upper bound on the time a protective stop from the current rate takes [s]: the
        time-optimal jerk-limited S-curve's, times ``STOP_MARGIN`` plus two periods (the
        discrete landing rule of ``_jerk`` is up to 31 % slower on the rates
        tests/test_online.py tries)."""
        return self.stop_time_at(self.rate, self.rate_dot)

    def stop_time_at(self, rate: float, rate_dot: float = 0.0) -> float:
        """``stop_time`` for a stop begun at ``rate`` and ``rate_dot`` instead of the current."""
        return STOP_MARGIN * self._optimal_stop_time(rate, rate_dot) + 0.02

    def _optimal_stop_time(self, v: float, a: float) -> float:
        a = max(a, 0.0)
        v = v + a * a / (2 * self.j_s)  # the rate still gained while the acceleration unwinds
        extra = a / self.j_s
        if v <= 0:
            return extra
        if v >= self.a_s**2 / self.j_s:
            return extra + v / self.a_s + self.a_s / self.j_s
        return extra + 2 * math.sqrt(v / self.j_s)

    def stop_fraction(self) -> float:
        """The distance a stop covers as a fraction of (rate x stop time): 1/2 (its rate
        profile is symmetric, an S-curve from rate to 0)."""
        return 0.5

    def _needed(self, v: float, a: float, target: float) -> float:
        """Jerk that brings the acceleration to 0 exactly as the rate reaches ``target``
        (inf where the rate would pass it anyway, 0 when not moving toward it)."""
        d = target - v
        if a == 0.0 or a * d < 0.0:
            return 0.0 if a == 0.0 else math.inf
        return a * a / (2.0 * abs(d)) if abs(d) > 1e-12 else math.inf

    def _jerk(self, target: float, dt: float) -> float:
        """Step 1: the jerk for this period: toward the target at full jerk while a landing
        stays possible, else hold the acceleration, else unwind it so the rate lands on the
        target with zero acceleration."""
        v, a, j = self.rate, self.rate_dot, self.j_s
        d = target - v
        if abs(d) < 1e-9 and abs(a) <= j * dt:
            return -a / dt
        if a * d < 0.0:  # accelerating away from the target
            return math.copysign(j, d)
        need = self._needed(v, a, target)
        if need >= j:
            return -math.copysign(min(need, j), a) if need < math.inf else math.copysign(j, d)
        for jerk in (math.copysign(j, d), 0.0):
            a1 = _clamp(a + jerk * dt, self.a_s)
            v1 = v + 0.5 * (a + a1) * dt
            if (target - v1) * d > 0 and self._needed(v1, a1, target) < j:
                return (a1 - a) / dt
        return -math.copysign(min(need, j), a) if a else 0.0

    def step(self, target: float, dt: float) -> None:
        """Step 2: integrate the rate (trapezoidal) and s."""
        target = min(max(float(target), 0.0), 1.0)
        jerk = self._jerk(target, dt)
        a = _clamp(self.rate_dot + jerk * dt, self.a_s)
        v = self.rate + 0.5 * (self.rate_dot + a) * dt
        if (v - target) * (self.rate - target) <= 0.0 and abs(a) <= self.j_s * dt:
            v, a = target, 0.0  # landed (the last acceleration step is within one jerk step)
        v = min(max(v, 0.0), 1.0)
        self.s = min(self.s + 0.5 * (self.rate + v) * dt, self.trajectory.duration)
        self.rate, self.rate_dot = v, a
        self._state = None

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qd, qdd at the current s, rate and rate of the rate (kept until the next step)."""
        if self._state is None:
            _, q, d1, d2, _ = self.trajectory._core.evaluate(np.array([self.s]))
            qd = d1[0] * self.rate
            qdd = d2[0] * self.rate**2 + d1[0] * self.rate_dot
            self._state = (q[0], qd, qdd)
        return self._state
