"""Tasks of several segments (Secs. 1.2 and 2): e.g. home -> pick (non-interactive) ->
hand-over at the person's hand (interactive) -> home.

Segments end where the robot must stop to grip or release. Only the first segment must be
planned before the robot can start; the later ones are planned in a background thread while
the caller executes (or looks at) the earlier ones, as the paper's system overview describes.
The engine releases the GIL while it plans, so the caller's thread runs meanwhile.
"""

from __future__ import annotations

import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from .planner import PotentialFieldPlanner, RRTConnectPlanner, SafePlanner
from .result import PlanResult, Status

__all__ = ["Segment", "TaskPlan", "plan_task", "with_departures"]


@dataclass(frozen=True)
class Segment:
    """One segment of a task.

    goal: a tool position (3,) [m], a named point of a person (e.g. "right_hand", resolved by
    the scene), or ``{"configuration": q}``. interactive: the person's target region is not an
    obstacle (Sec. 2.1.3). target: that region (default: the goal's point name). action: what
    the robot does at the end: "grip", "release" or "none". orientation: a 3x3 tool rotation
    (base_from_tool) that the joints outside the search hold (``SafePlanner.plan``).
    departure: set by :func:`with_departures` on a non-interactive segment that leaves an
    interactive goal: its ``target`` is then the region it starts touching.
    """

    goal: object
    interactive: bool = False
    target: object = None
    action: str = "none"
    name: str = ""
    orientation: object = None
    departure: bool = False


@dataclass
class TaskPlan:
    """The segments of a task as they become ready.

    ``segment(i)`` blocks until segment i is planned; ``ready_at[i]`` is when it was (seconds
    after the task started), ``finished_at`` when the last one was.
    """

    segments: list[Segment]
    futures: list[Future]
    started: float
    ready_at: list[float | None] = field(default_factory=list)

    def segment(self, i: int) -> PlanResult:
        return self.futures[i].result()

    def __iter__(self):
        for i in range(len(self.futures)):
            yield self.segment(i)

    def results(self) -> list[PlanResult]:
        return list(self)

    @property
    def solved(self) -> bool:
        return all(r.solved for r in self.results())

    def joined_path(self) -> np.ndarray:
        """The task path: each segment's path, the shared end points once."""
        parts = [r.path for r in self.results()]
        return np.vstack([parts[0], *(p[1:] for p in parts[1:])])


def plan_task(planner, scene, start, segments: list[Segment], max_workers: int = 1) -> TaskPlan:
    """Plans ``segments`` from ``start``, each from where the previous one ended, in a
    background thread; returns at once with a ``TaskPlan`` whose segments arrive in order.
    A segment that is not solved ends the chain: the later ones report ``not_planned``."""
    started = time.perf_counter()
    plan = TaskPlan(segments=list(segments), futures=[], started=started)
    plan.ready_at = [None] * len(segments)
    executor = ThreadPoolExecutor(max_workers=max_workers, thread_name_prefix="safeplan-task")
    previous: Future | None = None

    def job(i: int, seg: Segment, before: Future | None) -> PlanResult:
        q0 = np.asarray(start, float) if before is None else before.result().path[-1]
        if before is not None and not before.result().solved:
            result = _not_planned(q0, seg)
        else:
            goal, target = _resolve(scene, seg)
            result = planner.plan(
                scene,
                q0,
                goal,
                interactive=seg.interactive,
                target=target,
                orientation=seg.orientation,
            )
        plan.ready_at[i] = time.perf_counter() - started
        return result

    segments = with_departures(list(segments))
    for i, seg in enumerate(segments):
        previous = executor.submit(job, i, seg, previous)
        plan.futures.append(previous)
    executor.shutdown(wait=False)
    return plan


def with_departures(segments: list[Segment]) -> list[Segment]:
    """The segments as they are planned. A non-interactive segment that leaves an
    interactive goal starts touching the person's target region, so that region is kept out
    of its obstacle set too (the retract after a hand-over): it is planned as interactive,
    with ``departure=True`` and the previous segment's target. ``safeplan check`` prints this
    exclusion."""
    out = []
    for i, seg in enumerate(segments):
        before = segments[i - 1] if i else None
        if before is not None and before.interactive and not seg.interactive:
            target = before.target or (before.goal if isinstance(before.goal, str) else None)
            seg = replace(seg, interactive=True, target=target, departure=True)
        out.append(seg)
    return out


def _resolve(scene, seg: Segment):
    """The goal as a position or configuration, and the region left out when interactive."""
    if isinstance(seg.goal, str):
        person = scene.humans[0]
        return person.point(seg.goal), seg.target or person.target_region(seg.goal)
    return seg.goal, seg.target


def _not_planned(q0: np.ndarray, seg: Segment) -> PlanResult:
    empty = np.zeros(1)
    metrics = {
        k: empty.copy() for k in ("cost", "goal", "obstacle", "danger", "posture", "inertia")
    }
    metrics.update(
        {
            k: empty.copy()
            for k in ("com_distance", "obstacle_distance", "goal_distance", "level", "collision")
        }
    )
    metrics["tool"] = np.zeros((1, 3))
    return PlanResult(
        status=Status.NOT_PLANNED,
        path=q0[None, :],
        metrics=metrics,
        stage2_index=None,
        expansions=0,
        evaluations=0,
        nanoseconds=0,
        planner="none",
    )


def planner_for(sf, kind: str = "safe"):
    """The planner a loaded scene file describes: ``kind`` "safe" (the [planner] and [cost]
    tables), "rrt_connect" (the [sampling] table, with [planner] and [cost]) or
    "potential_field" (the [potential_field] table, with [planner]'s goal
    tolerance and [cost]'s influence distance). Every value not in the file is the
    engine's default."""
    if kind == "rrt_connect":
        return RRTConnectPlanner(sf.settings, sf.cost, sampling=sf.sampling)
    if kind == "potential_field":
        # The experiments' descent is not shortcut, unless the file asks for smoothing.
        smooth = "smoothing" in sf.model.planner.model_fields_set and sf.settings.smoothing
        return PotentialFieldPlanner(
            sf.settings, sf.cost, potential_field=sf.potential_field, smooth=smooth
        )
    return SafePlanner(None, sf.stages, sf.settings, sf.cost)


def segments_for(sf) -> list[Segment]:
    """A loaded scene file's task segments, numbered from 0 as the file's
    ``task.segments[k]`` (``segment0``, ``segment1``, ...)."""
    out = []
    for k, g in enumerate(sf.goals):
        goal = g["position"] if "position" in g else {"configuration": list(g["configuration"])}
        target = [(sf.scene.humans[i].name, region) for i, region in g["excluded"]] or None
        out.append(
            Segment(
                goal=goal,
                interactive=g["interactive"],
                target=target,
                action=g["action"],
                name=f"segment{k}",
                orientation=g.get("orientation"),
            )
        )
    return out
