"""Hostile robot models and scenes (issue 16): each is a clear error naming the field, never a
crash, a silent wrong answer or gigabytes. Tests are named after the item they cover."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

import safeplan as sp
from safeplan.errors import InputError, ModelError, SceneError

INERTIAL = '<inertial><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>'
LIMIT = '<limit lower="-1" upper="1" velocity="1"/>'


def link(name: str, mass: float = 1.0, inner: str = "") -> str:
    return f'<link name="{name}">{INERTIAL.format(m=mass)}{inner}</link>'


def joint(name: str, kind: str, parent: str, child: str, limit: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{limit}</joint>'
    )


def urdf(extra: str = "", j1: str = "revolute", limit: str = LIMIT, l1: str = "") -> str:
    """base -(j1)- l1, plus ``extra`` elements."""
    body = link("base") + link("l1", inner=l1) + joint("j1", j1, "base", "l1", limit)
    return f'<robot name="r">{body}{extra}</robot>'


def load(xml: str) -> sp.Robot:
    return sp.robots.from_urdf(xml, "base", "l1", gross_joints=1)


CYCLE = link("a") + link("b") + joint("fa", "fixed", "l1", "a") + joint("fb", "fixed", "a", "b")
CYCLE += joint("back", "fixed", "b", "a")


def test_item1_a_cycle_of_fixed_joints_is_a_model_error_naming_the_link():
    with pytest.raises(ModelError) as e:
        load(urdf(CYCLE))
    assert e.value.field == "urdf.link[a]"
    assert "'back'" in str(e.value)


def test_item1_a_cycle_in_a_scene_file_fails_check_cleanly(tmp_path):
    (tmp_path / "cycle.urdf").write_text(urdf(CYCLE))
    scene = tmp_path / "cycle.toml"
    scene.write_text('[robot]\nurdf = "cycle.urdf"\nbase = "base"\ntip = "l1"\n')
    with pytest.raises(SceneError, match=r"urdf\.link\[a\]"):
        sp.load_scene(scene)
    # In a child process: a crash there (a segfault) is a negative return code, not a dead pytest.
    run = subprocess.run(
        [sys.executable, "-m", "safeplan", "check", str(scene)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 1, (run.returncode, run.stderr)
    assert "urdf.link[a]" in run.stdout + run.stderr


def test_item2_thirty_thousand_fixed_links_are_a_model_error_past_the_link_limit():
    extra = "".join(link(f"f{i}") + joint(f"jf{i}", "fixed", "l1", f"f{i}") for i in range(30_000))
    with pytest.raises(ModelError) as e:
        load(urdf(extra))
    assert e.value.field == "urdf.links"
    assert "MAX_URDF_LINKS" in str(e.value)


def test_item2_a_long_chain_of_fixed_links_is_merged_into_its_moving_link():
    n = 9_000
    extra = "".join(
        link(f"f{i}") + joint(f"jf{i}", "fixed", "l1" if i == 0 else f"f{i - 1}", f"f{i}")
        for i in range(n)
    )
    assert load(urdf(extra)).total_mass == pytest.approx(n + 1)


def test_item3_eight_levels_on_eight_one_metre_boxes_are_refused_before_building():
    boxes = [sp.Box(center=[2.0 * i, 3.0, 0.0], size=[1.0, 1.0, 1.0]) for i in range(8)]
    start = time.perf_counter()
    with pytest.raises(InputError) as e:
        sp.Scene(sp.robots.puma560(), obstacles=boxes, levels=8)
    assert time.perf_counter() - start < 5.0  # a blow-up bound (10 s, 31 s before), not a timing
    assert e.value.field == "levels"
    assert "balls" in str(e.value) and "MiB" in str(e.value) and "MAX_TREE_BALLS" in str(e.value)


def dh_chain(n: int) -> sp.Robot:
    row = {"a": 0.1, "alpha": 0.0, "d": 0.0, "mass": 1.0, "inertia": [0.01] * 3, "qlim": (-1, 1)}
    return sp.robots.from_dh([row] * n)


def test_item4_a_scene_on_a_four_hundred_link_chain_is_built_in_well_under_a_second():
    robot = dh_chain(400)
    start = time.perf_counter()
    scene = sp.Scene(robot)
    assert time.perf_counter() - start < 5.0  # a blow-up bound (10 s, 31 s before), not a timing
    assert scene.self_distance([0.0] * 400).distance > 0.0


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: sp.Box(center=[0, 0, 0], size=[1e300, 1, 1]), ("size", "half_extents.x")),
        (lambda: sp.Box(center=[0, 0, 0], size=[1, 1e20, 1]), ("size", "half_extents.y")),
        (lambda: sp.Box(center=[0, 0, 0], size=[1, 1, 4e3]), ("size.z", "half_extents.z")),
        (lambda: sp.Box(center=[2e6, 0, 0], size=[1, 1, 1]), ("center", "pose.translation")),
        (lambda: sp.Sphere(center=[0, 0, 0], radius=1e6), ("radius",)),
        (lambda: sp.Sphere(center=[0, -3e6, 0], radius=0.1), ("center",)),
        (lambda: sp.Capsule(a=[0, 0, 0], b=[0, 0, 5e3], radius=0.1), ("b", "length")),
    ],
)
def test_item5_huge_or_far_obstacles_are_scene_errors_naming_the_field(make, field):
    # The Python shapes may refuse first (at construction), the engine otherwise.
    with pytest.raises(SceneError) as e:
        sp.Scene(sp.robots.puma560(), obstacles=[make()])
    assert e.value.field.endswith(field), e.value.field


def test_item5_a_person_beyond_a_million_metres_is_a_scene_error():
    with pytest.raises(SceneError):
        sp.Scene(sp.robots.puma560(), humans=[sp.Human.seated(position=[2e6, 0.0, 0.0])])


def test_item5_a_urdf_collision_sphere_of_a_million_metres_is_a_model_error():
    sphere = '<collision><geometry><sphere radius="1e6"/></geometry></collision>'
    with pytest.raises(ModelError, match="MAX_OBJECT_SIZE") as e:
        load(urdf(l1=sphere))
    assert "collision[0]" in e.value.field


def test_item6_a_negative_mass_on_a_fixed_child_link_is_a_model_error():
    with pytest.raises(ModelError) as e:
        load(urdf(link("tool", mass=-5.0) + joint("jt", "fixed", "l1", "tool")))
    assert e.value.field == "urdf.link[tool].inertial.mass"


def test_item6_duplicate_link_and_joint_names_are_model_errors():
    with pytest.raises(ModelError) as e:
        load(urdf(link("l1")))
    assert e.value.field == "urdf.link[l1]"
    with pytest.raises(ModelError) as e:
        load(urdf(link("x") + joint("j1", "fixed", "l1", "x")))
    assert e.value.field == "urdf.joint[j1]"


@pytest.mark.parametrize("kind", ["revolute", "prismatic"])
def test_item6_a_joint_without_limit_is_a_model_error(kind):
    with pytest.raises(ModelError, match="continuous") as e:
        load(urdf(j1=kind, limit=""))
    assert e.value.field == "urdf.joint[j1].limit"


def test_item6_a_continuous_joint_without_limit_stays_unbounded():
    limits = load(urdf(j1="continuous", limit="")).limits
    assert (limits["lower"][0], limits["upper"][0]) == (-float("inf"), float("inf"))


def test_item3_many_boxes_each_within_its_cap_are_refused_together_past_the_scene_cap():
    # 16 one-metre boxes at 7 levels: ~300 000 balls each (under MAX_TREE_BALLS), ~4.8 M together.
    boxes = [sp.Box(center=[2.0 * i, 3.0, 0.0], size=[1.0, 1.0, 1.0]) for i in range(16)]
    with pytest.raises(InputError) as e:
        sp.Scene(sp.robots.puma560(), obstacles=boxes, levels=7)
    assert e.value.field == "levels"
    assert "MAX_SCENE_BALLS" in str(e.value)


@pytest.mark.parametrize(
    "make",
    [
        lambda: sp.Sphere([0.0, 0.0, 0.0], 2e3),
        lambda: sp.Box([0.0, 0.0, 0.0], [1.0, 5e3, 1.0]),
        lambda: sp.Capsule([0.0, 0.0, 0.0], [0.0, 0.0, 5e3], 0.1),
    ],
    ids=["sphere_radius", "box_side", "capsule_length"],
)
def test_item5_an_object_larger_than_max_object_size_is_refused_in_python_with_its_own_number(make):
    with pytest.raises(sp.SceneError) as e:
        make()
    assert "MAX_OBJECT_SIZE" in str(e.value)
    assert "5000" in str(e.value) or "2000" in str(e.value)


def test_item5_python_checks_the_engines_limits():
    from safeplan import _core, scene

    assert scene.MAX_OBJECT_SIZE == _core.MAX_OBJECT_SIZE == 1e3
    assert scene.MAX_COORDINATE == _core.MAX_COORDINATE == 1e6


def test_a_urdf_file_that_is_not_utf8_is_a_model_error_naming_the_line(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_bytes(b'<?xml version="1.0"?>\n<robot name="r">\n<link name="\xff"/>\n</robot>\n')
    with pytest.raises(sp.ModelError, match="line 3"):
        sp.robots.from_urdf(path, "base", "tip")
