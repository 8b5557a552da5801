"""Trajectories: minimum-time, jerk-limited timing of a joint path (Sec. 6.1.1, eqs. 13-14).

>>> import safeplan as sp
>>> robot = sp.robots.planar3()
>>> traj = sp.Trajectory.from_path([[0, 0, 0], [1.0, 0.5, 0], [1.2, 0.5, 0.3]], robot, speed="fast")
>>> t, q, qd, qdd = traj.sample()
>>> bool(abs(qd).max() <= max(robot.limits["max_velocity"]))
True

The engine (``safeplan::trajectory``) builds a piecewise cubic per joint (eq. 13): each
corner-to-corner segment is a 7-phase rest-to-rest move with a trapezoidal acceleration, in
minimum time under the velocity, acceleration and jerk limits; segments blend through
intermediate points within ``TrajectorySettings.tolerance``; the speed factor k scales time,
r = k t (eq. 14). Exports: CSV, JSON, and the field layout of ROS
``trajectory_msgs/JointTrajectory`` as YAML or JSON; every file is written whole or not at all.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._arrays import real_array
from ._core import Robot
from ._core import Trajectory as _CoreTrajectory
from .atomic import write_json, write_text
from .errors import InputError, _raise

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


class Samples:
    """Samples of a trajectory; unpacks as ``t, q, qd, qdd``.

    t: (N,) [s]; q, qd, qdd: (N, dof) [rad, rad/s, rad/s^2]; qddd: (N, dof) jerk [rad/s^3]
    or None where a file does not carry it; joint_names: one per joint.
    """

    def __init__(self, t, q, qd, qdd, qddd=None, joint_names=None):
        self.t = np.asarray(t, dtype=float)
        self.q = np.asarray(q, dtype=float)
        self.qd = np.asarray(qd, dtype=float)
        self.qdd = np.asarray(qdd, dtype=float)
        self.qddd = None if qddd is None else np.asarray(qddd, dtype=float)
        self.joint_names = list(joint_names or [f"joint{i + 1}" for i in range(self.q.shape[1])])

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.t, self.q, self.qd, self.qdd))

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return f"Samples(n={len(self.t)}, dof={self.q.shape[1]})"


def _speed_factor(speed) -> float:
    if isinstance(speed, str):
        if speed not in SPEEDS:
            _raise(
                InputError, "speed", speed, f"expected a factor in (0, 1] or one of {list(SPEEDS)}"
            )
        return SPEEDS[speed]
    try:
        return float(speed)
    except (TypeError, ValueError):
        _raise(InputError, "speed", speed, "expected a number in (0, 1] or a preset name")
        raise AssertionError from None  # unreachable


def _limit_arrays(limits, dof: int) -> tuple[list[float], list[float], list[float]]:
    """(max_velocity, max_acceleration, max_jerk) from a Robot, a mapping or an object."""
    if isinstance(limits, Robot):
        limits = limits.limits
    out = []
    for name in ("max_velocity", "max_acceleration", "max_jerk"):
        value = limits.get(name) if isinstance(limits, dict) else getattr(limits, name, None)
        if value is None:
            _raise(InputError, "limits", type(limits).__name__, f"needs {name} (or pass a Robot)")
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
        self.joint_names = list(joint_names or [f"joint{i + 1}" for i in range(core.dof)])

    @classmethod
    def from_path(
        cls,
        path,
        limits_or_robot,
        speed: float | str = 0.5,
        settings: TrajectorySettings | None = None,
        *,
        joint_names: list[str] | None = None,
    ) -> Trajectory:
        """Times ``path`` (N, dof) [rad] under per-joint limits.

        limits_or_robot: a Robot (its limits; kept for metrics), or a mapping or object with
        ``max_velocity`` [rad/s], ``max_acceleration`` [rad/s^2] and ``max_jerk`` [rad/s^3]
        (arrays of dof, or scalars). speed: k in (0, 1] or "slow" / "medium" / "fast"
        (0.1 / 0.5 / 1.0, Sec. 6.1.1).
        """
        settings = settings or TrajectorySettings()
        q = real_array(path, "path")
        if q.ndim != 2 or q.shape[1] == 0:
            _raise(InputError, "path", q.shape, "expected an array (N, dof)")
        robot = limits_or_robot if isinstance(limits_or_robot, Robot) else None
        if robot is not None and robot.dof != q.shape[1]:
            _raise(InputError, "path", q.shape, f"robot '{robot.name}' has {robot.dof} joints")
        v, a, j = _limit_arrays(limits_or_robot, q.shape[1])
        core = _CoreTrajectory._time_path(
            q,
            v,
            a,
            j,
            _speed_factor(speed),
            float(settings.control_period),
            float(settings.tolerance),
        )
        names = joint_names or (robot.joint_names if robot is not None else None)
        return cls(core, names, robot)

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
        """Samples every ``dt`` [s] (the control period when None), the end included.

        Unpacks as ``t, q, qd, qdd``; the jerk is ``.qddd``.
        """
        t, q, qd, qdd, qddd = self._core.sample(dt)
        return Samples(t, q, qd, qdd, qddd, self.joint_names)

    # -- metrics ------------------------------------------------------------------------

    def metrics(
        self,
        robot: Robot | None = None,
        evaluate: Callable[[np.ndarray], dict] | None = None,
        dt: float | None = None,
    ) -> TrajectoryMetrics:
        """End-effector speed along the samples, and per-sample metrics from ``evaluate``.

        robot: the arm (the one the trajectory was built with when None). evaluate:
        ``evaluate(q_samples (N, dof)) -> dict of (N,) arrays`` (e.g. the danger criterion,
        I_s, D_CM, obstacle distance), stored in ``metrics.extra``.
        """
        robot = robot or self.robot
        if robot is None:
            _raise(InputError, "robot", None, "the end-effector speed needs a robot")
        s = self.sample(dt)
        speed = _tool_speed(robot, s.q, s.qd)
        extra = {}
        if evaluate is not None:
            for name, values in dict(evaluate(s.q)).items():
                arr = np.asarray(values, dtype=float)
                if arr.shape[:1] != (len(s),):
                    _raise(InputError, f"evaluate()[{name!r}]", arr.shape, f"expected ({len(s)},)")
                extra[name] = arr
        return TrajectoryMetrics(t=s.t, tool_speed=speed, duration=self.duration, extra=extra)

    # -- export -------------------------------------------------------------------------

    def to_csv(self, path, dt: float | None = None) -> Path:
        """Writes samples as CSV: t, q..., qd..., qdd... with a header naming each column."""
        return write_text(path, _csv_text(self.sample(dt)))

    def to_json(self, path) -> Path:
        """Writes the exact trajectory (knots, cubic coefficients, limits, settings) as JSON."""
        return write_json(path, self._json_dict())

    def to_joint_trajectory(self, path, fmt: str | None = None, dt: float | None = None) -> Path:
        """Writes samples in the field layout of ROS ``trajectory_msgs/JointTrajectory``.

        fmt: "yaml" or "json" (from the suffix when None).
        """
        fmt = _format(path, fmt)
        msg = _joint_trajectory_dict(self.sample(dt))
        if fmt == "json":
            return write_json(path, msg)
        return write_text(path, _joint_trajectory_yaml(msg))

    @staticmethod
    def read_csv(path) -> Samples:
        """Samples written by :meth:`to_csv`."""
        return _read_csv(Path(path).read_text())

    @classmethod
    def read_json(cls, path) -> Trajectory:
        """The trajectory written by :meth:`to_json`, exactly."""
        d = json.loads(Path(path).read_text())
        if d.get("format") != JSON_FORMAT:
            _raise(InputError, "format", d.get("format"), f"expected {JSON_FORMAT!r}")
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
        text = Path(path).read_text()
        msg = (
            json.loads(text) if _format(path, fmt) == "json" else _parse_joint_trajectory_yaml(text)
        )
        return _samples_from_joint_trajectory(msg)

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
    extra: per-sample arrays added by the ``evaluate`` hook.
    """

    t: np.ndarray
    tool_speed: np.ndarray
    duration: float
    extra: dict[str, np.ndarray] = field(default_factory=dict)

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


