"""The executives that run a global plan next to a moving person, one control step at a time.

``open_loop``: the plan as timed (rate 1). ``separation``: ISO/TS 15066 speed-and-separation
monitoring only (clause 5.5.4): the speed factor is reduced so that the protective distance
S_p holds, a jerk-limited protective stop where no speed does, resumed once a speed does for
``clear_time``. ``full``: the paper's loop (Fig. 1): the same guard, the speed factor also the
least of the approval's and the danger's; stopped and still blocked for ``deviate_after``, a
replan from the current rest configuration to the segment's goal with the person where the
tracker sees them now (background, bounded budget, never waited for); a failed replan, a
deviation to a nearby configuration farther from the person and a hold (the paper's safety
module), then a replan from there or, once clear, back along the deviation; no progress for
``abort_after``: the task is aborted (action "abort"), reported.

**The separation compared correctly** (:meth:`Executive.guard`). ISO/TS 15066 eq. (1)
S_p = S_h + S_r + S_s + C + Z_d + Z_r charges the robot's *directed* travel toward the person
during the reaction and the stop (S_r + S_s, the integrals of its speed toward the person).
The executive knows the path ahead, so it charges exactly that: for a speed factor r, the
link balls are followed along the path over the distance a stop begun after the reaction
time covers, r (T_r + T_s(r)), and the closest they come to the person's current pose,
less the sampling bound, must stay above the part of S_p that does not depend on the robot,
S_h + C + Z_d + Z_r (``separation.standing_distance``, with the person's measured or ISO 13855
speed). A robot at rest or moving tangentially is not charged a travel it does not make
(the fastest-ball stand-in of ``SafetyModule.assess``, still logged as ``protective_distance``,
charges every ball's speed in every direction). A motion whose path ahead does not bring any
ball closer to the person (by more than ``approach_tolerance``) increases the separation and
is allowed even inside S_p (ISO/TS 15066 5.5.4: SSM protects against the robot's *approach*;
the standard's remedies include "an alternative path which does not violate S_p"), while
the person keeps still (``SafetySettings.still_speed``: a person walking into a robot that
moves away would meet it moving) and never in contact (distance <= 0).

**Power and force limiting inside S_p** (the full loop only; ``SafetySettings.pfl``, the
rule ours). ISO/TS 15066 knows two collaborative operations for a person near a moving robot:
speed and separation monitoring (5.5.4: keep S_p) and power and force limiting (5.5.5 with
Annex A: contact allowed, a transient contact at a relative speed of at most v_max =
F_T / sqrt(mu k), A.3.2, with F_T, k and m_H of the body region from Tables A.2 and A.3 as
``safeplan.iso`` holds them). A hand-over needs the second where the goal lies inside S_p:
puma_person's is 0.037 m from the seated person's thigh, S_p at rest 0.072 m. So where the
person keeps still (measured speed <= ``SafetySettings.still_speed``), is not touched, and
the segment is interactive ("interactive", the default; "always": every segment), a speed
factor whose stop does not keep S_p is still allowed when (1) at that factor the fastest link
ball over the path ahead the stop covers, plus the person's measured speed (the relative
speed of A.3.2), stays within v_max of the nearest body region (m_R the effective mass at the
nearest ball toward it, as ``SafetySettings.robot_mass`` says; a region the body model does
not name has no v_max, and no PFL),
and (2) the stop still lands with the path's balls farther than v_h (T_r + T_s) + Z_r from the
person: their measured travel while the robot reacts and stops, and the robot's position
error. Left out are Z_d, C and the floor of the measured speed: where the person may be beyond
what the tracker sees, which a contact at most v_max now covers. A person moving faster than
``still_speed`` gets the SSM verdict, a protective stop inside S_p. From the step whose verdict
needed PFL until a stop from the current state keeps S_p again or the robot rests, the robot
is "in PFL" (``Executive.in_pfl``, logged as ``pfl``), and the episode summary counts the
contacts there apart (``contacts_pfl``, ``contacts_pfl_above_iso``); they are contacts while
moving all the same.

Every motion is a :class:`~.follower.PathFollower` started at rest where the robot rests, so
switching paths never jumps in q or qd (tests/test_online.py checks both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .approval import speed_from_approval
from .follower import PathFollower
from .separation import ball_distances, standing_distance

__all__ = ["EXECUTIVES", "Executive", "ExecutiveSettings", "Lookahead", "StepInput", "StepOutput"]

EXECUTIVES = ("open_loop", "separation", "full")
#: Deviation steps tried per gross joint [rad] (ours).
DEVIATION_STEPS = (0.15, -0.15, 0.3, -0.3)


@dataclass(frozen=True)
class ExecutiveSettings:
    """Parameters of the executives beyond the safety module's (all ours)."""

    #: Speed factors tried, fastest first: the fastest whose stop keeps S_p is commanded.
    rates: tuple = (1.0, 0.7, 0.5, 0.35, 0.25, 0.15, 0.1, 0.05)
    #: A path ahead that comes no closer than now less this [m] does not approach.
    approach_tolerance: float = 0.002
    #: No progress for this long [s]: abort (reported as action "abort"). Progress: a new
    #: segment, or the robot nearer its goal than ever (largest joint) by ``progress_step``.
    abort_after: float = 30.0
    progress_step: float = 0.02
    #: After a failed replan, wait this long [s] before the next request from the same place.
    replan_retry: float = 1.0
    #: Deviations per segment at most (then replans and waiting only).
    max_deviations: int = 3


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


