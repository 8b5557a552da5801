"""OMPL as the peer the benchmarks run beside our planners: one problem set up, solved within a
wall time and read back as configurations. The callers build the state space, the validity
check (our own distance query) and any objective; ``ompl`` is imported only when it is used."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np


def solve(
    space,
    si,
    start: Sequence[float],
    goal: Sequence[float],
    planner_type,
    seconds: float,
    q_of: Callable,
    objective=None,
) -> tuple[np.ndarray | None, float]:
    """(path, seconds taken): ``planner_type`` (e.g. ``og.RRTConnect``) on ``si`` from ``start``
    to ``goal`` (the space's coordinates), with ``objective`` if given; the path's states as
    configurations by ``q_of``, None when no exact solution came within ``seconds``."""
    from ompl import base as ob

    pdef = ob.ProblemDefinition(si)
    s0, s1 = space.allocState(), space.allocState()
    for i, (a, b) in enumerate(zip(start, goal, strict=True)):
        s0[i], s1[i] = float(a), float(b)
    pdef.setStartAndGoalStates(s0, s1)
    if objective is not None:
        pdef.setOptimizationObjective(objective)
    planner = planner_type(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    t0 = time.perf_counter()
    solved = planner.solve(seconds)
    elapsed = time.perf_counter() - t0
    if not solved or not pdef.hasExactSolution():
        return None, elapsed
    path = pdef.getSolutionPath()
    return np.array([q_of(path.getState(k)) for k in range(path.getStateCount())]), elapsed
