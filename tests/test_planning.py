"""The planners from Python: statuses, metrics, baselines, bad input, multi-segment tasks."""

from __future__ import annotations

import time

import numpy as np
import pytest

import safeplan as sp

START = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0]


@pytest.fixture(scope="module")
def scene():
    robot = sp.robots.puma560()
    person = sp.Human.seated(position=[1.1, 0.0, -0.66], facing=[-1, 0, 0])
    table = sp.Box(center=[0.45, -0.55, -0.25], size=[0.4, 0.3, 0.4])
    return sp.Scene(robot, humans=[person], obstacles=[table])


def test_safe_planner_solves_a_handover_without_collision(scene):
    person = scene.humans[0]
    res = sp.SafePlanner().plan(
        scene, START, person.hand_position("right"), interactive=True, target="right_hand"
    )
    assert res.solved, res.status
    assert res.path.shape[1] == 6
    assert np.all(res.metrics["collision"] == 0)
    assert np.linalg.norm(res.metrics["tool"][-1] - person.hand_position("right")) <= 0.05 + 1e-9
    for name in ("danger", "inertia", "com_distance", "obstacle_distance", "level"):
        assert res.metrics[name].shape == (len(res.path),)
    assert res.backwards is not None and "reason" in res.backwards


def test_baselines_run_on_the_same_scene(scene):
    goal = scene.humans[0].hand_position("right")
    plain = sp.BestFirstPlanner().plan(scene, START, goal, interactive=True, target="right_hand")
    pf = sp.PotentialFieldPlanner().plan(scene, START, goal, interactive=True, target="right_hand")
    assert plain.solved
    assert pf.status in ("solved", "local_minimum", "budget_exhausted")
    assert np.all(pf.metrics["collision"] == 0)


def test_bad_input_raises_naming_the_field(scene):
    goal = scene.humans[0].hand_position("right")
    with pytest.raises(sp.InputError, match="stage1"):
        sp.SafePlanner(stages=sp.Stages((0.9, 0.0, 0.1), (0.9, 0.0, 0.1))).plan(scene, START, goal)
    with pytest.raises(sp.InputError, match="start"):
        sp.SafePlanner().plan(scene, [0.0, 0.2, -0.4, 0.0, 0.0], goal)
    with pytest.raises(sp.InputError, match="weights"):
        sp.BestFirstPlanner(weights=(-1.0, 0.0, 0.0)).plan(scene, START, goal)
    with pytest.raises(sp.InputError, match="threshold"):
        sp.SafePlanner(stages=sp.Stages.table2(threshold=1.5)).plan(scene, START, goal)
    with pytest.raises(sp.InputError, match="threshold"):
        sp.SafePlanner(stages=sp.Stages.table2(threshold=0.0)).plan(scene, START, goal)
    with pytest.raises(sp.InputError, match="max_time"):
        sp.SafePlanner(settings=sp.PlannerSettings(max_time=0.0)).plan(scene, START, goal)


def test_a_goal_beyond_the_reach_is_unreachable_before_any_search(scene):
    for backwards in (False, True):
        res = sp.SafePlanner().plan(scene, START, [5.0, 0.0, 0.0], backwards=backwards)
        assert res.status == "unreachable" and res.expansions == 0 and len(res.path) == 1
        assert res.backwards is None or res.backwards["candidates"] == []
    res = sp.PotentialFieldPlanner().plan(scene, START, [5.0, 0.0, 0.0])
    assert res.status == sp.Status.UNREACHABLE


def test_a_goal_within_reach_but_not_found_in_the_budget_is_budget_exhausted(scene):
    settings = sp.PlannerSettings(max_expansions=20)
    res = sp.SafePlanner(settings=settings).plan(scene, START, [0.2, -0.6, 0.3], backwards=False)
    assert res.status == "budget_exhausted" and res.expansions <= 20


