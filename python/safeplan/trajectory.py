"""Trajectories: minimum-time, jerk-limited timing of a joint path (Sec. 6.1.1, eqs. 13-14).

>>> import safeplan as sp
>>> robot = sp.robots.planar3()
>>> traj = sp.Trajectory.from_path([[0, 0, 0], [1.0, 0.5, 0], [1.2, 0.5, 0.3]], robot, speed="fast")
>>> s = traj.sample()
>>> bool(abs(s.qd).max() <= max(robot.limits["max_velocity"]))
True

The engine (``safeplan::trajectory``) builds a piecewise cubic per joint (eq. 13): each
corner-to-corner segment is a 7-phase rest-to-rest move with a trapezoidal acceleration, in
minimum time under the velocity, acceleration and jerk limits; segments blend through
intermediate points within ``TrajectorySettings.tolerance``; the speed factor k scales time,
r = k t (eq. 14). Exports (:mod:`safeplan.trajectory_files`): CSV, JSON, and the field layout
of ROS ``trajectory_msgs/JointTrajectory`` as YAML or JSON; every file is written whole or not
at all.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import trajectory_files as files
from ._arrays import real_array
from ._core import Robot
from ._core import Trajectory as _CoreTrajectory
from .atomic import write_json, write_text
from .errors import InputError, invalid
from .iso.margins import margins as iso_margins
from .iso.timing import DEFAULT_OPTIONS as ISO_DEFAULT_OPTIONS
from .iso.timing import check_scene, check_speed_limit, iso_time
from .trajectory_files import QUANTITIES, Samples

__all__ = [
    "SPEEDS",
    "Samples",
    "SpeedComparison",
    "Trajectory",
    "TrajectoryMetrics",
    "TrajectorySettings",
    "compare_speeds",
]

#: The paper's speed factors k (Sec. 6.1.1): slow, medium and fast.
SPEEDS = {"slow": 0.1, "medium": 0.5, "fast": 1.0}

#: The options ``from_path`` passes to ``safeplan.iso.timing.iso_time``.
ISO_OPTIONS = ("robot_mass", "payload", "allow_head_contact", "body_model", "check_period")

#: Version of the JSON layout written by :meth:`Trajectory.to_json`.
JSON_FORMAT = "safeplan.trajectory/1"


@dataclass(frozen=True)
class TrajectorySettings:
    """How a path is timed and sampled.

    control_period: time between samples of :meth:`Trajectory.sample` [s] (ours: 100 Hz).
    tolerance: largest per-joint distance between an intermediate path point and the
    trajectory [rad] (ours: one step of the planner's 0.1 rad grid); 0 stops at every point.
    """

    control_period: float = 0.01
    tolerance: float = 0.1


#: The settings used when none are given (built once: a frozen dataclass costs a
#: microsecond to build, a tenth of a single segment's timing).
_DEFAULT_SETTINGS = TrajectorySettings()


def _speed_factor(speed) -> float:
    if isinstance(speed, str):
        if speed not in SPEEDS:
            raise invalid(
                InputError, "speed", speed, f"expected a factor in (0, 1] or one of {list(SPEEDS)}"
            )
        return SPEEDS[speed]
    try:
        return float(speed)
    except (TypeError, ValueError):
        reason = "expected a number in (0, 1] or a preset name"
        raise invalid(InputError, "speed", speed, reason) from None


def _limit_arrays(limits, dof: int) -> tuple[list[float], list[float], list[float]]:
    """(max_velocity, max_acceleration, max_jerk) from a Robot, a mapping or an object."""
    if isinstance(limits, Robot):
        limits = limits.limits
    out = []
    for name in ("max_velocity", "max_acceleration", "max_jerk"):
        value = limits.get(name) if isinstance(limits, dict) else getattr(limits, name, None)
        if value is None:
            raise invalid(
                InputError, "limits", type(limits).__name__, f"needs {name} (or pass a Robot)"
            )
        arr = np.broadcast_to(np.asarray(value, dtype=float), (dof,))
        out.append([float(v) for v in arr])
    return out[0], out[1], out[2]


class Trajectory:
    """A timed joint trajectory, piecewise cubic per joint (eq. 13), at rest at both ends.

    Build one with :meth:`from_path`. ``duration`` [s], ``speed`` (k of eq. 14), ``dof``,
    ``joint_names``, ``settings``, ``max_deviation`` (bound on the per-joint distance from any
    path point to the trajectory [rad]), ``knots`` [s] and ``coefficients`` (pieces, dof, 4)
    of eq. 13 in each piece's local time.
    """

    def __init__(self, core: _CoreTrajectory, joint_names=None, robot: Robot | None = None):
        self._core = core
        self.robot = robot
        #: How the ISO/TS 15066 speed limit timed it (``safeplan.iso.IsoTiming``), or None.
        self.iso = None
        self._scene = None
        self._joint_names = list(joint_names) if joint_names else None

    @property
    def joint_names(self) -> list[str]:
        """One name per joint: given, the robot's, or ``joint1``...; read when first used."""
        if self._joint_names is None:
            names = self.robot.joint_names if self.robot is not None else []
            self._joint_names = names or [f"joint{i + 1}" for i in range(self.dof)]
        return self._joint_names

    @joint_names.setter
    def joint_names(self, names: list[str]) -> None:
        self._joint_names = list(names)

    @classmethod
    def from_path(
        cls,
        path,
        limits_or_robot,
        speed: float | str = 0.5,
        settings: TrajectorySettings | None = None,
        *,
        joint_names: list[str] | None = None,
        speed_limit: str | None = None,
        scene=None,
        iso_options: dict | None = None,
    ) -> Trajectory:
        """Times ``path`` (N, dof) [rad] under per-joint limits.

        limits_or_robot: a Robot (its limits; kept for metrics), or a mapping or object with
        ``max_velocity`` [rad/s], ``max_acceleration`` [rad/s^2] and ``max_jerk`` [rad/s^3]
        (arrays of dof, or scalars). speed: k in (0, 1] or "slow" / "medium" / "fast"
        (0.1 / 0.5 / 1.0, Sec. 6.1.1).

        speed_limit: None (the joint limits only) or "iso_ts_15066": also every robot point's
        approach speed toward every body region of ``scene``'s people at most that region's
        permissible speed v_max (:mod:`safeplan.iso.timing`; needs a Robot with inertials).
        iso_options: robot_mass, payload, allow_head_contact, body_model, check_period of
        :func:`safeplan.iso.timing.iso_time`. The result's ``iso`` says how it was timed.
        """
        settings = settings or _DEFAULT_SETTINGS
        q = real_array(path, "path")
        if q.ndim != 2 or q.shape[1] == 0:
            raise invalid(InputError, "path", q.shape, "expected an array (N, dof)")
        k = _speed_factor(speed)
        period, tolerance = settings.control_period, settings.tolerance
        if check_speed_limit(speed_limit) is not None:
            return cls._iso_timed(q, limits_or_robot, k, settings, joint_names, scene, iso_options)
        if isinstance(limits_or_robot, Robot):
            # The engine reads the robot's limits itself: no dict of lists per call.
            core = _CoreTrajectory._time_path_for(q, limits_or_robot, k, period, tolerance)
            return cls(core, joint_names, limits_or_robot)
        v, a, j = _limit_arrays(limits_or_robot, q.shape[1])
        core = _CoreTrajectory._time_path(q, v, a, j, k, float(period), float(tolerance))
        return cls(core, joint_names)

    @classmethod
    def _iso_timed(cls, q, robot, k, settings, joint_names, scene, iso_options) -> Trajectory:
        """``from_path`` with ``speed_limit="iso_ts_15066"``."""
        if not isinstance(robot, Robot):
            raise invalid(InputError, "limits_or_robot", type(robot).__name__,
                   "speed_limit='iso_ts_15066' needs a Robot (kinematics, inertials)")  # fmt: skip
        check_scene(scene, robot)
        options = dict(iso_options or {})
        unknown = sorted(set(options) - set(ISO_OPTIONS))
        if unknown:
            raise invalid(InputError, "iso_options", unknown, f"unknown; known: {ISO_OPTIONS}")
        period, tolerance = settings.control_period, settings.tolerance

        def time_fn(path, factors):
            core = _CoreTrajectory._time_path_for(path, robot, k, period, tolerance, factors)
            return cls(core, joint_names, robot)

        traj, timing = iso_time(q, scene, time_fn, **options)
        traj.iso = timing
        traj._scene = scene
        return traj

    # -- properties ---------------------------------------------------------------------

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return self._core.duration

    @property
    def speed(self) -> float:
        """Speed factor k of eq. 14."""
        return self._core.speed

    @property
    def dof(self) -> int:
        """Number of joints."""
        return self._core.dof

    @property
    def settings(self) -> TrajectorySettings:
        """The settings it was built with."""
        return TrajectorySettings(self._core.control_period, self._core.tolerance)

    @property
    def limits(self) -> dict[str, list[float]]:
        """The limits it respects at k = 1: max_velocity, max_acceleration, max_jerk."""
        c = self._core
        return {
            "max_velocity": c.max_velocity,
            "max_acceleration": c.max_acceleration,
            "max_jerk": c.max_jerk,
        }

    @property
    def max_deviation(self) -> float:
        """Upper bound on the per-joint distance from any path point to the trajectory [rad]."""
        return self._core.max_deviation

    @property
    def knots(self) -> np.ndarray:
        """Start of each cubic piece and the end [s]."""
        return self._core.knots

    @property
    def coefficients(self) -> np.ndarray:
        """b0..b3 of eq. 13 per piece and joint (pieces, dof, 4), in local time."""
        return self._core.coefficients

    @property
    def corners(self) -> np.ndarray:
        """The path after repeated and collinear points were merged (M, dof) [rad]."""
        return self._core.corners

    @property
    def nanoseconds(self) -> int:
        """Time the engine spent building it [ns]."""
        return self._core.nanoseconds

    def peaks(self) -> dict[str, np.ndarray]:
        """Exact per-joint peaks: velocity [rad/s], acceleration [rad/s^2], jerk [rad/s^3]."""
        v, a, j = self._core.peaks()
        return {"velocity": np.array(v), "acceleration": np.array(a), "jerk": np.array(j)}

    # -- sampling -----------------------------------------------------------------------

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd, qddd) at the times ``t`` [s], each (N, dof)."""
        _, q, qd, qdd, qddd = self._core.evaluate(np.atleast_1d(t))
        return q, qd, qdd, qddd

    def sample(self, dt: float | None = None) -> Samples:
        """Samples every ``dt`` [s] (the control period when None), the end included:
        ``.t``, ``.q``, ``.qd``, ``.qdd`` and the jerk ``.qddd``."""
        t, q, qd, qdd, qddd = self._core.sample(dt)
        return Samples(t, q, qd, qdd, qddd, self.joint_names)

    # -- metrics ------------------------------------------------------------------------

    def metrics(
        self,
        robot: Robot | None = None,
        evaluate: Callable[[np.ndarray], dict] | None = None,
        dt: float | None = None,
        scene=None,
    ) -> TrajectoryMetrics:
        """End-effector speed along the samples, and per-sample metrics from ``evaluate``.

        robot: the arm (the one the trajectory was built with when None). evaluate:
        ``evaluate(q_samples (N, dof)) -> dict of (N,) arrays`` (e.g. the danger criterion,
        I_s, D_CM, obstacle distance), stored in ``metrics.extra``. scene: a scene with people
        (the one of ``speed_limit="iso_ts_15066"`` when None): ``metrics.iso`` then holds the
        ISO margin per body region on the same samples (``safeplan.iso.margins``).
        """
        robot = robot or self.robot
        if robot is None:
            raise invalid(InputError, "robot", None, "the end-effector speed needs a robot")
        s = self.sample(dt)
        speed = _tool_speed(robot, s.q, s.qd)
        extra = {}
        if evaluate is not None:
            for name, values in dict(evaluate(s.q)).items():
                arr = np.asarray(values, dtype=float)
                if arr.shape[:1] != (len(s),):
                    raise invalid(
                        InputError, f"evaluate()[{name!r}]", arr.shape, f"expected ({len(s)},)"
                    )
                extra[name] = arr
        scene = scene if scene is not None else self._scene
        iso = None
        if scene is not None:
            check_scene(scene, robot)
            options = self.iso.options if self.iso is not None else ISO_DEFAULT_OPTIONS
            iso = iso_margins(scene, s, **options)
        return TrajectoryMetrics(
            t=s.t, tool_speed=speed, duration=self.duration, extra=extra, iso=iso
        )

    # -- export -------------------------------------------------------------------------

    def to_csv(self, path, dt: float | None = None, quantities=QUANTITIES) -> Path:
        """Writes samples as CSV: ``t``, then ``q_<joint>``... and, as ``quantities`` asks,
        ``qd_<joint>``... and ``qdd_<joint>``... (:func:`safeplan.trajectory_files.csv_text`)."""
        return write_text(path, files.csv_text(self.sample(dt), quantities))

    def to_json(self, path) -> Path:
        """Writes the exact trajectory (knots, cubic coefficients, limits, settings) as JSON."""
        return write_json(path, self._json_dict())

    def to_joint_trajectory(
        self, path, fmt: str | None = None, dt: float | None = None, quantities=QUANTITIES
    ) -> Path:
        """Writes samples in the field layout of ROS ``trajectory_msgs/JointTrajectory``.

        fmt: "yaml" or "json" (from the suffix when None); quantities left out of
        ``quantities`` are empty lists."""
        return files.write_joint_trajectory(path, self.sample(dt), fmt, quantities)

    @staticmethod
    def read_csv(path) -> Samples:
        """Samples written by :meth:`to_csv`."""
        return files.read_csv_text(Path(path).read_text())

    @classmethod
    def read_json(cls, path) -> Trajectory:
        """The trajectory written by :meth:`to_json`, exactly."""
        d = json.loads(Path(path).read_text())
        if d.get("format") != JSON_FORMAT:
            raise invalid(InputError, "format", d.get("format"), f"expected {JSON_FORMAT!r}")
        lim, st = d["limits"], d["settings"]
        core = _CoreTrajectory._from_parts(
            float(d["speed"]),
            lim["max_velocity"],
            lim["max_acceleration"],
            lim["max_jerk"],
            float(st["control_period"]),
            float(st["tolerance"]),
            [float(t) for t in d["knots"]],
            np.asarray(d["coefficients"], dtype=float),
            np.asarray(d["corners"], dtype=float),
            float(d["max_deviation"]),
        )
        return cls(core, d["joint_names"])

    @staticmethod
    def read_joint_trajectory(path, fmt: str | None = None) -> Samples:
        """Samples written by :meth:`to_joint_trajectory` (YAML or JSON)."""
        return files.read_joint_trajectory(path, fmt)

    def _json_dict(self) -> dict:
        return {
            "format": JSON_FORMAT,
            "joint_names": self.joint_names,
            "speed": self.speed,
            "duration": self.duration,
            "limits": self.limits,
            "settings": {
                "control_period": self.settings.control_period,
                "tolerance": self.settings.tolerance,
            },
            "max_deviation": self.max_deviation,
            "knots": self.knots.tolist(),
            "coefficients": self.coefficients.tolist(),
            "corners": self.corners.tolist(),
        }

    def __repr__(self) -> str:
        return f"Trajectory(dof={self.dof}, duration={self.duration:.4f} s, speed={self.speed})"


# -- metrics --------------------------------------------------------------------------------


def _tool_speed(robot: Robot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """|J_v(q) qd| of the tool point per sample [m/s]."""
    tool = robot.dof + 1
    return np.array(
        [np.linalg.norm(robot.jacobian(qi, tool)[:3] @ vi) for qi, vi in zip(q, qd, strict=True)]
    )


@dataclass
class TrajectoryMetrics:
    """Metrics along a sampled trajectory.

    t: sample times [s]; tool_speed: end-effector speed per sample [m/s]; duration [s];
    extra: per-sample arrays added by the ``evaluate`` hook. iso: the ISO margin per body
    region (``Trajectory.metrics(scene=...)``, or of an ISO-timed trajectory), else None.
    """

    t: np.ndarray
    tool_speed: np.ndarray
    duration: float
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    #: The ISO margin per body region (``safeplan.iso.IsoMargins``) when a scene was given.
    iso: object = None

    def iso_table(self) -> list[dict]:
        """Per body region, worst first: its smallest ISO margin [m/s] and where it binds
        (time [s], robot link, approach speed and v_max [m/s]); [] without ``iso``."""
        return self.iso.table() if self.iso is not None else []

    @property
    def peak_speed(self) -> float:
        """Largest end-effector speed [m/s]."""
        return float(self.tool_speed.max(initial=0.0))

    @property
    def mean_speed(self) -> float:
        """Time average of the end-effector speed: path length / duration [m/s]."""
        return self.path_length / self.duration if self.duration > 0 else 0.0

    @property
    def path_length(self) -> float:
        """Length of the end-effector path [m] (trapezoidal integral of the speed)."""
        return float(np.trapezoid(self.tool_speed, self.t))


@dataclass(frozen=True)
class SpeedComparison:
    """The paper's check (Sec. 6.1.1): are two trajectories' average speeds within 10%?

    mean_a, mean_b, peak_a, peak_b [m/s]; relative_difference: |mean_a - mean_b| over the
    larger mean; tolerance: the allowed relative difference; within: the verdict.
    """

    mean_a: float
    mean_b: float
    peak_a: float
    peak_b: float
    relative_difference: float
    tolerance: float

    @property
    def within(self) -> bool:
        """True when the average speeds differ by no more than ``tolerance``."""
        return self.relative_difference <= self.tolerance


def compare_speeds(
    traj_a, traj_b, robot: Robot | None = None, tolerance: float = 0.10
) -> SpeedComparison:
    """Average and peak end-effector speeds of two trajectories (or their metrics).

    Each argument is a Trajectory (measured with ``robot``, or the robot it was built with)
    or a TrajectoryMetrics. tolerance: the paper's 10% (Sec. 6.1.1).
    """
    ma, mb = (m if isinstance(m, TrajectoryMetrics) else m.metrics(robot) for m in (traj_a, traj_b))
    larger = max(ma.mean_speed, mb.mean_speed)
    diff = abs(ma.mean_speed - mb.mean_speed) / larger if larger > 0 else 0.0
    return SpeedComparison(
        ma.mean_speed, mb.mean_speed, ma.peak_speed, mb.peak_speed, diff, tolerance
    )