class Lookahead:
    """A follower's link balls along its nominal trajectory, sampled at the control period,
    with each sample's largest ball step to the next and each ball's travel so far (for
    the bound between samples and for leaving out balls that cannot come near)."""

    def __init__(self, follower: PathFollower, safety):
        smp = follower.trajectory.sample()
        self.t = np.asarray(smp.t, float)
        balls = np.array([safety.balls(q) for q in smp.q])
        self.centres, self.radii = balls[..., :3], balls[0, :, 3]
        steps = np.linalg.norm(np.diff(self.centres, axis=0), axis=-1)  # (N-1, B)
        self.step = np.concatenate([steps.max(axis=1), [0.0]]) if len(steps) else np.zeros(1)
        zero = np.zeros((1, self.centres.shape[1]))
        self.travel = np.vstack([zero, np.cumsum(steps, axis=0)]) if len(steps) else zero
        # the fastest ball's speed from each sample to the next at rate 1 [m/s]
        dt = np.diff(self.t) if len(self.t) > 1 else np.ones(0)
        self.speed = np.concatenate([self.step[:-1] / np.maximum(dt, 1e-12), [0.0]])


@dataclass
class Guard:
    """One step's verdict: the fastest allowed speed factor (0: none), whether the current
    rate may continue (False: a protective stop), and whether the path ahead approaches."""

    rate: float
    keep: bool
    approaches: bool
    margin: float  # closest ahead less the standing distance, at the fastest rate [m]
    #: The verdict needs power and force limiting: the rate's stop does not keep S_p.
    pfl: bool = False
    #: The current state's stop keeps S_p (or its exceptions): nothing left to PFL.
    separated: bool = True


