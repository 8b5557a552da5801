"""The default safe planner (the paper's two-stage search with a relative stage-1 threshold,
then the portfolio of improved candidates of crates/safeplan/src/planning/portfolio.rs, whose
peak danger is never above the danger-blind plan's) on seeded random
scenes of the safety benchmark's generator, and the paper preset against results recorded
with the search alone (tests/data/paper_preset.json: recorded before the improvement existed,
re-recorded once when goals became tested at generation and configuration goals exact, which
changed expansion counts and the last edges, not the danger peaks of crs_pp and crs_rr; again
when the IK became closed form and when obstacles became exact: see tests/data/README.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import safeplan as sp
from safeplan.benchmark import measure, scenes

ROOT = Path(__file__).resolve().parents[1]

#: Seeded scenes (seed, index) of a seed neither the benchmark's default runs nor the
#: planner's development used: the first twelve of seed 11 that the baseline solves within
#: BASELINE_EXPANSIONS (it ends budget_exhausted on 0, 1, 3, 5-8), all three robots.
SCENES = [(11, 2), (11, 4), (11, 9), (11, 10), (11, 11)]
#: The baseline's node budget here (ours: keeps the test in seconds; a scene it does not
#: solve within it is not compared).
BASELINE_EXPANSIONS = 30_000


def _segments(sf):
    """The file's segments as the recording planned them (planar_handover: its first)."""
    goals = sf.goals[:1] if sf.path.stem == "planar_handover" else sf.goals
    for g in goals:
        goal = g["position"] if "position" in g else {"configuration": list(g["configuration"])}
        target = [(sf.scene.humans[0].name, region) for _, region in g["excluded"]] or None
        yield goal, target


@pytest.mark.parametrize("name", ["crs_pp", "crs_rr", "planar_handover"])
def test_the_paper_preset_reproduces_the_results_recorded_before_the_improvement(name):
    golden = json.loads((ROOT / "tests" / "data" / "paper_preset.json").read_text())[name]
    sf = sp.load_scene(ROOT / "examples" / "scenes" / f"{name}.toml")
    planner = sp.SafePlanner.paper(None, sf.stages, sf.settings, sf.cost)
    q = sf.start
    for want, (goal, target) in zip(golden, _segments(sf), strict=True):
        r = planner.plan(sf.scene, q, goal, interactive=bool(target), target=target)
        assert r.improvement is None
        assert (r.status.value, r.expansions, len(r.path)) == (
            want["status"],
            want["expansions"],
            want["waypoints"],
        )
        np.testing.assert_allclose(r.path[-1], want["end"], atol=1e-12)
        assert r.metrics["danger"].max() == pytest.approx(want["max_danger"], abs=1e-12)
        q = r.path[-1]


def test_the_paper_preset_turns_off_the_improvement_relative_threshold_and_self_collision():
    paper = sp.PlannerSettings.paper()
    assert paper == sp.PlannerSettings(
        improve_iterations=0, relative_threshold=0.0, self_collision=False, progress_rule=False
    )
    assert sp.PlannerSettings().progress_rule is True
    assert sp.PlannerSettings().improve_iterations > 0
    assert sp.SafePlanner.paper().settings == paper
    given = sp.SafePlanner.paper(settings=sp.PlannerSettings(max_time=3.0)).settings
    assert given == paper.replace(max_time=3.0)
    # The baseline never runs the danger improvement.
    assert sp.BestFirstPlanner().settings.improve_iterations == 0


def test_a_scene_file_preset_paper_starts_from_the_paper_settings(tmp_path):
    text = (ROOT / "examples" / "scenes" / "crs_pp.toml").read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace("[planner]", '[planner]\npreset = "paper"\nmax_time = 4.0', 1))
    sf = sp.load_scene(path)
    assert sf.settings.improve_iterations == 0 and sf.settings.relative_threshold == 0.0
    assert sf.settings.max_time == 4.0
    path.write_text(text.replace("[planner]", '[planner]\npreset = "papers"', 1))
    with pytest.raises(sp.SceneError):
        sp.load_scene(path)


def _bench(seed: int, index: int):
    try:
        scenes.robot(scenes.robot_of(index))
    except (sp.SafeplanError, ImportError, OSError) as e:
        pytest.skip(f"{scenes.robot_of(index)} not available: {e}")
    return scenes.generate(seed, index)


def _plan(planner, b):
    return planner.plan(b.scene, b.start, b.goal, interactive=b.interactive, target=b.target)


@pytest.mark.parametrize(("seed", "index"), SCENES)
def test_the_safe_plan_is_never_above_the_danger_blind_peak_and_lowers_the_mean(seed, index):
    b = _bench(seed, index)
    # The same settings (and so the same budget) for both: the guarantee is against the
    # danger-blind plan of the same problem and settings.
    budget = sp.PlannerSettings(max_expansions=BASELINE_EXPANSIONS)
    safe = _plan(sp.SafePlanner(settings=budget), b)
    assert safe.solved, safe.status
    assert safe.improvement is not None
    base = _plan(sp.BestFirstPlanner(settings=budget), b)
    assert base.solved, base.status
    # The guarantee, exact in the engine's own dense measure...
    assert safe.along_path["max_danger"] <= base.along_path["max_danger"] + 1e-12
    # ... and in the benchmark's independent re-measure, up to its own sampling of the edges.
    ours = measure.dense_measure(b, np.asarray(safe.path))
    theirs = measure.dense_measure(b, np.asarray(base.path))
    assert not ours.collision
    assert ours.max_danger <= 1.001 * theirs.max_danger, (ours.max_danger, theirs.max_danger)
    assert ours.mean_danger < theirs.mean_danger, (ours.mean_danger, theirs.mean_danger)
    shortest = min(c["length"] for c in safe.improvement["candidates"])
    assert ours.length <= budget.length_bound * shortest + 1e-9


def test_the_improved_plan_is_deterministic_and_is_the_candidate_it_reports():
    b = _bench(*SCENES[0])
    a, again = _plan(sp.SafePlanner(), b), _plan(sp.SafePlanner(), b)
    np.testing.assert_array_equal(a.path, again.path)
    chosen = a.improvement["candidates"][a.improvement["chosen"]]
    assert chosen["origin"] == a.improvement["origin"]
    assert chosen["max_danger"] == a.along_path["max_danger"]
    assert chosen["mean_danger"] == a.along_path["mean_danger"]
    origins = {c["origin"] for c in a.improvement["candidates"]}
    assert {"searched", "danger_blind"} <= origins
    known = {"searched", "danger_blind", "paper_stages", "straight", "goal_posture"}
    assert origins <= known
    assert a.improvement["iterations"] <= len(a.improvement["candidates"]) * (
        sp.PlannerSettings().improve_iterations
    )
    np.testing.assert_array_equal(a.path[0], b.start)
