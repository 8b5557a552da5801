"""The default safe planner under a time budget (``PlannerSettings.max_time``,
``planning/safe.rs``): the searches it ran are reported in order (``PlanResult.searches``),
and a budget spent before any solution ends ``budget_exhausted`` cleanly. No timing is
asserted: budgets here are beyond any search or spent at the first check."""

from __future__ import annotations

import numpy as np

import safeplan as sp
from safeplan.cli.bench import planner as bench

#: The order of the safe planner's searches (origin, two_stage), as its module doc gives it.
ORDER = [
    ("danger_blind", False),
    ("searched", True),
    ("paper_stages", True),
    ("goal_posture", False),
    ("goal_posture", True),
]


def _handover(planner):
    scene = bench._scene()
    hand = scene.humans[0].hand_position("right")
    return planner.plan(scene, bench.START, hand, interactive=True, target=bench.TARGET)


def _order(result):
    return [(s["origin"], s["two_stage"]) for s in result.searches]


def test_without_a_budget_the_searches_run_in_order_and_the_paper_preset_alone():
    quick = sp.PlannerSettings(improve_iterations=200)
    safe = _handover(sp.SafePlanner(settings=quick))
    assert safe.solved
    assert _order(safe) == ORDER
    assert all(s["status"] == "solved" for s in safe.searches)
    assert all(s["expansions"] > 0 and s["nanoseconds"] > 0 for s in safe.searches)
    assert _order(_handover(sp.SafePlanner.paper())) == [("searched", True)]
    assert _handover(sp.PotentialFieldPlanner()).searches is None


def test_a_budget_spent_at_the_first_check_ends_budget_exhausted_with_a_measured_path():
    spent = sp.SafePlanner(settings=sp.PlannerSettings(max_time=1e-9))
    r = _handover(spent)
    assert r.status == sp.Status.BUDGET_EXHAUSTED
    assert _order(r) == [("danger_blind", False)]
    assert r.searches[0]["status"] == "budget_exhausted"
    assert r.improvement is None and r.backwards is None
    np.testing.assert_array_equal(r.path[0], bench.START)
    assert r.along_path["samples"] > 0 and np.isfinite(r.along_path["max_danger"])
