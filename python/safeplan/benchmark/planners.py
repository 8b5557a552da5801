"""The planners ``safeplan bench safety`` runs on each scene, by name.

Each is a function ``(bench, budget, max_time) -> Run``; ``budget`` is the time [s] OMPL's
RRT* is given: the safe planner's wall time on that scene times ``--rrt-factor`` (None when
the safe planner did not run); ``max_time`` replaces our planners' time budget
(``PlannerSettings.max_time``, 10 s by default). The benchmark sets it to ``UNBOUNDED_TIME``
unless told otherwise, so that our searches end on their expansion budget
(``max_expansions``) alone and give the same answer on any machine, under any load: a search
cut by a wall-clock budget returns whatever it had reached by then. Adding a planner is one
function and one line in ``PLANNERS``.

- ``safe``: ``SafePlanner()``, the product criterion with Table 2's stages, every other
  setting its default;
- ``paper``: ``SafePlanner.paper()``, the algorithm exactly as published, where the planner
  has that preset (else it is the default safe planner, and left out of the default list);
- ``no_danger``: ``BestFirstPlanner()`` (W_D = 0, Sec. 5);
- ``potential_field``: ``PotentialFieldPlanner()`` (Khatib, Sec. 6.1.1);
- ``rrtstar``: OMPL's RRT* over the searched (gross) joints, the others held at the start,
  minimising the danger integral (the motion cost: the danger at the motion's middle, eqs.
  5-8, times its joint-space length, plus 1e-3 per radian so that it never is zero), valid
  where the engine's distance query finds no collision (the target left out), given the safe
  planner's wall time on the scene (``RRT_FACTOR`` times it, at least ``RRT_MIN_TIME``), from
  the start to the goal configuration the generator found. Its result depends on time and on
  OMPL's random state: it is the one planner whose numbers differ from run to run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..planner import BestFirstPlanner, CostSettings, PotentialFieldPlanner, SafePlanner
from . import measure, ompl_peer

#: RRT*'s time, as a multiple of the safe planner's on the scene (ours: the same time).
RRT_FACTOR = 1.0
#: Least time RRT* is given [s] (ours), and what it gets when the safe planner did not run.
RRT_MIN_TIME = 0.05
RRT_DEFAULT_TIME = 1.0
#: Joint step at which OMPL checks a motion and integrates its cost [rad] (ours: a quarter of
#: the grid step, as ``bench planner``).
RRT_CHECK_STEP = 0.025
#: Cost per radian added to the danger integral, so that a motion's cost is never zero.
RRT_LENGTH_COST = 1e-3


#: A time budget no search reaches [s] (ours): the searches end on ``max_expansions``.
UNBOUNDED_TIME = 1e9


@dataclass
class Run:
    """What one planner returned on one scene."""

    status: str
    #: Planning wall time [s].
    seconds: float
    #: Waypoints (M, dof), or None when there is no path.
    path: np.ndarray | None
    #: The planner's own danger at the waypoints (M,), where it reports one.
    reported_danger: np.ndarray | None = None
    expansions: int | None = None

    @property
    def solved(self) -> bool:
        return self.status == "solved" and self.path is not None


def _from_result(res) -> Run:
    path = np.asarray(res.path, dtype=float) if len(res.path) else None
    danger = res.metrics.get("danger") if res.metrics else None
    return Run(
        status=str(res.status),
        seconds=res.nanoseconds * 1e-9,
        path=path,
        reported_danger=None if danger is None else np.asarray(danger, dtype=float),
        expansions=int(res.expansions),
    )


def _ours(make) -> Callable:
    def run(bench, budget, max_time) -> Run:
        planner = make()
        if max_time is not None:
            planner.settings = planner.settings.replace(max_time=max_time)
        res = planner.plan(
            bench.scene, bench.start, bench.goal, interactive=bench.interactive, target=bench.target
        )
        return _from_result(res)

    return run


def has_paper_preset() -> bool:
    """Whether the safe planner has the paper's algorithm as a preset (``SafePlanner.paper``)."""
    return callable(getattr(SafePlanner, "paper", None))


def _paper() -> SafePlanner:
    return SafePlanner.paper() if has_paper_preset() else SafePlanner()


def rrtstar(bench, budget: float | None, max_time=None) -> Run:
    """OMPL's RRT* with the danger-integral objective (see the module's documentation)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    seconds = RRT_DEFAULT_TIME if budget is None else max(budget, RRT_MIN_TIME)
    scene, robot = bench.scene, bench.scene.robot
    n = robot.gross_joints
    lo, hi = robot.limits["lower"], robot.limits["upper"]
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, lo[i])
        bounds.setHigh(i, hi[i])
    space.setBounds(bounds)
    extent = float(np.linalg.norm(np.subtract(hi[:n], lo[:n])))
    space.setLongestValidSegmentFraction(RRT_CHECK_STEP / extent)
    si = ob.SpaceInformation(space)
    full = np.asarray(bench.start, dtype=float)
    cost = CostSettings()
    i_max = measure.max_inertia(robot)
    human_com = scene.humans[0].com

    def q_of(state) -> np.ndarray:
        q = full.copy()
        q[:n] = [state[i] for i in range(n)]
        return q

    def danger(q: np.ndarray) -> float:
        qs = q[None, :]
        d = np.linalg.norm(robot.center_of_mass(qs).reshape(-1, 3) - human_com, axis=1)
        return float(measure.danger_product(measure.inertia(robot, qs), d, i_max, cost)[0])

    class DangerIntegral(ob.OptimizationObjective):
        def stateCost(self, s):
            return ob.Cost(danger(q_of(s)))

        def motionCost(self, s1, s2):
            a, b = q_of(s1), q_of(s2)
            length = float(np.linalg.norm(b - a))
            return ob.Cost(length * (RRT_LENGTH_COST + danger(0.5 * (a + b))))

    si.setStateValidityChecker(lambda s: not bool(scene.distance(q_of(s), bench.target).collision))
    si.setup()
    goal = bench.goal_configuration[:n]
    objective = DangerIntegral(si)
    path, elapsed = ompl_peer.solve(
        space, si, bench.start[:n], goal, og.RRTstar, seconds, q_of, objective
    )
    if path is None:
        return Run("no_path", elapsed, None)
    return Run("solved", elapsed, path)


#: Every planner the benchmark knows, by name, in the order the table prints them.
PLANNERS: dict[str, Callable] = {
    "safe": _ours(SafePlanner),
    "paper": _ours(_paper),
    "no_danger": _ours(BestFirstPlanner),
    "potential_field": _ours(PotentialFieldPlanner),
    "rrtstar": rrtstar,
}


def default_planners() -> tuple[str, ...]:
    """The planners run when ``--planners`` is not given: all, ``paper`` only where it is a
    preset of its own."""
    return tuple(p for p in PLANNERS if p != "paper" or has_paper_preset())