def test_the_dense_path_metrics_equal_a_resampling_of_the_path_in_python(scene):
    planner = sp.SafePlanner()
    goal = scene.humans[0].hand_position("right")
    res = planner.plan(scene, START, goal, interactive=True, target="right_hand")
    assert res.solved and len(res.path) > 2
    step = res.along_path["step"]
    assert step == 0.01
    qs = [res.path[0]]
    for a, b in zip(res.path[:-1], res.path[1:], strict=True):
        n = max(int(np.ceil(np.abs(b - a).max() / step)), 1)
        qs += [a + (k / n) * (b - a) for k in range(1, n + 1)]
    dense = planner.evaluate(scene, np.array(qs), goal, interactive=True, target="right_hand")
    assert res.along_path["samples"] == len(qs)
    assert abs(res.max_danger - dense["danger"].max()) <= 1e-12
    assert abs(res.min_clearance - dense["obstacle_distance"].min()) <= 1e-12
    assert res.max_danger >= res.metrics["danger"].max()
    assert res.min_clearance <= res.metrics["obstacle_distance"].min()
    assert res.summary()["max_danger"] == res.max_danger


def test_terms_can_be_evaluated_alone_for_any_q(scene):
    q = np.array([START, [0.3, 0.5, -0.9, 0.0, 0.0, 0.0]])
    m = sp.SafePlanner().evaluate(scene, q, scene.humans[0].hand_position("right"))
    assert m["danger"].shape == (2,)
    assert np.all(m["danger"] >= 0)


def test_result_is_written_as_csv_and_json(scene, tmp_path):
    res = sp.SafePlanner().plan(
        scene, START, scene.humans[0].hand_position("right"), interactive=True, target="right_hand"
    )
    files = res.write(tmp_path, "segment")
    assert all(f.exists() for f in files)
    header = (tmp_path / "segment.csv").read_text().splitlines()[0]
    assert header.startswith("q1,q2,q3,q4,q5,q6,") and "danger" in header


def test_first_segment_of_a_task_is_ready_before_the_last_is_planned(scene):
    person = scene.humans[0]
    segments = [
        sp.Segment(goal=[0.45, -0.35, 0.1], action="grip"),
        sp.Segment(goal="right_hand", interactive=True, action="release"),
        sp.Segment(goal={"configuration": START}),
    ]
    plan = sp.plan_task(sp.SafePlanner(), scene, START, segments)
    first = plan.segment(0)
    got_first = time.perf_counter() - plan.started
    results = plan.results()
    assert first.solved and all(r.solved for r in results), [r.status for r in results]
    assert got_first < plan.ready_at[-1]
    assert plan.ready_at[0] <= plan.ready_at[1] <= plan.ready_at[2]
    joined = plan.joined_path()
    parts = [r.path for r in results]
    np.testing.assert_array_equal(joined, np.vstack([parts[0], parts[1][1:], parts[2][1:]]))
    assert (
        np.linalg.norm(results[1].metrics["tool"][-1] - person.hand_position("right"))
        <= 0.05 + 1e-9
    )


def test_joints_outside_the_search_hold_a_given_tool_orientation(scene):
    robot = scene.robot
    # Carry something level: keep the tool orientation it has at the start.
    down = robot.forward_kinematics(START)[-1, :3, :3]
    goal = [0.45, -0.35, 0.15]
    res = sp.SafePlanner().plan(scene, START, goal, orientation=down)
    assert res.solved, res.status
    # Near the goal the forearm pitches so far that the orientation needs q5 beyond its limit:
    # those waypoints keep the last wrist values (and say so).
    assert res.orientation_held is not None and sum(res.orientation_held) >= 0.7 * len(res.path)
    assert res.orientation_held[0]  # the start already has it
    frames = robot.forward_kinematics(res.path)
    for k, held in enumerate(res.orientation_held):
        if held:
            np.testing.assert_allclose(frames[k, -1, :3, :3], down, atol=1e-6)
    assert np.all(res.metrics["collision"] == 0)
    with pytest.raises(sp.InputError, match="orientation"):
        sp.SafePlanner().plan(scene, START, goal, orientation=np.eye(3) * 2)