# -- file formats ---------------------------------------------------------------------------


def _format(path, fmt: str | None) -> str:
    fmt = fmt or ("json" if str(path).lower().endswith(".json") else "yaml")
    if fmt not in ("yaml", "json"):
        _raise(InputError, "fmt", fmt, "expected 'yaml' or 'json'")
    return fmt


def _csv_text(s: Samples) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    names = s.joint_names
    w.writerow(
        ["t", *(f"q_{n}" for n in names), *(f"qd_{n}" for n in names), *(f"qdd_{n}" for n in names)]
    )
    for row in np.column_stack([s.t, s.q, s.qd, s.qdd]):
        w.writerow([repr(float(v)) for v in row])
    return out.getvalue()


def _read_csv(text: str) -> Samples:
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(rows[0]))
    dof = (len(header) - 1) // 3
    if header[0] != "t" or len(header) != 1 + 3 * dof:
        _raise(InputError, "csv", header[:4], "expected columns t, q..., qd..., qdd...")
    names = [h[2:] for h in header[1 : 1 + dof]]
    return Samples(
        body[:, 0],
        body[:, 1 : 1 + dof],
        body[:, 1 + dof : 1 + 2 * dof],
        body[:, 1 + 2 * dof :],
        None,
        names,
    )


def _duration(t: float) -> dict:
    """builtin_interfaces/Duration of `t` [s], nanoseconds rounded."""
    ns = round(t * 1e9)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _joint_trajectory_dict(s: Samples) -> dict:
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": s.joint_names,
        "points": [
            {
                "positions": [float(v) for v in q],
                "velocities": [float(v) for v in qd],
                "accelerations": [float(v) for v in qdd],
                "effort": [],
                "time_from_start": _duration(float(t)),
            }
            for t, q, qd, qdd in zip(s.t, s.q, s.qd, s.qdd, strict=True)
        ],
    }


