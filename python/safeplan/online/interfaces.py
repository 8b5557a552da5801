"""The loop's inputs and outputs in ROS 2 shapes, and a callback API for a real pose tracker
and robot driver.

Shapes (plain dicts, so no ROS installation is needed): :func:`joint_state` is a
``sensor_msgs/JointState`` (header.stamp, name, position, velocity, effort); each replanned
segment is a ``trajectory_msgs/JointTrajectory`` (``safeplan.trajectory_files
.joint_trajectory``), as ``Episode.replanned`` and ``run``'s ``trajectory_N.json`` carry.

Callbacks (:class:`OnlineLoop`): a ``PoseTracker`` has ``latest() -> (t, keypoints (17, 3),
confidence (17,))`` or None (nothing yet), in the world frame [m]; a ``RobotDriver`` has
``state() -> JointState dict`` and ``command(JointState dict)`` (position, velocity and the
acceleration in ``effort``'s place is not sent: ``effort`` stays empty). ``OnlineLoop.step(t)``
runs one control step at time ``t`` [s] (the caller's clock: a timer at 10 ms); it never waits
for the planner (``Replanner(lockstep=False)``). :class:`FakeDriver` integrates the commands
exactly (the tests' robot).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .executive import Executive, StepInput
from .motion import STALE_AFTER, KeypointStream

__all__ = ["FakeDriver", "OnlineLoop", "PoseTracker", "RobotDriver", "joint_state"]


def joint_state(t: float, names, q, qd=None) -> dict:
    """A ``sensor_msgs/JointState`` as a dict."""
    ns = round(float(t) * 1e9)
    return {
        "header": {
            "stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000},
            "frame_id": "",
        },
        "name": list(names),
        "position": [float(x) for x in q],
        "velocity": [] if qd is None else [float(x) for x in qd],
        "effort": [],
    }


class PoseTracker(Protocol):
    def latest(self): ...


class RobotDriver(Protocol):
    def state(self) -> dict: ...
    def command(self, msg: dict) -> None: ...


class FakeDriver:
    """A robot that goes exactly where it is commanded; ``sent`` keeps every command."""

    def __init__(self, names, q0):
        self.names, self.q, self.qd, self.t = (
            list(names),
            np.array(q0, float),
            np.zeros(len(q0)),
            0.0,
        )
        self.sent: list[dict] = []

    def state(self) -> dict:
        return joint_state(self.t, self.names, self.q, self.qd)

    def command(self, msg: dict) -> None:
        self.sent.append(msg)
        stamp = msg["header"]["stamp"]
        self.t = stamp["sec"] + stamp["nanosec"] * 1e-9
        self.q, self.qd = np.array(msg["position"]), np.array(msg["velocity"])


class OnlineLoop:
    """An executive driven by callbacks: each ``step(t)`` reads the tracker, runs the safety
    module and the executive, and commands the driver. A tracker answering None or a frame
    older than ``stale_after`` [s] stops the robot (stale data means stop)."""

    def __init__(
        self,
        executive: Executive,
        tracker: PoseTracker,
        driver: RobotDriver,
        stale_after: float = STALE_AFTER,
        approval=None,
    ):
        self.executive, self.tracker, self.driver = executive, tracker, driver
        self.stale_after, self.approval = stale_after, approval
        self.names = driver.state()["name"]
        self._last = None

    def step(self, t: float):
        got = self.tracker.latest()
        if got is not None:
            kt, kp, conf = got
            if self._last is None or kt > self._last[0]:
                self._last = (kt, np.asarray(kp, float), np.asarray(conf, float))
        if self._last is None:
            raise RuntimeError("no pose from the tracker yet: the loop cannot start")
        kt, kp, conf = self._last
        stream = KeypointStream([kt], [kp], [conf], name="tracker")
        stale = (t - kt) > self.stale_after or not stream.usable[0]
        prims = stream.primitives
        safety = self.executive.safety
        speed = self._person_speed(kt, prims)
        safety.set_motion(prims)
        safety.human_speeds = np.array([speed * self.executive.dt])  # assess reads speed x dt
        out = self.executive.step(StepInput(float(t), 0, prims, bool(stale), self._approval(t)))
        self.driver.command(joint_state(t, self.names, out.q, out.qd))
        return out

    def _person_speed(self, kt: float, prims) -> float:
        """The fastest capsule end's speed between the last two tracker frames [m/s]."""
        prev, self._prev = getattr(self, "_prev", None), (kt, prims.capsules[0, :, :6].copy())
        if prev is None or kt <= prev[0]:
            return 0.0 if prev is None else getattr(self, "_speed", 0.0)
        moved = np.abs(prims.capsules[0, :, :6] - prev[1]).reshape(-1, 3)
        self._speed = float(np.linalg.norm(moved, axis=1).max() / (kt - prev[0]))
        return self._speed

    def _approval(self, t: float) -> float:
        return 1.0 if self.approval is None else float(self.approval(t))
