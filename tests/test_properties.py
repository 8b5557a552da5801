"""Property tests (hypothesis) of the invariants users rely on, through the Python API:
distance equals brute force, FK does not depend on array layout, trajectories stay within
their limits, planned paths are collision-free when checked densely.

Seeded (derandomized: the same examples on every run); the example count is a knob,
SAFEPLAN_PROPERTY_EXAMPLES (default 20; planning runs a quarter of it)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

import safeplan as sp

EXAMPLES = int(os.environ.get("SAFEPLAN_PROPERTY_EXAMPLES", "20"))
#: Largest joint step between two dense collision checks of a planned path [rad] (issue 16).
DENSE_STEP = 0.01
#: Sampling period of the dense trajectory check [s].
DENSE_PERIOD = 1e-3
#: Relative slack on the limits in the dense trajectory check.
LIMIT_SLACK = 1e-6


def _settings(examples: int, shrink: bool = True):
    phases = list(Phase) if shrink else [Phase.explicit, Phase.reuse, Phase.generate]
    return settings(
        max_examples=max(1, examples),
        phases=phases,
        derandomize=True,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow],
    )


coordinate = st.floats(-1.0, 1.0)
point = st.tuples(coordinate, coordinate, coordinate)
fraction = st.floats(0.0, 1.0)


@st.composite
def obstacle(draw):
    kind = draw(st.sampled_from(["sphere", "capsule", "box"]))
    center = draw(point)
    if kind == "sphere":
        return sp.Sphere(center, draw(st.floats(0.02, 0.3)))
    if kind == "capsule":
        d = draw(st.tuples(*[st.floats(-0.4, 0.4)] * 3))
        return sp.Capsule(center, np.add(center, d), draw(st.floats(0.02, 0.15)))
    size = draw(st.tuples(*[st.floats(0.02, 0.8)] * 3))
    rpy = draw(st.tuples(*[st.floats(-3.0, 3.0)] * 3))
    return sp.Box.from_rpy(center, size, rpy)


def _within_limits(robot, fractions) -> np.ndarray:
    lim = robot.limits
    lower = np.maximum(lim["lower"], -2 * np.pi)
    upper = np.minimum(lim["upper"], 2 * np.pi)
    f = np.asarray(fractions, dtype=float).reshape(-1, robot.dof)
    return lower + f * (upper - lower)


ROBOTS = {name: getattr(sp.robots, name)() for name in ("planar3", "puma560", "crs_a465")}
#: Moving links with URDF links merged into them, each a part an allowed contact may name.
MERGED = sp.robots.from_urdf(
    Path(__file__).parent / "data" / "merged_arm.urdf", "base", "hand", gross_joints=3
)


@_settings(EXAMPLES)
@given(
    name=st.sampled_from([*sorted(ROBOTS), "merged_arm"]),
    shapes=st.lists(obstacle(), min_size=1, max_size=3),
    fractions=st.lists(fraction, min_size=6 * 8, max_size=6 * 8),
    mask=st.lists(st.sampled_from([False, False, True]), min_size=0, max_size=3 * 11),
)
def test_distance_equals_brute_force_and_the_collision_flags_agree(name, shapes, fractions, mask):
    """Also with random links allowed to touch the obstacles, whole or in part (``mask`` over
    every (obstacle, link name) pair, a URDF robot's ``<link>`` names)."""
    robot = ROBOTS.get(name, MERGED)
    names = robot.urdf_link_names or robot.link_names
    pairs = [(f"obstacle{i}", n) for i in range(len(shapes)) for n in names]
    allowed = [p for p, m in zip(pairs, mask, strict=False) if m]
    scene = sp.Scene(robot, obstacles=shapes, allowed_contacts=allowed)
    q = _within_limits(robot, fractions[: robot.dof * 8])
    fast, slow = scene.distance(q), scene.distance_brute_force(q)
    np.testing.assert_allclose(fast.distance, slow.distance, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(fast.collision, slow.collision)


def _layouts(q: np.ndarray):
    """The same (N, dof) values in other memory layouts and dtypes."""
    yield "C order", np.ascontiguousarray(q)
    yield "Fortran order", np.asfortranarray(q)
    yield "transposed view", np.ascontiguousarray(q.T).T
    doubled = np.repeat(q, 2, axis=0)
    yield "strided rows", doubled[::2]
    wide = np.zeros((q.shape[0], 2 * q.shape[1]))
    wide[:, ::2] = q
    yield "strided columns", wide[:, ::2]
    yield "float32", q.astype(np.float32)
    yield "float16", q.astype(np.float16)


@_settings(EXAMPLES)
@given(
    name=st.sampled_from(sorted(ROBOTS)),
    rows=st.integers(2, 6),
    fractions=st.lists(fraction, min_size=6 * 6, max_size=6 * 6),
)
def test_forward_kinematics_does_not_depend_on_array_layout(name, rows, fractions):
    robot = ROBOTS[name]
    q = _within_limits(robot, fractions[: robot.dof * rows])
    for label, view in _layouts(q):
        # Low-precision dtypes are compared with their own values in float64.
        exact = np.array(view, dtype=float, order="C")
        expected = np.stack([robot.forward_kinematics(row) for row in exact])
        np.testing.assert_allclose(
            robot.forward_kinematics(view), expected, rtol=0, atol=1e-12, err_msg=label
        )
        np.testing.assert_allclose(
            robot.tool_position(view), expected[:, -1, :3, 3], rtol=0, atol=1e-12, err_msg=label
        )


@_settings(EXAMPLES)
@given(
    dof=st.integers(1, 4),
    # Subnormal coordinates are left to the test below (a known failure).
    points=st.lists(st.floats(-2.0, 2.0, allow_subnormal=False), min_size=8, max_size=24),
    velocity=st.floats(0.5, 4.0),
    acceleration=st.floats(1.0, 15.0),
    jerk=st.floats(10.0, 200.0),
    speed=st.floats(0.05, 1.0),
    tolerance=st.one_of(st.just(0.0), st.floats(0.0, 0.2)),
)
def test_trajectories_stay_within_their_limits(
    dof, points, velocity, acceleration, jerk, speed, tolerance
):
    n = len(points) // dof
    path = np.reshape(points[: n * dof], (n, dof))
    # A path that never moves (to 1e-6 rad) is refused cleanly (InputError).
    assume(np.abs(path - path[0]).max() > 1e-6)
    limits = {"max_velocity": velocity, "max_acceleration": acceleration, "max_jerk": jerk}
    settings_ = sp.TrajectorySettings(tolerance=tolerance)
    trajectory = sp.Trajectory.from_path(path, limits, speed=speed, settings=settings_)
    s = trajectory.sample(DENSE_PERIOD)
    slack = 1.0 + LIMIT_SLACK
    assert np.abs(s.qd).max() <= velocity * speed * slack
    assert np.abs(s.qdd).max() <= acceleration * speed**2 * slack
    assert np.abs(s.qddd).max() <= jerk * speed**3 * slack


def test_a_path_with_a_subnormal_joint_move_times_to_a_finite_duration():
    limits = {"max_velocity": 1.0, "max_acceleration": 1.0, "max_jerk": 10.0}
    path = np.array([[0.0, 0.0], [1.0, 5e-324]])
    trajectory = sp.Trajectory.from_path(path, limits, speed=1.0)
    assert np.isfinite(trajectory.duration)
    trajectory.sample(DENSE_PERIOD)


def _first_dense_collision(scene, path) -> np.ndarray | None:
    for a, b in zip(path[:-1], path[1:], strict=True):
        steps = max(1, int(np.ceil(np.abs(b - a).max() / DENSE_STEP)))
        q = a + np.linspace(0.0, 1.0, steps + 1)[:, None] * (b - a)
        hit = scene.distance_brute_force(q).collision
        if hit.any():
            return q[np.argmax(hit)]
    return None


@_settings(EXAMPLES // 4)
@given(
    shapes=st.lists(obstacle(), min_size=1, max_size=3),
    goal=st.tuples(coordinate, coordinate),
    start=st.lists(fraction, min_size=3, max_size=3),
)
def test_planned_paths_are_collision_free_when_checked_densely(shapes, goal, start):
    robot = ROBOTS["planar3"]
    scene = sp.Scene(robot, obstacles=shapes)
    q0 = _within_limits(robot, start)[0]
    if scene.distance_brute_force(q0).collision or scene.self_distance(q0).collision:
        return  # a start in collision (self-collision is checked by default) is refused
    result = sp.BestFirstPlanner().plan(scene, q0, [goal[0], goal[1], 0.0])
    hit = _first_dense_collision(scene, np.asarray(result.path))
    assert hit is None, f"{result.status}: the path collides at {hit}"
