"""``safeplan bench mbm --person``: a person placed near a MotionBenchMaker goal from (seed,
family, problem) alone, clear of the start and goal; the Panda's masses; the benchmark runs."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from safeplan import moveit, robots
from safeplan.benchmark import mbm_person
from safeplan.scene import Scene

MBM = Path("/work/shared/benchmarks/motionbenchmaker")
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")

pytestmark = pytest.mark.skipif(not MBM.is_dir(), reason="MotionBenchMaker problems not present")


def _problem(tmp_path, family: str, k: int):
    from test_moveit import extract_mbm

    [(scene_path, request_path)] = extract_mbm(tmp_path, family, [k])
    ms = moveit.read_scene(scene_path)
    robot = mbm_person.panda_with_mass(MBM / "panda_spherized.urdf", "panda_grasptarget")
    return ms, robot, moveit.read_request(request_path, robot, ignore=FINGERS)


def test_the_spherized_panda_gets_the_mass_properties_of_example_robot_data():
    robot = mbm_person.panda_with_mass(MBM / "panda_spherized.urdf", "panda_grasptarget")
    reference = robots.panda()
    # The spherized Panda fixes its fingers (merged into the hand, on link 7); robots.panda()
    # leaves them out behind their prismatic joints.
    fingers = sum(
        float(link.find("inertial/mass").get("value"))
        for link in ET.parse(robots.panda_urdf_path()).iter("link")
        if link.get("name") in ("panda_leftfinger", "panda_rightfinger")
    )
    expected = np.asarray(reference.link_masses) + np.eye(7)[6] * fingers
    np.testing.assert_allclose(robot.link_masses, expected, rtol=1e-12)
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.1, 1.5, 0.4])
    np.testing.assert_allclose(robot.base_inertia(q), reference.base_inertia(q), atol=0.02)
    placeholder = robots.from_urdf(MBM / "panda_spherized.urdf", "panda_link0",
                                   "panda_grasptarget", allow_massless=True,
                                   home=list(mbm_person.PANDA_HOME))  # fmt: skip
    # The placeholders (0.1 kg m^2 on every axis) are a whole kg m^2 off about z.
    assert abs(placeholder.base_inertia(q)[2, 2] - reference.base_inertia(q)[2, 2]) > 0.5


def test_a_person_is_drawn_from_seed_and_problem_alone_clear_of_start_and_goal(tmp_path):
    ms, robot, req = _problem(tmp_path, "box", 1)
    args = (robot, ms.obstacles, req.start, req.goal)
    a = mbm_person.place_person(7, 1, 1, *args)
    again = mbm_person.place_person(7, 1, 1, *args)
    other = mbm_person.place_person(7, 1, 2, *args)
    assert a is not None and other is not None
    np.testing.assert_array_equal(a.person.com, again.person.com)
    assert not np.allclose(a.person.com, other.person.com)
    d = Scene(robot, humans=[a.person]).distance(np.stack([req.start, req.goal])).distance
    assert np.all(np.asarray(d) >= mbm_person.CLEARANCE)
    tool = np.asarray(robot.tool_position(req.goal)).reshape(3)
    near = np.hypot(*(a.person.point("pelvis") - tool)[:2])
    assert mbm_person.NEAR[0] <= near <= mbm_person.NEAR[1]
    # Clear of the objects: planned with the person, the start and goal stay free.
    scene = Scene(robot, humans=[a.person], obstacles=ms.obstacles)
    assert not np.any(scene.distance(np.stack([req.start, req.goal])).collision)


def test_a_person_overlapping_a_yawed_box_is_refused_and_one_beside_it_is_not():
    from safeplan.human import Human
    from safeplan.shapes import Box, rpy_matrix

    table = moveit.Obstacle(
        "table", (Box([1.0, 0.0, 0.0], [0.6, 1.4, 0.04], rpy_matrix(0, 0, 0.4)),)
    )
    body = lambda x: [p for ps in Human.standing([x, 0.0, -0.7]).regions.values() for p in ps]  # noqa: E731
    assert not mbm_person._apart(body(1.0), table.shapes[0], 0.05)
    assert mbm_person._apart(body(2.0), table.shapes[0], 0.05)
    # The world-axis box of the yawed table would have refused a person this far off.
    assert mbm_person._apart(body(1.75), table.shapes[0], 0.05)


def test_bench_mbm_person_prints_both_planners_and_the_danger_ratios(capsys):
    from safeplan.cli import main

    argv = ["bench", "mbm", "--data", str(MBM), "--families", "box", "--problems", "2"]
    assert main([*argv, "--person", "--max-time", "0.3"]) == 0
    out = capsys.readouterr().out
    assert "person placement (ours)" in out
    planners, ratios = out.split("per-problem ratio")
    rows = [line for line in planners.splitlines() if line.startswith("box ")]
    assert [r.split()[1] for r in rows] == ["danger-aware", "aware,", "danger-blind"]
    measured = [line.split() for line in ratios.splitlines() if line.startswith("box ")]
    assert len(measured) == 2  # the two danger-aware planners against the blind one
    assert all(int(r[-9]) >= 1 for r in measured)  # "both": problems solved by both, measured