def _samples_from_joint_trajectory(msg: dict) -> Samples:
    pts = msg["points"]
    t = [p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in pts]
    field_rows = {k: [p[k] for p in pts] for k in ("positions", "velocities", "accelerations")}
    return Samples(
        t,
        field_rows["positions"],
        field_rows["velocities"],
        field_rows["accelerations"],
        None,
        msg["joint_names"],
    )


def _yaml_list(values) -> str:
    return (
        "["
        + ", ".join(repr(float(v)) if not isinstance(v, str) else json.dumps(v) for v in values)
        + "]"
    )


def _joint_trajectory_yaml(msg: dict) -> str:
    """The message in YAML, in the layout ``ros2 topic echo`` prints (flow-style lists)."""
    lines = [
        "header:",
        "  stamp: {sec: 0, nanosec: 0}",
        "  frame_id: ''",
        "joint_names: " + _yaml_list(msg["joint_names"]),
        "points:",
    ]
    for p in msg["points"]:
        d = p["time_from_start"]
        lines += [
            "- positions: " + _yaml_list(p["positions"]),
            "  velocities: " + _yaml_list(p["velocities"]),
            "  accelerations: " + _yaml_list(p["accelerations"]),
            "  effort: []",
            f"  time_from_start: {{sec: {d['sec']}, nanosec: {d['nanosec']}}}",
        ]
    return "\n".join(lines) + "\n"


def _yaml_value(text: str):
    """A scalar, a flow list or a flow mapping of the layout written above."""
    text = text.strip()
    if text.startswith("[") and text.endswith("]"):
        inner = text[1:-1].strip()
        return [_yaml_value(v) for v in inner.split(",")] if inner else []
    if text.startswith("{") and text.endswith("}"):
        items = (kv.split(":", 1) for kv in text[1:-1].split(",") if kv.strip())
        return {k.strip(): _yaml_value(v) for k, v in items}
    if text[:1] in "\"'":
        return text[1:-1]
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _parse_joint_trajectory_yaml(text: str) -> dict:
    """Reads the YAML layout of :func:`_joint_trajectory_yaml` (no PyYAML needed)."""
    msg: dict = {"points": []}
    point: dict | None = None
    for number, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        line = raw[2:] if raw.startswith("- ") else raw
        if raw.startswith("- "):
            point = {}
            msg["points"].append(point)
        key, sep, value = line.strip().partition(":")
        if not sep:
            _raise(InputError, f"yaml line {number}", raw, "expected 'key: value'")
        if point is not None and (raw.startswith("- ") or raw.startswith("  ")):
            point[key] = _yaml_value(value)
        elif not raw.startswith(" ") and value.strip():
            msg[key] = _yaml_value(value)
    for i, p in enumerate(msg["points"]):
        for k in ("positions", "velocities", "accelerations", "time_from_start"):
            if k not in p:
                _raise(InputError, f"points[{i}].{k}", None, "missing field")
    if "joint_names" not in msg:
        _raise(InputError, "joint_names", None, "missing field")
    if any(not math.isfinite(v) for p in msg["points"] for v in p["positions"]):
        _raise(InputError, "positions", "non-finite", "positions must be finite")
    return msg
