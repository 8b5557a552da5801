"""The paper's claims on the example scenes (Sec. 5 and the experiment tasks of Sec. 6).

The engine-level PUMA560 claims (Fig. 9, two stages vs one, Fig. 10 backwards search) are in
crates/safeplan/tests/paper_claims.rs; these run the same planners from the scene files.
"""

from __future__ import annotations

import numpy as np
import pytest

import safeplan as sp


def _plan_task(planner, sf):
    q, dangers, statuses = sf.start, [], []
    for g in sf.goals:
        goal = g["position"] if "position" in g else {"configuration": list(g["configuration"])}
        target = [(sf.scene.humans[0].name, region) for _, region in g["excluded"]] or None
        r = planner.plan(sf.scene, q, goal, interactive=bool(target), target=target)
        dangers.append(r.metrics["danger"])
        statuses.append(r.status)
        q = r.path[-1]
    return np.concatenate(dangers), statuses


def test_product_criterion_arrives_at_the_person_with_lower_inertia_than_the_sum():
    # Sec. 5, Fig. 7: "near the point of interaction, the sum based criterion results in a
    # higher inertia". Table 1 weights; the sum threshold is ours (its scale is I_s/m + f_CM).
    # A claim about the paper's algorithm: its preset (the default planner's improvement then
    # lowers each criterion's own integral, which is not what Fig. 7 compares).
    sf = sp.load_scene("examples/scenes/planar_handover.toml")
    g = sf.goals[0]
    target = [(sf.scene.humans[0].name, region) for _, region in g["excluded"]]
    runs = {}
    for criterion, threshold in (("sum", 0.3), ("product", 0.05)):
        stages = sp.Stages.table1(threshold=threshold)
        planner = sp.SafePlanner.paper(criterion=criterion, stages=stages)
        runs[criterion] = planner.plan(
            sf.scene, sf.start, g["position"], interactive=True, target=target
        )
        assert runs[criterion].solved, (criterion, runs[criterion].status)
    assert runs["product"].metrics["inertia"][-1] < runs["sum"].metrics["inertia"][-1]
    assert runs["product"].metrics["inertia"].mean() < runs["sum"].metrics["inertia"].mean()


@pytest.mark.parametrize("name", ["crs_pp", "crs_rr"])
def test_safe_paths_have_lower_danger_than_potential_field_paths(name):
    # The paper's planners as published (PlannerSettings.paper: no self-collision).
    sf = sp.load_scene(f"examples/scenes/{name}.toml")
    paper = sp.PlannerSettings.paper()
    safe, safe_status = _plan_task(sp.SafePlanner(settings=paper), sf)
    pf, pf_status = _plan_task(sp.PotentialFieldPlanner(settings=paper), sf)
    assert all(s == "solved" for s in safe_status), safe_status
    assert safe.mean() < 0.9 * pf.mean(), (safe.mean(), pf.mean())
    if all(s == "solved" for s in pf_status):
        # Peaks within 1%: since obstacles are measured exactly (issue 13), the potential
        # field's crs_pp path passes 0.5% below the safe path's peak (0.03881 against 0.03902;
        # the safe peak is the one recorded before, tests/data/paper_preset.json).
        assert safe.max() <= 1.01 * pf.max(), (safe.max(), pf.max())
    else:
        # The potential field stalled in a local minimum short of the person, so its peak is
        # that of the shared home pose: the safe path must not exceed it by more than 1%.
        assert safe.max() <= 1.01 * pf.max()
