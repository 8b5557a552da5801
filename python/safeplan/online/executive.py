"""The executives that run a global plan next to a moving person, one control step at a time.

``open_loop``: the plan as timed (rate 1). ``separation``: speed-and-separation monitoring
only: a jerk-limited protective stop whenever the distance is inside S_p, resumed once it is
S_p + hysteresis again. ``full``: the paper's loop (Fig. 1): the speed factor is the least of
the approval's, the danger's and the warning zone's; then, in order, a protective stop
(inside S_p, danger >= danger_high, or stale tracking); stopped and still threatened for
``deviate_after``, a deviation to a nearby lower-danger configuration and a hold, with a
replan requested from there; clear again for ``clear_time``: the replanned path if it came,
else back along the deviation, and on.

Every motion is a :class:`~.follower.PathFollower` started at rest where the robot rests, so
switching paths never jumps in q or qd (tests/test_online.py checks both).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .approval import speed_from_approval
from .follower import PathFollower

__all__ = ["EXECUTIVES", "Executive", "StepInput", "StepOutput"]

EXECUTIVES = ("open_loop", "separation", "full")
#: Deviation steps tried per gross joint [rad] (ours).
DEVIATION_STEPS = (0.15, -0.15, 0.3, -0.3)


@dataclass
class StepInput:
    t: float
    index: int  # the frame of the person's motion (SafetyModule.set_motion)
    prims: object  # that frame's BodyPrimitives
    stale: bool
    approval: float


@dataclass
class StepOutput:
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    rate: float
    target: float
    action: str
    assessment: object


class Executive:
    """Runs ``paths`` (one per segment, each from the previous one's end) under ``kind``.

    safety: a ``SafetyModule``; masks(segment) -> (capsule_mask, box_mask) of the regions that
    count (None: all of them); replanner: a ``Replanner`` (full loop only)."""

    def __init__(self, kind, paths, robot, safety, masks=None, replanner=None, dt: float = 0.01):
        self.kind, self.robot, self.safety, self.dt = kind, robot, safety, dt
        self.masks = masks or (lambda segment: None)
        self.paths = [np.asarray(p, float) for p in paths]
        self.replanner = replanner if kind == "full" else None
        self.segment = 0
        self.follower = PathFollower.along(self.paths[0], robot, period=dt)
        self.mode = "follow"
        self._since = 0.0  # when the current threatened/clear spell began
        self._back = None  # the follower to resume after a deviation
        self._clear_since = None  # when the current clear spell began (None: not clear)
        self.stops = 0
        self.deviations = 0
        self.switches = 0
        #: The followers of the replanned segments, in the order they were switched to.
        self.replanned: list[PathFollower] = []

    @property
    def done(self) -> bool:
        return self.segment >= len(self.paths)

    def _set_mode(self, mode: str, t: float) -> None:
        if mode != self.mode:
            if mode == "stop":
                self.stops += 1
            self.mode, self._since = mode, t

    def _start(self, path) -> None:
        self.follower = PathFollower.along(path, self.robot, period=self.dt)

    def step(self, inp: StepInput) -> StepOutput:
        f = self.follower
        q, _, _ = f.state()
        self.safety.count(self.masks(self.segment))
        a = self.safety.assess(q, inp.index, self.dt, f.stop_time(), f.stop_fraction())
        clear = self._clear(inp, a)
        self._clear_since = (
            (self._clear_since if self._clear_since is not None else inp.t) if clear else None
        )
        target = getattr(self, f"_{self.kind}")(inp, a, q)
        self.follower.step(target, self.dt)
        if self.follower.done and self.mode in ("follow", "stop"):
            self._next_segment()
        q, qd, qdd = self.follower.state()
        return StepOutput(q, qd, qdd, self.follower.rate, target, self.mode, a)

    def _next_segment(self) -> None:
        self.segment += 1
        if self.segment < len(self.paths):
            q_now = self.follower.state()[0]
            path = self.paths[self.segment]
            if np.abs(path[0] - q_now).max() > 1e-9:  # after a replan: join where the robot is
                path = np.vstack([q_now, path])
            self._start(path)

    # ----- policies ----------------------------------------------------------------------------

    def _open_loop(self, inp, a, q) -> float:
        return 1.0

    def _separation(self, inp, a, q) -> float:
        s = self.safety.settings
        if inp.stale or a.distance <= a.protective:
            self._set_mode("stop", inp.t)
        elif self._clear_for(inp.t) >= s.clear_time:
            self._set_mode("follow", inp.t)
        return 0.0 if self.mode == "stop" else 1.0

    def _clear_for(self, t: float) -> float:
        return -1.0 if self._clear_since is None else t - self._clear_since + 1e-9

    def _threat(self, inp, a) -> bool:
        s = self.safety.settings
        return inp.stale or a.distance <= a.protective or a.danger >= s.danger_high

    def _clear(self, inp, a) -> bool:
        s = self.safety.settings
        if inp.stale or a.danger >= s.danger_high or a.distance <= a.protective:
            return False
        # outside S_p by the hysteresis, or outside it with the person keeping still
        return a.distance > a.protective + s.hysteresis or a.human_speed <= s.still_speed

    def _full(self, inp, a, q) -> float:
        s, t = self.safety.settings, inp.t
        threat = self._threat(inp, a)
        at_rest = self.follower.rate == 0.0 and self.follower.rate_dot == 0.0
        if self.mode == "follow":
            if threat:
                self._set_mode("stop", t)
                return 0.0
            return min(speed_from_approval(inp.approval), a.zone_speed, a.danger_speed)
        if self.mode == "stop":
            if self._clear_for(t) >= s.clear_time:
                self._set_mode("follow", t)
                return min(speed_from_approval(inp.approval), a.zone_speed, a.danger_speed)
            if at_rest and t - self._since >= s.deviate_after:
                self._deviate(inp, a, q, t)
            return 0.0
        if self.mode == "deviate":
            if self.follower.done:
                self._set_mode("hold", t)
                return 0.0
            return 0.0 if inp.stale or a.distance <= 0.5 * a.protective else 1.0
        if self.mode == "return":
            if self.follower.done:  # a trajectory rests at its end: q' = 0 there
                self.follower = self._back
                self._set_mode("follow", t)
            return 0.0 if threat else 1.0
        # hold: wait until clear, then take the replan or go back
        if self.replanner is not None:
            got = self.replanner.poll(t)
            if got is not None:
                self._replanned = got
        if self._clear_for(t) >= s.clear_time:
            self._leave_hold(q, t)
        return 0.0

    def _deviate(self, inp, a, q, t) -> None:
        best = self._deviation(inp, a, q)
        self._back = self.follower
        self._replanned = None
        if best is None:
            self._set_mode("hold", t)  # nowhere better nearby: hold where it stopped
        else:
            self.deviations += 1
            self._start(np.vstack([q, best]))
            self._set_mode("deviate", t)
        if self.replanner is not None:
            rest = best if best is not None else q
            self.replanner.request(t, rest, (self.segment, inp))

    def _deviation(self, inp, a, q):
        """A nearby configuration of lower danger and no less distance, clear of obstacles."""
        lo, hi = (np.asarray(self.robot.limits[k]) for k in ("lower", "upper"))
        masks = self.masks(self.segment)
        best, best_key = None, (a.danger, -a.distance)
        for j in range(self.robot.gross_joints):
            for step in DEVIATION_STEPS:
                c = q.copy()
                c[j] += step
                if c[j] < lo[j] or c[j] > hi[j]:
                    continue
                ok = True
                for x in (0.5, 1.0):
                    m = q + x * (c - q)
                    d = self._distance(m, inp.prims, masks)
                    if d < a.distance or self.safety.clearance(m) < 0.02:
                        ok = False
                        break
                if not ok:
                    continue
                key = (self.safety.danger(c, inp.prims.com[0]), -d)
                if key < best_key and (key[0] < a.danger - 0.02 or -key[1] > a.distance + 0.05):
                    best, best_key = c, key
        return best

    def _distance(self, q, prims, masks) -> float:
        from .separation import person_distance

        masks = masks or (None, None)
        return person_distance(self.safety.balls(q), prims.capsules[0], prims.boxes[0], *masks)[0]

    def _leave_hold(self, q, t) -> None:
        new = getattr(self, "_replanned", None)
        if isinstance(new, np.ndarray) and len(new) >= 2 and np.abs(new[0] - q).max() < 1e-6:
            rest = self.paths[self.segment + 1 :]
            self.paths = self.paths[: self.segment] + [new] + rest
            self._start(new)
            self.replanned.append(self.follower)
            self.switches += 1
            self._set_mode("follow", t)
            return
        if self.follower is self._back:
            self._set_mode("follow", t)
            return
        back = self._back.state()[0]
        self._start(np.vstack([q, back]))
        self._set_mode("return", t)
