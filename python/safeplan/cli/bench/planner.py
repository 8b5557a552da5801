"""``safeplan bench planner``: planning time and expansions of the safe planner on PUMA560
segments, beside OMPL's RRT* on the same problem with the same danger cost (the motion cost
is the danger integrated along each motion; validity is collision-freedom), given the same
time, and the resulting paths' maximum and mean danger for both. The safe planner is shown as
it plans by default, with the paper preset (the search and its IK alone, no anytime
improvement), and by default with a time budget (``--max-time``, 3 ms:
``PlannerSettings.max_time``, under which the anytime planner returns the best plan it has
by then, ``planning/safe.rs``).

Times are the engine's wall time of the whole plan call (``PlanResult.nanoseconds``: reach
bound, IK, searches, portfolio, dense measures), median and 90th percentile over ``--runs``;
the status column counts the runs' statuses (under a budget they depend on the machine's
speed), and the danger columns are medians over the solved runs' paths. RRT* runs once,
given our default planner's median time times each ``--ompl-factors`` (at least
``OMPL_MIN_TIME``); beside the budgeted row it runs ``--runs`` times, given that row's median
time times the factor, with no floor: the same time.

OMPL's Python bindings (the ``ompl`` package) do not expose T-RRT, and a Python override of
``StateCostIntegralObjective.stateCost`` is never called, so the objective subclasses
``OptimizationObjective`` and overrides ``motionCost``.
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

import safeplan as sp
from safeplan import _core
from safeplan.benchmark import ompl_peer
from safeplan.cli.arguments import count, positive
from safeplan.cli.bench import machine

START = np.array([0.0, 0.2, -0.4, 0.0, 0.0, 0.0])
REVERSED = np.array([0.0, 2.9, -2.7, 0.0, 0.0, 0.0])
#: Interpolation step when measuring a path's danger [rad] (a quarter of the grid).
MEASURE_STEP = 0.025
#: The hand-over target: not an obstacle in these interactive segments.
TARGET = "right_hand"
#: Least time RRT* gets beside the unbudgeted rows [s] (ours).
OMPL_MIN_TIME = 0.02
#: The budgeted row's default ``max_time`` [s]: the hand-over's target (issue 13).
MAX_TIME = 0.003


def _scene():
    robot = sp.robots.puma560()
    person = sp.Human.seated(position=[1.1, 0.0, -0.66], facing=[-1, 0, 0])
    table = sp.Box(center=[0.45, -0.55, -0.25], size=[0.4, 0.3, 0.4])
    return sp.Scene(robot, humans=[person], obstacles=[table])


def _dense(path: np.ndarray) -> np.ndarray:
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(np.ceil(np.abs(b - a).max() / MEASURE_STEP)))
        out.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    return np.asarray(out)


def _danger(planner, scene, path, goal) -> tuple[float, float, bool]:
    m = planner.evaluate(scene, _dense(path), goal, interactive=True, target=TARGET)
    return float(m["danger"].max()), float(m["danger"].mean()), bool(m["collision"].any())


def _ompl(scene, planner, start, goal_q, goal, seconds):
    """RRT* over the 3 gross joints with the danger integral as motion cost."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_WARN)

    robot = scene.robot
    lim = robot.limits
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i in range(3):
        bounds.setLow(i, lim["lower"][i])
        bounds.setHigh(i, lim["upper"][i])
    space.setBounds(bounds)
    space.setLongestValidSegmentFraction(MEASURE_STEP / (2 * np.pi))
    si = ob.SpaceInformation(space)
    full = start.copy()

    def q_of(state):
        q = full.copy()
        q[:3] = [state[0], state[1], state[2]]
        return q

    def valid(state):
        return not bool(scene.distance(q_of(state), TARGET).collision)

    def danger_of(qs):
        return planner.evaluate(scene, np.atleast_2d(qs), goal)["danger"]

    class DangerObjective(ob.OptimizationObjective):
        def __init__(self, si):
            super().__init__(si)

        def stateCost(self, s):
            return ob.Cost(float(danger_of(q_of(s))[0]))

        def motionCost(self, s1, s2):
            a, b = q_of(s1), q_of(s2)
            length = float(np.abs(b - a).max())
            mid = danger_of(0.5 * (a + b))[0]
            return ob.Cost(length * (1e-3 + float(mid)))

    si.setStateValidityChecker(valid)
    si.setup()
    objective = DangerObjective(si)
    return ompl_peer.solve(space, si, start[:3], goal_q[:3], og.RRTstar, seconds, q_of, objective)


def _goal_configuration(planner, scene, start, goal):
    sols = _core.ik_solutions(scene.robot, [float(v) for v in goal], list(map(float, start)), 3)
    free = [q for q in sols if not bool(scene.distance(q, TARGET).collision)]
    if not free:
        return None
    dangers = [planner.evaluate(scene, q, goal)["danger"][0] for q in free]
    return np.asarray(free[int(np.argmin(dangers))])


def _statuses(statuses: list[str]) -> str:
    """The runs' statuses counted, most frequent first: "solved 15/15", "solved 12/15,
    budget_exhausted 3"."""
    counts = Counter(statuses).most_common()
    first, n = counts[0]
    return ", ".join([f"{first} {n}/{len(statuses)}"] + [f"{k} {m}" for k, m in counts[1:]])


