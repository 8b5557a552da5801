"""Settings are defined once, in the engine (issue 17 item 1): every layer (the Python classes,
the planners, scene files, the CLI, the README) reads the same defaults under the same names."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import safeplan as sp
from safeplan.cli import main
from safeplan.scene import (
    CostModel,
    PlannerModel,
    PotentialFieldModel,
    SamplingModel,
    load_scene,
    scene_schema,
)
from safeplan.task import planner_for

ROOT = Path(__file__).resolve().parents[1]

#: (scene-file table, engine class, pydantic model of the table) for every settings table.
TABLES = [
    ("planner", sp.PlannerSettings, PlannerModel),
    ("planner", sp.Stages, PlannerModel),
    ("cost", sp.CostSettings, CostModel),
    ("potential_field", sp.PotentialFieldSettings, PotentialFieldModel),
    ("sampling", sp.SamplingSettings, SamplingModel),
]

EMPTY = """
[robot]
builtin = "planar3"

[task]
[[task.segments]]
goal = { configuration = [0.3, 0.2, 0.1] }
"""


def engine_defaults() -> dict[str, object]:
    """Every setting's default as the engine's structs give it, keyed "table.field"."""
    out = {}
    for table, cls, _ in TABLES:
        out.update({f"{table}.{k}": v for k, v in cls().to_dict().items()})
    return out


def as_plain(v):
    return list(v) if isinstance(v, tuple) else v


def test_scene_file_models_default_to_the_engine_values():
    for table, cls, model in TABLES:
        for name, value in cls().to_dict().items():
            assert as_plain(model.model_fields[name].default) == as_plain(value), (table, name)


def test_the_scene_schema_states_the_engine_defaults():
    schema = scene_schema()
    committed = json.loads((ROOT / "docs" / "scene.schema.json").read_text())
    assert committed == schema, "docs/scene.schema.json is stale: regenerate it"
    names = {
        "planner": "PlannerModel",
        "cost": "CostModel",
        "potential_field": "PotentialFieldModel",
        "sampling": "SamplingModel",
    }
    for key, value in engine_defaults().items():
        table, name = key.split(".")
        field = schema["$defs"][names[table]]["properties"][name]
        assert as_plain(field.get("default")) == as_plain(value), key


def test_the_planners_default_to_the_engine_values():
    safe = sp.SafePlanner()
    assert safe.settings == sp.PlannerSettings() and safe.stages == sp.Stages()
    assert safe.cost == sp.CostSettings()
    pf = sp.PotentialFieldPlanner()
    assert pf.settings.max_expansions == sp.PlannerSettings().max_expansions
    assert pf.potential_field == sp.PotentialFieldSettings()
    assert sp.RRTConnectPlanner().sampling == sp.SamplingSettings()


def test_the_cli_planners_of_a_file_without_settings_use_the_engine_defaults(tmp_path):
    path = tmp_path / "empty.toml"
    path.write_text(EMPTY)
    sf = load_scene(path)
    safe = planner_for(sf, "safe")
    assert safe.settings == sp.PlannerSettings() and safe.stages == sp.Stages()
    assert safe.cost == sp.CostSettings()
    pf = planner_for(sf, "potential_field")
    assert pf.potential_field == sp.PotentialFieldSettings()
    assert planner_for(sf, "rrt_connect").sampling == sp.SamplingSettings()
    # The potential field has its own budget; the search's is left as it is, not replaced.
    assert pf.settings.max_expansions == sp.PlannerSettings().max_expansions


def readme_defaults() -> dict[str, str]:
    text = (ROOT / "README.md").read_text()
    rows = re.findall(
        r"^\| `(planner|cost|potential_field|sampling)\.(\w+)` \| ([^|]+) \|", text, re.M
    )
    return {f"{t}.{n}": v.strip() for t, n, v in rows}


def shown(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, tuple):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def test_the_readme_table_of_defaults_lists_every_setting_with_the_engine_default():
    table = readme_defaults()
    expected = {k: shown(v) for k, v in engine_defaults().items()}
    assert set(table) == set(expected)
    for key, value in expected.items():
        assert table[key].strip("`") == value, key


def test_check_prints_every_setting_marking_the_file_ones(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(EMPTY + "\n[planner]\nmax_expansions = 1234\n[cost]\ncriterion = 'sum'\n")
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    for key in engine_defaults():
        assert key in out, key
    assert re.search(r"planner\.max_expansions\s+1234\s+file", out)
    assert re.search(r"cost\.criterion\s+sum\s+file", out)
    assert re.search(r"planner\.threshold\s+0\.05\s+default", out)


@pytest.mark.parametrize(
    ("text", "key", "new"),
    [
        ("[planner]\nbudget = 10\n", "planner.budget", "max_expansions"),
        ("[planner]\ndanger = 'sum'\n", "planner.danger", "criterion"),
    ],
)
def test_an_old_spelling_in_a_scene_file_is_refused_naming_the_new_one(tmp_path, text, key, new):
    path = tmp_path / "s.toml"
    path.write_text(EMPTY + "\n" + text)
    with pytest.raises(sp.SceneError, match=f"renamed to {new}") as info:
        load_scene(path)
    assert info.value.field == key


def test_a_segment_target_region_is_refused_naming_target(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(EMPTY.replace("[0.3, 0.2, 0.1] }", "[0.3, 0.2, 0.1] }\ntarget_region = 'x'"))
    with pytest.raises(sp.SceneError, match="renamed to target") as info:
        load_scene(path)
    assert info.value.field == "task.segments[0].target_region"


def test_a_setting_of_the_wrong_type_is_an_input_error_naming_field_and_value():
    with pytest.raises(sp.InputError) as info:
        sp.PlannerSettings(resolution="0.1")
    assert info.value.field == "resolution" and info.value.value == "'0.1'"
    s = sp.PlannerSettings()
    with pytest.raises(sp.InputError, match="max_expansions"):
        s.max_expansions = True
    with pytest.raises(sp.InputError, match="no such setting"):
        sp.CostSettings(danger="sum")


def test_a_setting_out_of_range_is_refused_at_construction_with_the_engine_rule():
    with pytest.raises(sp.InputError) as info:
        sp.PlannerSettings(resolution=0.0)
    assert info.value.field == "resolution"
    with pytest.raises(sp.InputError) as info:
        sp.CostSettings(min_distance=2.0)
    assert info.value.field == "min_distance"


def test_stages_given_as_a_tuple_are_an_input_error_not_an_attribute_error():
    with pytest.raises(sp.InputError, match="stages"):
        sp.SafePlanner(stages=((0.1, 0.2, 0.7), (0.7, 0.2, 0.1), 0.05))


def test_a_setting_changed_on_the_object_reaches_the_engine():
    robot = sp.robots.planar3()
    scene = sp.Scene(robot)
    planner = sp.BestFirstPlanner()
    planner.settings.max_expansions = 1
    res = planner.plan(scene, [0.0, 0.0, 0.0], {"configuration": [1.2, -0.6, 0.4]})
    assert res.status == "budget_exhausted" and res.expansions == 1
    assert res.settings["planner"]["max_expansions"] == 1


# ----- scene-file fields: orientation, self-collision, clearance margin, floor ---------------

PUMA = """
start = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0]
[robot]
builtin = "puma560"
"""


def test_a_scene_file_orientation_moves_the_wrist_to_hold_it(tmp_path):
    path = tmp_path / "o.toml"
    path.write_text(
        PUMA + "[task]\n[[task.segments]]\n"
        "goal = { position = [0.525, 0.005, 0.587] }\norientation = [0.01, -0.31, 0.59]\n"
    )
    sf = load_scene(path)
    (seg,) = sp.task.segments_for(sf)
    assert np.allclose(seg.orientation, sp.shapes.rpy_matrix(0.01, -0.31, 0.59))
    res = planner_for(sf).plan(sf.scene, sf.start, seg.goal, orientation=seg.orientation)
    # (an orientation reached by the PUMA at q = [0.3, 0.4, -0.6, 0.2, 0.5, 0.1], ours)
    assert res.solved and res.orientation_held[-1] and sum(res.orientation_held) >= 2
    assert np.ptp(res.path[:, 3:], axis=0).max() > 0.1  # the wrist joints moved


def test_a_configuration_goal_with_an_orientation_is_refused(tmp_path):
    path = tmp_path / "o.toml"
    path.write_text(
        PUMA + "[task]\n[[task.segments]]\n"
        'goal = { configuration = "home" }\norientation = [0.0, 0.0, 0.0]\n'
    )
    with pytest.raises(sp.SceneError) as info:
        load_scene(path)
    assert info.value.field == "task.segments[0].orientation"


def test_a_start_within_the_clearance_margin_counts_as_a_collision(tmp_path):
    near = PUMA + (
        '[[obstacles]]\nname = "post"\ntype = "sphere"\ncenter = [0.0, 0.0, 0.8]\nradius = 0.05\n'
        "[task]\n[[task.segments]]\ngoal = { configuration = [0.3, 0.2, -0.4, 0.0, 0.0, 0.0] }\n"
    )
    path = tmp_path / "m.toml"
    path.write_text(near)
    sf = load_scene(path)
    clearance = float(sf.distance().distance)
    assert 0 < clearance < 1.0
    path.write_text(near + f"[planner]\nclearance_margin = {clearance + 0.01}\n")
    assert main(["check", str(path)]) == 1


def test_a_plan_with_a_clearance_margin_keeps_that_far_from_obstacles():
    robot = sp.robots.planar3()
    scene = sp.Scene(robot, obstacles=[sp.Sphere([0.0, -0.8, 0.0], 0.15)])
    goal = {"configuration": [-1.2, 0.6, -0.4]}
    margin = 0.08
    settings = sp.PlannerSettings(clearance_margin=margin, smoothing=False)
    res = sp.BestFirstPlanner(settings=settings).plan(scene, [0.0, 0.0, 0.0], goal)
    assert res.solved
    assert res.metrics["obstacle_distance"].min() >= margin


def test_the_floor_is_an_exact_plane_under_the_robot_by_default(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text(PUMA)
    sf = load_scene(path)
    # Not given: the PUMA560's mounting plane, its pedestal's foot; not a ball obstacle.
    assert sf.scene.floor == -0.66 and sf.scene.obstacles == []
    # The first link turns about the vertical: it stands on the plane by construction.
    assert sf.scene.core.floor_links == [1, 2, 3, 4, 5]
    start, _ = sf.scene.core.floor_distance(sf.start.tolist())
    low, _ = sf.scene.core.floor_distance([0.0, -0.5, 0.7, 0.0, 0.0, 0.0])
    assert 0.3 < start < 0.66 and low < start
    # The planner's clearance counts the plane: the lowest balls' height, no other obstacle.
    terms = planner_for(sf).evaluate(sf.scene, [sf.start], [0.5, 0.0, 0.0])
    assert terms["obstacle_distance"][0] == start
    path.write_text(PUMA + "[floor]\nz = -0.5\n")
    raised, _ = load_scene(path).scene.core.floor_distance(sf.start.tolist())
    assert abs(raised - (start - 0.16)) < 1e-12


def test_a_floor_can_be_disabled_and_is_none_on_a_scene_built_in_python(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text(PUMA + "[floor]\nenabled = false\n")
    sf = load_scene(path)
    assert sf.scene.floor is None and sf.scene.core.floor_distance(sf.start.tolist()) is None
    assert sp.Scene(sp.robots.puma560()).floor is None


def test_a_floor_above_the_robot_base_puts_the_start_below_it(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text(PUMA + "[floor]\nz = 0.3\n")
    with pytest.raises(sp.SceneError, match="below the floor"):
        load_scene(path)


def test_a_plan_stays_above_the_floor_along_the_whole_path(tmp_path):
    # A goal low in front of the robot, 5 cm above a floor raised to just under it.
    path = tmp_path / "f.toml"
    path.write_text(PUMA + "[floor]\nz = -0.45\n")
    sf = load_scene(path)
    res = planner_for(sf).plan(sf.scene, sf.start, [0.55, 0.1, -0.3])
    assert res.solved
    assert res.along_path["min_clearance"] > 0.0 and not res.along_path["collision"]
    heights = [sf.scene.core.floor_distance(q.tolist())[0] for q in res.path]
    assert min(heights) > 0.0


def test_self_collision_from_a_scene_file_reaches_the_planner(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(EMPTY)
    assert planner_for(load_scene(path)).settings.self_collision is True  # the default
    path.write_text(EMPTY + "[planner]\nself_collision = false\n")
    assert planner_for(load_scene(path)).settings.self_collision is False


def test_check_says_what_a_retract_after_a_hand_over_leaves_out(capsys):
    assert main(["check", str(ROOT / "examples" / "scenes" / "puma_person.toml")]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.strip().startswith("segment 1"))
    assert "departure: person/right_hand not obstacles" in line
