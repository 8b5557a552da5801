"""Replanning in the background (Fig. 1's recovery evaluator): a segment planned again from
the robot's current, resting configuration to the segment's end configuration, with the
person where the tracker sees them now, within a bounded planner budget.

:func:`plan_function` plans around the person *grown* by the part of S_p that does not depend
on the robot (``separation.standing_distance`` at rest: S_h + C + Z_d + Z_r, plus
``GROW_STEPS``), so that a replanned path keeps S_p from the person as they stand, which the
executive's guard then checks again step by step. The goal stays valid only where it is
outside that grown person: a goal inside it (a plan whose end is inside S_p of the person)
has no replan (None), nor has a start inside it (the robot stopped within S_p: the
executive then deviates away first), nor a path whose balls come closer than the standing
distance: a path through S_p would only stop again.

The control loop never waits: :meth:`Replanner.poll` answers at once. In simulation the
planner's answer is taken to arrive ``latency`` seconds (simulated) after the request
(``lockstep=True``: the simulator then waits for the thread if it is late, which pauses the
simulated world, not the executive: episodes stay deterministic per seed). With
``lockstep=False`` (a real driver) the answer is taken as soon as the thread has it.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

__all__ = ["Replanner", "ReplanRequest", "grown", "plan_function"]

#: The planner's budget for a replan (ours): expansions (deterministic; 20 000 left most
#: replans of the shipped scenes unsolved, 100 000 solves them in 0.4-0.9 s on 2 loaded
#: cores) and seconds (a backstop).
MAX_EXPANSIONS = 100_000
MAX_TIME = 2.0
#: The seconds backstop in lockstep simulation (``run_episode``), where the simulated world
#: waits for the thread: there the expansions alone bound a replan, so that an episode does
#: not depend on the machine's load (with 2 s, loaded cores left replans unsolved that a
#: quiet machine solved: the same seed completed or aborted by the load). Ours.
LOCKSTEP_MAX_TIME = 60.0
#: In simulation, a replan's answer is taken this long after the request [s] (ours).
LATENCY = 1.0
#: Added to the standing part of S_p when growing the person for a replan, tried in turn
#: until the path's link balls keep S_p [m] (ours).
GROW_STEPS = (0.01, 0.0, 0.03)
#: A replanned path's balls keep the standing distance by this much more [m] (ours: room
#: for the guard's bound between samples and for the person's small motions).
KEEP_MARGIN = 0.005


def grown(human, margin: float):
    """``human`` with every region grown by ``margin`` [m]: capsule and sphere radii, box
    sides (a box grown by the margin per side holds the ball-swept box)."""
    import copy

    from ..shapes import Box, Capsule, Sphere

    def grow(p):
        if isinstance(p, Capsule):
            return Capsule(p.a, p.b, p.radius + margin)
        if isinstance(p, Sphere):
            return Sphere(p.center, p.radius + margin)
        if isinstance(p, Box):
            return Box(p.center, p.size + 2 * margin, p.rotation)
        raise TypeError(f"no growth for {type(p).__name__}")

    g = copy.copy(human)
    g.regions = {name: [grow(p) for p in prims] for name, prims in human.regions.items()}
    return g


def plan_function(
    plan,
    stream,
    separation=None,
    rate: float | None = None,
    level: int = 2,
    max_time: float = MAX_TIME,
):
    """``plan_fn(start, (segment, StepInput))`` for a :class:`Replanner`: the segment from
    ``start`` to its goal configuration, the person at the input's time grown by the
    standing part of S_p for a stop from the executive's slowest speed factor ``rate``
    (``ExecutiveSettings.rates[-1]``), so that the path can be followed at that speed at
    least while the person keeps where they are (see the module). A path is
    returned only where its link balls (sphere-tree ``level``, the safety module's) keep
    that standing distance from the person at every control-period sample, checked here:
    the planner measures the exact surfaces, the balls enclose them, so the growth is
    raised by ``GROW_STEPS`` until the balls keep it too. ``max_time``: the planner's seconds
    backstop (``LOCKSTEP_MAX_TIME`` in simulation)."""
    from ..planner import SafePlanner
    from .executive import ExecutiveSettings
    from .follower import PathFollower
    from .separation import SeparationSettings, sample_distances, standing_distance

    sep = separation or SeparationSettings()
    rate = ExecutiveSettings().rates[-1] if rate is None else rate
    f = PathFollower.along(plan.paths[0], plan.scene_file.scene.robot)
    need = standing_distance(sep, f.stop_time_at(rate, 0.0), 0.0)  # moving at ``rate``
    sf = plan.scene_file
    settings = sf.settings.replace(max_expansions=MAX_EXPANSIONS, max_time=max_time)
    planner = SafePlanner(None, sf.stages, settings, sf.cost)
    scene = sf.scene
    core = scene.with_humans([]).core
    level = min(level, core.max_level)
    name = scene.humans[0].name if scene.humans else "person"

    def keeps(path, prims, ex) -> bool:
        q = PathFollower.along(path, scene.robot).trajectory.sample().q
        balls = np.array([core.link_spheres(x, level)[0] for x in q])
        cm = np.array([r not in ex for r in prims.capsule_regions])
        bm = np.array([r not in ex for r in prims.box_regions])
        d = sample_distances(
            balls[..., :3], balls[0, :, 3], prims.capsules[0], prims.boxes[0], cm, bm
        )
        return bool(d.min() > need + KEEP_MARGIN)

    def plan_fn(start, context):
        segment, inp = context
        person = stream.human_at(inp.t, name=name)
        goal = plan.paths[segment][-1]
        ex = plan.excluded[segment]
        kw = {"interactive": bool(ex), "target": ex[0] if ex else None}
        for extra in GROW_STEPS:
            big = scene.with_humans([grown(person, need + extra)])
            if big.distance(start).collision or big.distance(goal).collision:
                continue  # start or goal inside this growth
            r = planner.plan(big, start, {"configuration": goal}, **kw)
            if not r.solved:
                continue
            if inp.prims is None or keeps(r.path, inp.prims, ex):
                return r.path
        # last: the person as is (the guard checks the path from its start before a switch)
        r = planner.plan(scene.with_humans([person]), start, {"configuration": goal}, **kw)
        return r.path if r.solved else None

    return plan_fn


@dataclass
class ReplanRequest:
    t: float
    start: np.ndarray
    future: Future


class Replanner:
    """Runs ``plan_fn(start) -> path or None`` in one background thread."""

    def __init__(self, plan_fn, latency: float = LATENCY, lockstep: bool = True):
        self.plan_fn, self.latency, self.lockstep = plan_fn, float(latency), lockstep
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="safeplan-replan")
        self.pending: ReplanRequest | None = None
        self.requests = 0

    def request(self, t: float, start, context=None) -> None:
        if self.pending is not None:
            return
        start = np.array(start, dtype=float)
        self.requests += 1
        self.pending = ReplanRequest(t, start, self._pool.submit(self.plan_fn, start, context))

    def poll(self, t: float):
        """The new path (N, dof) starting at the request's start, None while none is due, or
        False when the planner found none. Never waits unless ``lockstep`` and due."""
        p = self.pending
        if p is None:
            return None
        if self.lockstep:
            if t < p.t + self.latency:
                return None
        elif not p.future.done():
            return None
        self.pending = None
        try:
            path = p.future.result()
        except Exception:  # a planner error is a failed replan, never a crash of the loop
            return False
        return False if path is None else np.asarray(path, float)

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