def _dangers(planner, scene, paths, goal) -> list[tuple[float, float, bool]]:
    """Max and mean danger and collision of each of ``paths`` (equal paths measured once)."""
    seen: dict[bytes, tuple[float, float, bool]] = {}
    out = []
    for path in paths:
        key = np.asarray(path, dtype=float).tobytes()
        if key not in seen:
            seen[key] = _danger(planner, scene, path, goal)
        out.append(seen[key])
    return out


def _ompl_row(name, scene, planner, start, goal_q, goal, budget, repeats=1) -> None:
    label = f"OMPL RRT* ({budget * 1e3:.1f} ms)"
    try:
        runs = [(None, 0.0)]
        if goal_q is not None:
            runs = [_ompl(scene, planner, start, goal_q, goal, budget) for _ in range(repeats)]
    except ImportError:
        print(f"{name:<36} {'OMPL (not installed)':<24}")
        return
    times = [elapsed * 1e3 for _, elapsed in runs]
    med, p90 = float(np.median(times)), float(np.percentile(times, 90))
    paths = [qs for qs, _ in runs if qs is not None]
    if not paths:
        print(f"{name:<36} {label:<24} {_statuses(['no_solution'] * len(runs)):<30} {med:>9.1f}")
        return
    measured = _dangers(planner, scene, paths, goal)
    hit = any(m[2] for m in measured)
    statuses = ["solved"] * len(paths) + ["no_solution"] * (len(runs) - len(paths))
    status = _statuses(statuses) + (" (collides)" if hit else "")
    dmax = float(np.median([m[0] for m in measured]))
    dmean = float(np.median([m[1] for m in measured]))
    print(
        f"{name:<36} {label:<24} {status:<30} {med:>9.1f} {p90:>8.1f} "
        f"{'':>10} {dmax:>8.4f} {dmean:>8.4f}"
    )


def _our_row(name, label, planner, scene, start, goal, runs) -> float:
    """Plans `runs` times, prints the row, returns the median time [ms]."""
    results = [
        planner.plan(scene, start, goal, interactive=True, target=TARGET) for _ in range(runs)
    ]
    times = [r.nanoseconds * 1e-6 for r in results]
    med, p90 = float(np.median(times)), float(np.percentile(times, 90))
    solved = [r for r in results if r.solved] or results
    measured = _dangers(planner, scene, [r.path for r in solved], goal)
    dmax = float(np.median([m[0] for m in measured]))
    dmean = float(np.median([m[1] for m in measured]))
    expansions = int(np.median([r.expansions for r in results]))
    print(
        f"{name:<36} {label:<24} {_statuses([str(r.status) for r in results]):<30} "
        f"{med:>9.1f} {p90:>8.1f} {expansions:>10} {dmax:>8.4f} {dmean:>8.4f}"
    )
    return med


_factor = positive("an OMPL time factor")


def _factors(text: str) -> list[float]:
    """--ompl-factors: comma-separated multiples, each finite and > 0."""
    return [_factor(f) for f in text.split(",")]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan bench planner")
    parser.add_argument(
        "--runs", type=count("the run count"), default=7, help="repetitions of each safeplan plan"
    )
    parser.add_argument(
        "--ompl-factors",
        type=_factors,
        default="1,40",
        help="OMPL's time as multiples of our median planning time, comma-separated",
    )
    parser.add_argument(
        "--max-time",
        type=positive("the budgeted row's max_time"),
        default=MAX_TIME,
        help="time budget [s] of the default planner's budgeted row (PlannerSettings.max_time)",
    )
    args = parser.parse_args(argv)
    scene = _scene()
    hand = scene.humans[0].hand_position("right")
    problems = [
        ("hand-over from START", START, hand),
        ("hand-over, reversed start (Fig. 10)", REVERSED, hand),
    ]
    planner = sp.SafePlanner()
    # The paper preset is the search alone (with the backwards search and its IK), no
    # anytime improvement: what the planner spends before the improvement starts.
    budgeted = sp.SafePlanner(settings=planner.settings.replace(max_time=args.max_time))
    ours = [
        ("safeplan (safe)", planner),
        ("safeplan (paper preset)", sp.SafePlanner.paper()),
        (f"safeplan (safe, {args.max_time * 1e3:g} ms)", budgeted),
    ]
    print(f"PUMA560 segments, one thread. Machine: {machine()}")
    head = (
        "problem",
        "planner",
        "status",
        "median ms",
        "p90 ms",
        "expansions",
        "max DC",
        "mean DC",
    )
    print("{:<36} {:<24} {:<30} {:>9} {:>8} {:>10} {:>8} {:>8}".format(*head))
    for name, start, goal in problems:
        meds = [_our_row(name, label, p, scene, start, goal, args.runs) for label, p in ours]
        goal_q = _goal_configuration(planner, scene, start, goal)
        for factor in args.ompl_factors:
            budget = max(meds[0] * 1e-3 * factor, OMPL_MIN_TIME)
            _ompl_row(name, scene, planner, start, goal_q, goal, budget)
        for factor in args.ompl_factors:
            budget = meds[2] * 1e-3 * factor
            _ompl_row(name, scene, planner, start, goal_q, goal, budget, args.runs)
    return 0
