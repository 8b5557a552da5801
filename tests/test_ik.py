"""Inverse kinematics from Python: the closed form's solutions checked by Pinocchio's forward
kinematics (an independent implementation) on seeded random poses, against the numeric
solver, through the planner's backwards search, and on bad goals."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest
from test_dynamics import pinocchio_from_chain

import safeplan as sp
from safeplan import _core

N_POSES = 25
ROBOTS = ["puma560", "crs_a465"]


def _robot(name: str) -> sp.Robot:
    return getattr(sp.robots, name)()


def _random_q(robot: sp.Robot, rng: np.random.Generator) -> np.ndarray:
    lim = robot.limits
    return rng.uniform(np.maximum(lim["lower"], -np.pi), np.minimum(lim["upper"], np.pi))


def _pin_tool(model: pin.Model, data: pin.Data, q) -> pin.SE3:
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    return data.oMf[model.getFrameId("tool")].copy()


def _same(a, b, tol: float) -> bool:
    d = np.mod(np.asarray(a) - np.asarray(b), 2 * np.pi)
    return bool(np.all(np.minimum(d, 2 * np.pi - d) <= tol))


@pytest.mark.parametrize("name", ROBOTS)
def test_every_closed_form_pose_solution_reaches_the_pose_in_pinocchio(name):
    robot = _robot(name)
    model = pinocchio_from_chain(robot)
    data = model.createData()
    rng = np.random.default_rng(3)
    for _ in range(N_POSES):
        q = _random_q(robot, rng)
        goal = _pin_tool(model, data, q)
        sols = _core.ik_solutions(
            robot, list(goal.translation), robot.q_home, 6, goal.rotation.tolist(),
            method="closed_form",
        )  # fmt: skip
        assert 1 <= len(sols) <= 8
        assert any(_same(s, q, 1e-6) for s in sols), (q, sols)
        lim = robot.limits
        for s in sols:
            got = _pin_tool(model, data, s)
            assert np.linalg.norm(got.translation - goal.translation) < 1e-9
            assert np.linalg.norm(pin.log3(got.rotation.T @ goal.rotation)) < 1e-9
            assert np.all(np.asarray(s) >= np.asarray(lim["lower"]) - 1e-9)
            assert np.all(np.asarray(s) <= np.asarray(lim["upper"]) + 1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_closed_form_covers_the_numeric_solutions(name):
    robot = _robot(name)
    rng = np.random.default_rng(4)
    compared = 0
    for _ in range(8):
        q = _random_q(robot, rng)
        frames = robot.forward_kinematics(q)
        p, r = frames[-1][:3, 3].tolist(), frames[-1][:3, :3].tolist()
        closed = _core.ik_solutions(robot, p, robot.q_home, 6, r, method="closed_form")
        numeric = _core.ik_solutions(robot, p, robot.q_home, 6, r, starts=100, method="numeric")
        compared += bool(numeric)
        for n in numeric:
            assert any(_same(c, n, 1e-4) for c in closed), (n, closed)
    assert compared >= 4


def test_a_position_has_the_four_arm_branches_of_the_puma():
    puma = sp.robots.puma560()
    lim = puma.limits
    robot = puma.with_limits(
        [-np.pi] * 6, [np.pi] * 6, lim["max_velocity"], lim["max_acceleration"], lim["max_jerk"]
    )
    q = [1.2, 0.6, -0.9, 0.0, 0.0, 0.0]
    p = robot.tool_position(q).tolist()
    sols = _core.ik_solutions(robot, p, q, 3, method="closed_form")
    assert len(sols) == 4
    assert any(_same(s, q, 1e-9) for s in sols)


def test_the_backwards_search_chooses_among_the_closed_form_solutions():
    robot = sp.robots.puma560()
    person = sp.Human.seated(position=[1.1, 0.0, -0.66], facing=[-1, 0, 0])
    table = sp.Box(center=[0.45, -0.55, -0.25], size=[0.4, 0.3, 0.4])
    scene = sp.Scene(robot, humans=[person], obstacles=[table])
    start = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0]
    hand = person.hand_position("right")
    planner = sp.SafePlanner.paper()
    res = planner.plan(scene, start, hand, interactive=True, target="right_hand")
    assert res.solved
    cands = res.backwards["candidates"]
    closed = _core.ik_solutions(robot, list(map(float, hand)), start, 3, method="closed_form")
    assert len(cands) == len(closed) >= 1
    for c in cands:
        assert any(_same(c, s, 1e-9) for s in closed)
        assert np.linalg.norm(robot.tool_position(c) - hand) < 1e-9


def test_an_unreachable_goal_is_refused_by_the_reach_bound_before_any_ik():
    scene = sp.Scene(sp.robots.puma560())
    start = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0]
    planner = sp.SafePlanner()
    planner.plan(scene, start, [2.0, 0.5, 0.3], backwards=True)  # the scene's first use
    clock = time.perf_counter()
    res = planner.plan(scene, start, [2.0, 0.5, 0.3], backwards=True)
    elapsed = time.perf_counter() - clock
    assert res.status == sp.Status.UNREACHABLE
    assert res.backwards["candidates"] == [] and res.expansions == 0
    # The engine's time (~0.02 ms here) and the whole call; the numeric IK alone used to
    # take 27-36 ms, the closed form ~0.03 ms.
    assert res.nanoseconds < 2e6, res.nanoseconds
    assert elapsed < 0.02, elapsed
    assert _core.ik_solutions(scene.robot, [2.0, 0.5, 0.3], start, 3, method="numeric") == []


@pytest.mark.parametrize(
    "position,orientation,field",
    [
        ([np.nan, 0.0, 0.3], None, "goal.position"),
        ([0.3, 0.0, 0.3], [[1, 0, 0], [0, 0.5, 0], [0, 0, 1]], "goal.orientation"),
        ([0.3, 0.0, 0.3], [[1, 0, 0], [0, np.nan, 0], [0, 0, 1]], "goal.orientation"),
        ([0.3, 0.0, 0.3], [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "goal.orientation"),
    ],
)
def test_a_bad_goal_is_an_input_error_naming_it(position, orientation, field):
    robot = sp.robots.puma560()
    with pytest.raises(sp.InputError) as err:
        _core.ik_solutions(robot, position, robot.q_home, 6, orientation)
    assert err.value.field == field


def test_asking_for_a_closed_form_an_arm_lacks_is_an_input_error():
    robot = sp.robots.planar3()
    with pytest.raises(sp.InputError, match="closed form") as err:
        _core.ik_solutions(robot, [0.5, 0.2, 0.0], robot.q_home, 3, method="closed_form")
    assert err.value.field == "method"
    with pytest.raises(sp.InputError):
        _core.ik_solutions(robot, [0.5, 0.2, 0.0], robot.q_home, 3, method="fast")