def test_danger_and_distances_along_a_timed_trajectory(scene):
    goal = scene.humans[0].hand_position("right")
    planner = sp.SafePlanner()
    res = planner.plan(scene, START, goal, interactive=True, target="right_hand")
    traj = sp.Trajectory.from_path(res.path, scene.robot, speed="medium")

    def along(q):
        m = planner.evaluate(scene, q, goal, interactive=True, target="right_hand")
        return {k: m[k] for k in ("danger", "inertia", "com_distance", "obstacle_distance")}

    metrics = traj.metrics(evaluate=along, dt=0.05)
    assert set(metrics.extra) == {"danger", "inertia", "com_distance", "obstacle_distance"}
    assert len(metrics.extra["danger"]) == len(metrics.t)
    # Between the waypoints the timed path stays as safe as the planned one, up to blending.
    assert metrics.extra["obstacle_distance"].min() > 0.0
    assert metrics.extra["danger"].max() <= 1.1 * res.metrics["danger"].max()


def test_a_seven_dof_arm_plans_over_its_four_gross_motion_joints():
    robot = sp.robots.panda()
    assert robot.gross_joints == 4
    person = sp.Human.seated(position=[1.0, 0.0, -0.6], facing=[-1, 0, 0])
    table = sp.Box(center=[0.5, 0.0, -0.05], size=[0.6, 1.0, 0.1])
    scene = sp.Scene(robot, humans=[person], obstacles=[table])
    goal = person.hand_position("right")
    res = sp.SafePlanner().plan(scene, robot.q_home, goal, interactive=True, target="right_hand")
    assert res.solved, res.status
    np.testing.assert_array_equal(res.path[:, 4:], np.tile(robot.q_home[4:], (len(res.path), 1)))
    assert np.all(res.metrics["collision"] == 0)


def test_both_neighbourhoods_solve_and_axis_steps_move_one_joint_at_a_time(scene):
    goal = [0.45, -0.35, 0.15]
    full = sp.SafePlanner(settings=sp.PlannerSettings(smoothing=False)).plan(scene, START, goal)
    # The grid path itself: neither the smoother nor the improvement (both cut corners).
    grid = sp.PlannerSettings(neighbourhood="axis", smoothing=False, improve_iterations=0)
    axis = sp.SafePlanner(settings=grid).plan(scene, START, goal, backwards=False)
    assert full.solved and axis.solved
    steps = np.abs(np.diff(axis.path[:, :3], axis=0))
    assert np.all((steps > 1e-9).sum(axis=1) == 1)
    with pytest.raises(sp.InputError, match="neighbourhood"):
        sp.SafePlanner(settings=sp.PlannerSettings(neighbourhood="hex")).plan(scene, START, goal)


def test_statuses_are_an_enum_that_still_compares_and_writes_as_text(scene, tmp_path):
    settings = sp.PlannerSettings(max_expansions=50)
    res = sp.SafePlanner(settings=settings).plan(scene, START, [5.0, 0.0, 0.0], backwards=False)
    assert isinstance(res.status, sp.Status)
    assert res.status is sp.Status.UNREACHABLE
    assert res.status == res.status.value and f"{res.status}" == res.status.value
    import json

    res.write(tmp_path, "p")
    assert json.loads((tmp_path / "p.json").read_text())["status"] == res.status.value


def test_every_engine_status_has_a_member():
    import re
    from pathlib import Path

    rust = Path(__file__).resolve().parents[1] / "crates/safeplan/src/planning/result.rs"
    words = set(re.findall(r'Status::\w+ => "(\w+)"', rust.read_text()))
    assert words and words <= {s.value for s in sp.Status}