class Executive:
    """Runs ``paths`` (one per segment, each from the previous one's end) under ``kind``.

    safety: a ``SafetyModule``; masks(segment) -> (capsule_mask, box_mask) of the regions that
    count (None: all of them); replanner: a ``Replanner`` (full loop only)."""

    def __init__(
        self,
        kind,
        paths,
        robot,
        safety,
        masks=None,
        replanner=None,
        dt: float = 0.01,
        settings: ExecutiveSettings | None = None,
        interactive=None,
    ):
        self.kind, self.robot, self.safety, self.dt = kind, robot, safety, dt
        self.xs = settings or ExecutiveSettings()
        self.masks = masks or (lambda segment: None)
        #: Per segment: interactive (``SafetySettings.pfl`` = "interactive"); None: none is.
        self.interactive = [bool(x) for x in interactive] if interactive is not None else []
        #: Inside S_p because power and force limiting let the robot in: set by a step whose
        #: verdict needed PFL, cleared once a stop from the current state keeps S_p again or
        #: the robot rests (logged, so that contacts it admits are counted apart).
        self.in_pfl = False
        self.pfl_steps = 0
        self.paths = [np.asarray(p, float) for p in paths]
        self.replanner = replanner if kind == "full" else None
        self.segment = 0
        self.mode = "follow"  # follow, stop, abort
        self.motion = "path"  # what the follower runs: path, deviate, return
        self._since = 0.0  # when the current mode began
        self._back = None  # the path follower to go back to after a deviation
        self._clear_since = None  # when the current clear spell began (None: not clear)
        self._progress_t = 0.0  # when the task last progressed
        self._best_left = math.inf  # the segment goal's nearest approach so far [rad]
        self._failed = None  # (t, q) of the last failed replan
        self._segment_deviations = 0
        self.stops = 0
        self.deviations = 0
        self.switches = 0
        self.aborted = False
        #: The followers of the replanned segments, in the order they were switched to.
        self.replanned: list[PathFollower] = []
        self._start(self.paths[0], "path")

    @property
    def done(self) -> bool:
        return self.segment >= len(self.paths)

    def _set_mode(self, mode: str, t: float) -> None:
        if mode != self.mode:
            if mode == "stop" and self.mode == "follow":
                self.stops += 1
            self.mode, self._since = mode, t

    def _start(self, path, motion: str) -> None:
        self.follower = PathFollower.along(path, self.robot, period=self.dt)
        self.motion = motion
        self.look = Lookahead(self.follower, self.safety) if self.kind != "open_loop" else None

    def _action(self) -> str:
        if self.mode == "follow":
            return {"path": "follow", "deviate": "deviate", "return": "return"}[self.motion]
        if self.mode == "stop" and self.motion == "return" and self.follower.s == 0.0:
            return "hold"  # at rest where a deviation ended
        return self.mode

    def step(self, inp: StepInput) -> StepOutput:
        f = self.follower
        q, _, _ = f.state()
        self.safety.count(self.masks(self.segment))
        a = self.safety.assess(q, inp.index, self.dt, f.stop_time(), f.stop_fraction())
        g = self.guard(inp, a) if self.kind != "open_loop" else None
        if g is not None:
            resting = f.rate == 0.0 and f.rate_dot == 0.0
            self.in_pfl = g.pfl or (self.in_pfl and not g.separated and not resting)
            self.pfl_steps += int(g.pfl)
        clear = g is not None and g.rate > 0.0
        self._clear_since = (
            (self._clear_since if self._clear_since is not None else inp.t) if clear else None
        )
        target = getattr(self, f"_{self.kind}")(inp, a, q, g)
        self.follower.step(target, self.dt)
        if self.follower.done and self.mode == "follow":
            self._finished(inp.t, inp)
        self._progress(inp.t)
        q, qd, qdd = self.follower.state()
        return StepOutput(q, qd, qdd, self.follower.rate, target, self._action(), a)

    def _progress(self, t: float) -> None:
        """Progress: a new segment, or the robot nearer the segment's goal (joint space,
        largest joint) than ever before in it by ``progress_step``."""
        if self.done:
            return
        q = self.follower.state()[0]
        left = float(np.abs(self.paths[self.segment][-1] - q).max())
        if left < self._best_left - self.xs.progress_step:
            self._best_left, self._progress_t = left, t

    # ----- the guard ---------------------------------------------------------------------------

    def guard(self, inp: StepInput, a, follower=None, look=None) -> Guard:
        """S_p compared correctly (see the module): the fastest of ``rates`` whose stop keeps
        the path ahead outside S_p, whether the current rate may go on, and whether the
        path ahead approaches the person. ``follower`` and its ``look``: another motion
        than the current one, starting where the robot is (a replanned path)."""
        f, look, xs = follower or self.follower, look or self.look, self.xs
        sep = self.safety.settings.separation
        if inp.stale:
            return Guard(0.0, False, True, -math.inf)
        r_now, rd = f.rate, max(f.rate_dot, 0.0)

        def window(v, acc):  # (path time a stop begun after T_r covers, its stop time)
            ts = f.stop_time_at(v, acc)
            return (v + acc * acc / (2 * f.j_s)) * (sep.reaction_time + ts), ts

        def up(r):  # the largest acceleration on the jerk-limited way up to r (+10 %)
            return min(f.a_s, max(rd, 1.1 * math.sqrt((r - r_now) * f.j_s)))

        # the current state; a faster rate with the acceleration of the way up to it (so
        # that the way up never fails where it passed); a slower one as the current state
        wins = [window(r, up(r)) if r > r_now else window(r_now, rd) for r in xs.rates]
        wins.append(window(r_now, rd))
        spans = [w[0] for w in wins]
        need = [standing_distance(sep, w[1], a.human_speed) for w in wins]
        t, n = look.t, len(look.t)
        i0 = int(np.clip(np.searchsorted(t, f.s, "right") - 1, 0, n - 1))
        ends = np.clip(np.searchsorted(t, f.s + np.array(spans), "left"), i0 + 1, n - 1)
        i1 = int(ends.max()) if n > 1 else 0
        # balls that stay farther than any bound over the window cannot change the verdict
        bound = max(max(need), a.distance) + 0.01
        travel = look.travel[i1] - look.travel[i0]
        if a.distance - float(travel.max()) - float(look.step[i0 : i1 + 1].max()) > bound + 0.01:
            return Guard(xs.rates[0], True, False, math.inf)  # far: nothing to compute
        masks = self.masks(self.segment) or (None, None)
        prims = inp.prims
        d0 = ball_distances(
            look.centres[i0 : i0 + 1], look.radii, prims.capsules[0], prims.boxes[0], *masks
        )[0]
        keep = d0 - travel < bound
        if not keep.any() or i1 <= i0:
            return Guard(xs.rates[0], True, False, math.inf)
        d = ball_distances(
            look.centres[i0 : i1 + 1][:, keep],
            look.radii[keep],
            prims.capsules[0],
            prims.boxes[0],
            *masks,
        ).min(axis=1)
        # between samples i and i+1 a ball is within half the step of one of them (the
        # distance is 1-Lipschitz; 0.5 mm for the arc against its chord over 10 ms)
        lb = np.minimum(d[:-1], d[1:]) - 0.5 * look.step[i0:i1] - 5e-4
        lb = np.minimum.accumulate(lb)
        closest = [float(lb[e - i0 - 1]) for e in ends]
        approaches = float(d[1:].min()) < float(d[0]) - xs.approach_tolerance
        still = a.human_speed <= self.safety.settings.still_speed
        if not approaches and still and a.distance > 0.0:  # moving away: allowed inside S_p
            return Guard(xs.rates[0], True, False, closest[0] - need[0])
        ok = [c > s for c, s in zip(closest, need, strict=True)]
        if self._pfl_applies(a, still):  # power and force limiting (see the module)
            fastest = [float(look.speed[i0:e].max()) for e in ends]
            speeds = [*xs.rates, r_now]
            pfl_need = [
                a.human_speed * (sep.reaction_time + w[1]) + sep.robot_uncertainty for w in wins
            ]
            pfl_ok = [
                c > s and r * v + a.human_speed <= a.v_max
                for c, s, r, v in zip(closest, pfl_need, speeds, fastest, strict=True)
            ]
            allowed = [o or p for o, p in zip(ok, pfl_ok, strict=True)]
        else:
            allowed = ok
        k = next((k for k, o in enumerate(allowed[:-1]) if o), None)
        rate = xs.rates[k] if k is not None else 0.0
        keep_on = r_now == 0.0 or allowed[-1]
        pfl = (k is not None and not ok[k]) or (r_now > 0.0 and not ok[-1] and keep_on)
        return Guard(rate, keep_on, True, closest[0] - need[0], pfl, r_now == 0.0 or ok[-1])

    def _pfl_applies(self, a, still: bool) -> bool:
        """Power and force limiting may stand in for the S_p stop here: the full loop, the
        segment as ``SafetySettings.pfl`` says, the person keeping still, no contact now, and
        the nearest region one the ISO body model names (a finite v_max; else no PFL)."""
        mode = self.safety.settings.pfl
        if self.kind != "full" or mode == "off" or not still or not a.distance > 0.0:
            return False
        if not math.isfinite(a.v_max):
            return False
        if mode == "interactive":
            return self.segment < len(self.interactive) and self.interactive[self.segment]
        return True

    # ----- policies ----------------------------------------------------------------------------

    def _open_loop(self, inp, a, q, g) -> float:
        return 1.0

    def _clear_for(self, t: float) -> float:
        return -1.0 if self._clear_since is None else t - self._clear_since + 1e-9

    def _aborting(self, t: float) -> bool:
        if self.mode != "abort" and t - self._progress_t >= self.xs.abort_after:
            self._set_mode("abort", t)
            self.aborted = True
        return self.mode == "abort"

    def _separation(self, inp, a, q, g) -> float:
        s, t = self.safety.settings, inp.t
        if self._aborting(t):
            return 0.0
        if self.mode == "follow":
            if g.rate == 0.0 or not g.keep:
                self._set_mode("stop", t)
                return 0.0
            return g.rate
        if self._clear_for(t) >= s.clear_time:
            self._set_mode("follow", t)
            return g.rate
        return 0.0

    def _full(self, inp, a, q, g) -> float:
        s, t = self.safety.settings, inp.t
        self._poll(inp, a, q, t)
        if self._aborting(t):
            return 0.0
        danger_stop = a.danger >= s.danger_high and g.approaches
        if self.mode == "follow":
            if g.rate == 0.0 or not g.keep or danger_stop:
                self._set_mode("stop", t)
                return 0.0
            return self._speed(inp, a, g)
        # stop: resume once clear, else (at rest, blocked) replan, deviate, hold; held after
        # a deviation, the replan from there is waited for before going back
        holding = self.motion == "return" and self.replanner.pending is not None
        if self._clear_for(t) >= s.clear_time and not danger_stop and not holding:
            self._set_mode("follow", t)
            return self._speed(inp, a, g)
        at_rest = self.follower.rate == 0.0 and self.follower.rate_dot == 0.0
        if at_rest and t - self._since >= s.deviate_after:
            self._blocked(inp, a, q, t)
        return 0.0

    def _speed(self, inp, a, g) -> float:
        k = min(g.rate, speed_from_approval(inp.approval))
        return k if self.motion != "path" else min(k, a.danger_speed)

    def _finished(self, t: float, inp=None) -> None:
        """The follower reached its end at rest."""
        if self.motion == "path":
            self._next_segment()
        elif self.motion == "deviate":  # hold there and replan; else the way back is next
            q_dev = self.follower.state()[0]
            self._start(np.vstack([q_dev, self._back.state()[0]]), "return")
            self._set_mode("stop", t)
            if self.replanner is not None and inp is not None:
                self.replanner.request(t, q_dev, (self.segment, inp))
        else:  # back where the deviation began: on along the path
            self.follower, self.motion = self._back, "path"
            self.look = Lookahead(self.follower, self.safety)

    def _next_segment(self) -> None:
        self.segment += 1
        self._segment_deviations = 0
        if self.segment < len(self.paths):
            q_now = self.follower.state()[0]
            path = self.paths[self.segment]
            if np.abs(path[0] - q_now).max() > 1e-9:  # after a replan: join where the robot is
                path = np.vstack([q_now, path])
            self._start(path, "path")
            self._best_left = math.inf

    # ----- blocked: replan, deviate, hold ------------------------------------------------------

    def _blocked(self, inp, a, q, t) -> None:
        r = self.replanner
        if r is None or r.pending is not None:
            return
        failed_here = self._failed is not None and np.abs(self._failed[1] - q).max() < 1e-9
        if failed_here and t - self._failed[0] < self.xs.replan_retry:
            return
        if failed_here and self._segment_deviations < self.xs.max_deviations:
            best = self._deviation(inp, a, q)
            if best is not None:
                if self.motion == "path":
                    self._back = self.follower
                self.deviations += 1
                self._segment_deviations += 1
                self._start(np.vstack([q, best]), "deviate")
                self._set_mode("follow", t)
                return
        r.request(t, q, (self.segment, inp))

    def _poll(self, inp, a, q, t) -> None:
        r = self.replanner
        if r is None or r.pending is None:
            return
        start = r.pending.start
        got = r.poll(t)
        if got is None:
            return
        resting = self.mode == "stop" and self.follower.rate == 0.0
        if got is False or not resting or np.abs(start - q).max() > 1e-9:
            self._failed = (t, start.copy()) if got is False else self._failed
            return
        if len(got) < 2 or np.abs(got[0] - q).max() > 1e-6:
            self._failed = (t, start.copy())
            return
        f = PathFollower.along(got, self.robot, period=self.dt)
        look = Lookahead(f, self.safety)
        if self.guard(inp, a, f, look).rate == 0.0:  # blocked from its start: no way out
            self._failed = (t, start.copy())
            return
        rest = self.paths[self.segment + 1 :]
        self.paths = self.paths[: self.segment] + [got] + rest
        self.follower, self.look, self.motion = f, look, "path"
        self.replanned.append(self.follower)
        self.switches += 1
        self._back = None

    def _deviation(self, inp, a, q):
        """A nearby configuration farther from the person and of no higher danger, clear of
        obstacles, the distance not falling on the way there."""
        lo, hi = (np.asarray(self.robot.limits[k]) for k in ("lower", "upper"))
        masks = self.masks(self.segment)
        best, best_d = None, a.distance + 0.02
        danger0 = self.safety.danger(q, inp.prims.com[0])
        for j in range(self.robot.gross_joints):
            for step in DEVIATION_STEPS:
                c = q.copy()
                c[j] += step
                if c[j] < lo[j] or c[j] > hi[j]:
                    continue
                prev, ok = a.distance, True
                for x in (0.25, 0.5, 0.75, 1.0):
                    m = q + x * (c - q)
                    d = self._distance(m, inp.prims, masks)
                    if d < prev - self.xs.approach_tolerance or self.safety.clearance(m) < 0.02:
                        ok = False
                        break
                    prev = d
                if ok and d > best_d and self.safety.danger(c, inp.prims.com[0]) <= danger0 + 0.02:
                    best, best_d = c, d
        return best

    def _distance(self, q, prims, masks) -> float:
        from .separation import person_distance

        masks = masks or (None, None)
        return person_distance(self.safety.balls(q), prims.capsules[0], prims.boxes[0], *masks)[0]
