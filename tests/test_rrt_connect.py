"""RRT-Connect over all joints: deterministic per seed, solves MotionBenchMaker problems, and
every returned path is free when checked densely (every 0.01 rad) by brute force over the
finest balls."""

import numpy as np
import pytest
from test_moveit import FINGERS, MBM, extract_mbm, panda

import safeplan as sp
from safeplan import moveit
from safeplan.errors import InputError


def dense(path, step=0.01):
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        out.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    return np.asarray(out)


def test_rrt_connect_settings_are_checked_and_bound_field_for_field():
    s = sp.SamplingSettings()
    names = ["seed", "max_expansions", "max_time", "step", "shortcut_attempts", "edge_depth"]
    assert s.fields == [*names, "improve_iterations"]
    # The budgets are named as PlannerSettings names its own.
    assert {"max_expansions", "max_time", "improve_iterations"} <= set(sp.PlannerSettings.fields)
    with pytest.raises(InputError, match="max_time"):
        sp.SamplingSettings(max_time=-1.0)
    with pytest.raises(InputError, match="step"):
        sp.SamplingSettings(step="far")
    with pytest.raises(InputError, match="improve_iterations"):
        sp.SamplingSettings(improve_iterations=-5)


@pytest.mark.skipif(not MBM.is_dir(), reason="MotionBenchMaker problems not present")
def test_rrt_connect_solves_mbm_problems_deterministically_and_densely_free(tmp_path):
    robot = panda()
    solved = 0
    for family, n in (("box", 3), ("table_pick", 5), ("bookshelf_small", 3)):
        for scene_path, request_path in extract_mbm(tmp_path, family, [n]):
            ms = moveit.read_scene(scene_path)
            req = moveit.read_request(request_path, robot, ignore=FINGERS)
            scene = sp.Scene(robot, obstacles=ms.obstacles)
            if bool(scene.distance(req.goal).collision):
                continue
            planner = sp.RRTConnectPlanner(seed=4, max_time=5.0)
            a = planner.plan(scene, req.start, {"configuration": req.goal})
            b = planner.plan(scene, req.start, {"configuration": req.goal})
            assert a.status == "solved", (family, a.status)
            np.testing.assert_array_equal(a.path, b.path)
            np.testing.assert_allclose(a.path[0], req.start)
            np.testing.assert_allclose(a.path[-1], req.goal)
            assert len(a.metrics["danger"]) == len(a.path)
            qs = dense(a.path)
            assert not np.asarray(scene.distance_brute_force(qs).collision).any()
            solved += 1
    assert solved >= 2


def test_rrt_connect_refuses_a_position_goal():
    robot = sp.robots.builtin("puma560")
    scene = sp.Scene(robot, obstacles=[sp.Box([1.5, 0.0, 0.0], [0.1, 2.0, 2.0])])
    with pytest.raises(InputError, match="configuration goal"):
        sp.RRTConnectPlanner(seed=0).plan(scene, np.zeros(robot.dof), [0.4, 0.2, 0.3])
