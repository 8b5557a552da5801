"""Self-collision on by default, with the allowed link pairs as an SRDF gives them: adjacent,
in contact at home or in nearly every seeded sample, or an SRDF's <disable_collisions>."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import safeplan as sp
from safeplan import data
from safeplan.task import planner_for

SCENES = ["planar_handover", "puma_person", "crs_pp", "crs_rr"]


def panda_srdf() -> str:
    srdf = sp.robots.panda_urdf_path().parents[1] / "srdf" / "panda.srdf"
    return str(srdf)


HOME = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


def panda(srdf=None):
    return sp.robots.from_urdf(
        sp.robots.panda_urdf_path(), "panda_link0", "panda_hand_tcp", srdf=srdf,
        inertia_measure="max_eigenvalue", gross_joints=4, allow_massless=True,
        home=[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
    )  # fmt: skip


def test_self_collision_is_on_by_default_and_off_in_the_paper_preset():
    assert sp.PlannerSettings().self_collision is True
    assert sp.PlannerSettings.paper().self_collision is False
    # The preset turns off what the paper does not have: self-collision, the improvement and
    # the relative stage-1 threshold and stage 2's progress rule (tests/test_safe_planner.py);
    # nothing else differs.
    off = {"self_collision", "improve_iterations", "relative_threshold", "progress_rule"}
    paper = sp.PlannerSettings.paper().to_dict()
    assert {k: v for k, v in paper.items() if k not in off} == {
        k: v for k, v in sp.PlannerSettings().to_dict().items() if k not in off
    }


def test_a_folded_arm_collides_with_itself_by_default_and_not_in_the_paper_preset():
    scene = sp.Scene(sp.robots.planar3())
    folded = [[0.0, 2.5, 2.5]]  # link 3 folded back over link 1
    assert scene.core.self_pairs == [(0, 2)]
    default = sp.SafePlanner().evaluate(scene, folded, [0.5, 0.0, 0.0])
    paper = sp.SafePlanner(settings=sp.PlannerSettings.paper()).evaluate(
        scene, folded, [0.5, 0.0, 0.0]
    )
    assert default["collision"][0] == 1.0 and paper["collision"][0] == 0.0


@pytest.mark.parametrize("name", SCENES)
def test_the_starts_of_the_shipped_scenes_are_not_flagged(name):
    sf = sp.load_scene(data.scene_path(name))
    assert planner_for(sf).settings.self_collision
    assert not bool(sf.scene.core.self_distance(sf.start).collision)
    assert not bool(sf.scene.core.self_distance(sf.scene.robot.q_home).collision)


@pytest.mark.parametrize("robot", ["planar3", "puma560", "crs_a465", "panda"])
def test_the_home_of_each_builtin_is_not_flagged_and_some_pairs_are_checked(robot):
    r = getattr(sp.robots, robot)()
    scene = sp.Scene(r)
    assert scene.core.self_pairs and all(j > i + 1 for i, j in scene.core.self_pairs)
    assert not bool(scene.core.self_distance(r.q_home).collision)


def test_an_srdf_allows_its_pairs_naming_merged_links_by_their_moving_link():
    plain = set(sp.Scene(panda()).core.self_pairs)
    with_srdf = set(sp.Scene(panda(panda_srdf())).core.self_pairs)
    assert with_srdf < plain
    # panda_link3 / panda_hand is "Never" in the SRDF: the hand is merged into panda_link7.
    assert (2, 6) in plain and (2, 6) not in with_srdf


def test_allowed_pairs_given_by_name_act_as_the_same_srdf_pairs():
    text = Path(panda_srdf()).read_text()
    pairs = re.findall(r'<disable_collisions link1="([^"]+)" link2="([^"]+)"', text)
    assert len(pairs) > 10
    by_name = sp.robots.from_urdf(
        sp.robots.panda_urdf_path(), "panda_link0", "panda_hand_tcp", allowed_pairs=pairs,
        inertia_measure="max_eigenvalue", gross_joints=4, allow_massless=True, home=HOME,
    )  # fmt: skip
    assert sp.Scene(by_name).core.self_pairs == sp.Scene(panda(panda_srdf())).core.self_pairs
    with pytest.raises(sp.ModelError, match=r"allowed_pairs.*nope"):
        sp.robots.from_urdf(
            sp.robots.panda_urdf_path(), "panda_link0", "panda_hand_tcp",
            allowed_pairs=[("panda_link1", "nope")], allow_massless=True, home=HOME,
        )  # fmt: skip


def test_an_srdf_naming_an_unknown_link_or_with_a_dtd_is_refused(tmp_path):
    bad = (
        '<robot name="p"><disable_collisions link1="panda_link1" link2="nope" reason="x"/></robot>'
    )
    with pytest.raises(sp.ModelError, match="nope"):
        panda(bad)
    dtd = '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY e "x">]><robot name="p"/>'
    with pytest.raises(sp.ModelError, match="DTD"):
        panda(dtd)
    with pytest.raises(sp.ModelError, match="srdf"):
        panda(str(tmp_path / "missing.srdf"))


_MASS = (
    '<inertial><origin xyz="0.2 0 0"/><mass value="1"/>'
    '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
)
THREE = f"""<robot name="three"><link name="base"/>
  <link name="l1">{_MASS}</link><link name="l2">{_MASS}</link><link name="l3">{_MASS}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2"/></joint>
</robot>"""


def test_a_scene_file_reads_an_srdf_beside_its_urdf(tmp_path):
    (tmp_path / "three.urdf").write_text(THREE)
    (tmp_path / "three.srdf").write_text(
        '<robot name="three"><disable_collisions link1="l3" link2="l1" reason="Never"/></robot>'
    )
    robot = '[robot]\nurdf = "three.urdf"\nbase = "base"\ntip = "l3"\nlevels = 2\n'
    path = tmp_path / "s.toml"
    path.write_text(robot)
    assert sp.load_scene(path).scene.core.self_pairs == [(0, 2)]
    path.write_text(robot + 'srdf = "three.srdf"\n')
    assert sp.load_scene(path).scene.core.self_pairs == []
    path.write_text('[robot]\nbuiltin = "puma560"\nsrdf = "three.srdf"\n')
    with pytest.raises(sp.SceneError, match="srdf"):
        sp.load_scene(path)


def test_a_default_plan_keeps_the_links_apart_at_every_waypoint():
    sf = sp.load_scene(data.scene_path("crs_pp"))
    g = sf.goals[0]
    res = planner_for(sf).plan(sf.scene, sf.start, g["position"])
    assert res.solved and not res.along_path["collision"]
    self_d = sf.scene.core.self_distance(np.asarray(res.path))
    assert not np.any(np.asarray(self_d.collision))
