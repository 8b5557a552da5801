"""The ISO/TS 15066 body model, the permissible speed of a transient contact, and the ISO
margin along a timed path."""

from __future__ import annotations

import math

import numpy as np
import pytest

import safeplan as sp
from safeplan import iso
from safeplan.human import REGIONS

# ISO/TS 15066:2016 Tables A.2 and A.3 as given in issue 14 (F [N], k [N/mm], m_H [kg]),
# typed here independently of the data file.
ISSUE_TABLE = {
    "skull_forehead": (130, 150, 4.4),
    "face": (65, 75, 4.4),
    "neck": (150, 50, 1.2),
    "back_shoulders": (210, 35, 40),
    "chest": (140, 25, 40),
    "abdomen": (110, 10, 40),
    "pelvis": (180, 25, 40),
    "upper_arms_elbows": (150, 30, 3),
    "lower_arms_wrists": (160, 40, 2),
    "hands_fingers": (140, 75, 0.6),
    "thighs_knees": (220, 50, 75),
    "lower_legs": (130, 60, 75),
}


def test_body_model_holds_the_values_of_tables_a2_and_a3():
    body = iso.load_body_model()
    assert set(body.regions) == set(ISSUE_TABLE)
    for name, (f, k, m) in ISSUE_TABLE.items():
        r = body.regions[name]
        assert (r.force, r.spring_constant, r.mass, r.transient_factor) == (f, k, m, 2.0)
    assert "Table" in body.source and "15066" in body.source


def test_only_the_skull_and_face_allow_no_transient_contact():
    body = iso.load_body_model()
    closed = {n for n, r in body.regions.items() if not r.transient_contact}
    assert closed == {"skull_forehead", "face"}


def test_every_human_model_region_is_held_to_an_iso_region():
    body = iso.load_body_model()
    assert set(body.human_regions) == set(REGIONS)
    assert body.region("right_hand").name == "hands_fingers"
    assert body.region("torso").name == "chest"
    assert body.region("head").name == "face"


def test_permissible_speed_is_the_transient_force_over_sqrt_of_reduced_mass_times_stiffness():
    hand = iso.load_body_model().region("hands_fingers")
    m_r = 5.0
    mu = 1.0 / (1.0 / 0.6 + 1.0 / m_r)
    want = 2 * 140 / math.sqrt(mu * 75_000)  # k: 75 N/mm = 75000 N/m
    assert float(iso.permissible_speed(hand, m_r)) == pytest.approx(want, rel=1e-15)
    # An immovable robot point: mu = m_H.
    assert float(iso.permissible_speed(hand, np.inf)) == pytest.approx(280 / math.sqrt(45_000))


def test_permissible_speed_falls_as_the_robot_mass_grows():
    chest = iso.load_body_model().region("chest")
    v = iso.permissible_speed(chest, np.array([1.0, 5.0, 20.0, 100.0]))
    assert np.all(np.diff(v) < 0)


def test_the_face_allows_no_transient_contact_when_read_as_the_standard():
    face = iso.load_body_model().region("face")
    assert float(iso.permissible_speed(face, 10.0, allow_head_contact=False)) == 0.0
    mu = 1 / (1 / 4.4 + 1 / 10.0)
    assert float(iso.permissible_speed(face, 10.0, allow_head_contact=True)) == pytest.approx(
        65 / math.sqrt(mu * 75_000)
    )


def test_the_standard_robot_mass_is_half_the_moving_mass_plus_the_payload():
    assert iso.iso_robot_mass(23.45, 1.5) == pytest.approx(23.45 / 2 + 1.5)
    with pytest.raises(sp.InputError) as err:
        iso.iso_robot_mass(23.45, -1.0)
    assert err.value.field == "payload"


def test_an_unknown_region_is_an_input_error():
    with pytest.raises(sp.InputError) as err:
        iso.load_body_model().region("tail")
    assert err.value.field == "region" and "tail" in str(err.value.value)


@pytest.mark.parametrize(("value", "field"), [("0.0", "force"), ("-25.0", "spring_constant")])
def test_a_zero_or_negative_limit_in_a_body_model_file_is_an_input_error(tmp_path, value, field):
    text = iso.body_model.DEFAULT_PATH.read_text()
    line = {"force": "force = 140.0", "spring_constant": "spring_constant = 25.0"}[field]
    chest = text.index("[regions.chest]")
    at = text.index(line, chest)
    bad = text[:at] + f"{field} = {value}" + text[at + len(line) :]
    assert bad != text
    path = tmp_path / "body.toml"
    path.write_text(bad)
    with pytest.raises(sp.InputError) as err:
        iso.load_body_model(path)
    assert err.value.field == f"regions.chest.{field}"


def test_a_body_model_that_maps_a_region_to_nothing_is_an_input_error(tmp_path):
    text = iso.body_model.DEFAULT_PATH.read_text().replace('torso = "chest"', 'torso = "belly"')
    path = tmp_path / "body.toml"
    path.write_text(text)
    with pytest.raises(sp.InputError) as err:
        iso.load_body_model(path)
    assert err.value.field == "human_regions.torso"


def test_nearest_ball_finds_the_exact_gap_to_a_box_and_a_capsule():
    balls = np.array([[0.0, 0.0, 0.0, 0.05], [2.0, 0.0, 0.0, 0.05]])
    box = sp.Box([1.1, 0.0, 0.0], [0.4, 0.4, 0.4])  # faces at x = 0.9 and 1.3
    near = iso.nearest_ball(balls, [box])
    assert near.ball == 1 and near.distance == pytest.approx(0.65)
    np.testing.assert_allclose(near.direction, [-1, 0, 0])
    np.testing.assert_allclose(near.point, [1.95, 0, 0])
    capsule = sp.Capsule([0.0, 1.0, -1.0], [0.0, 1.0, 1.0], 0.1)
    near = iso.nearest_ball(balls, [capsule])
    assert near.ball == 0 and near.distance == pytest.approx(1.0 - 0.1 - 0.05)


def _scene_and_path(speed: float = 1.0):
    robot = sp.robots.puma560()
    human = sp.Human.seated([0.9, 0.0, 0.0], facing=[-1, 0, 0])
    q0 = np.array(robot.q_home)
    q1 = q0 + np.array([0.8, 0.3, -0.4, 0.2, 0.3, 0.1])
    path = np.linspace(q0, q1, 5)
    return sp.Scene(robot, [human]), sp.Trajectory.from_path(path, robot, speed=speed)


def test_margin_is_v_max_less_the_approach_speed_for_every_region():
    scene, traj = _scene_and_path()
    m = iso.margins(scene, traj)
    assert set(m.regions) == {f"person/{r}" for r in REGIONS}
    for r in m.regions.values():
        np.testing.assert_allclose(r.margin, r.v_max - np.maximum(r.approach_speed, 0.0))
        assert r.v_max.shape == m.t.shape
    assert m.min_margin == min(r.min_margin for r in m.regions.values())
    assert m.table()[0]["margin"] == m.min_margin


def test_approach_speed_is_the_rate_at_which_the_gap_closes():
    scene, traj = _scene_and_path()
    r = iso.margins(scene, traj, dt=0.002).regions["person/right_hand"]
    closing = -np.gradient(r.distance, r.t)
    same = (r.link[:-2] == r.link[2:]) & (np.abs(r.approach_speed[1:-1]) > 0.02)
    mid = np.flatnonzero(same) + 1
    assert len(mid) > 10
    np.testing.assert_allclose(r.approach_speed[mid], closing[mid], atol=0.02)


def test_robot_mass_is_the_effective_mass_at_the_nearest_point_by_default():
    scene, traj = _scene_and_path()
    m = iso.margins(scene, traj)
    r = m.regions["person/torso"]
    robot = scene.robot
    qs = traj.sample().q
    k = r.binds_at
    pose = robot.forward_kinematics(qs[k])[r.link[k] + 1]
    local = pose[:3, :3].T @ (r.point[k] - pose[:3, 3])
    want = robot.effective_mass(qs[k], int(r.link[k]) + 1, local, r.direction[k])
    assert r.robot_mass[k] == pytest.approx(float(want), rel=1e-12)
    standard = iso.margins(scene, traj, robot_mass="iso", payload=1.0)
    np.testing.assert_allclose(standard.regions["person/torso"].robot_mass, 23.45 / 2 + 1.0)


def test_a_robot_at_rest_keeps_the_whole_permissible_speed_as_margin():
    scene, traj = _scene_and_path()
    s = traj.sample()
    s.qd[:] = 0.0
    m = iso.margins(scene, s)
    for r in m.regions.values():
        np.testing.assert_array_equal(r.margin, r.v_max)


def test_slower_timing_of_the_same_path_has_a_larger_margin():
    scene, fast = _scene_and_path(1.0)
    _, slow = _scene_and_path(0.1)
    assert iso.margins(scene, slow).min_margin > iso.margins(scene, fast).min_margin


@pytest.mark.parametrize(
    ("kwargs", "error", "field"),
    [
        ({"robot_mass": "heavy"}, sp.InputError, "robot_mass"),
        ({"payload": -2.0}, sp.InputError, "payload"),
    ],
)
def test_bad_margin_options_are_errors_naming_the_field(kwargs, error, field):
    scene, traj = _scene_and_path()
    with pytest.raises(error) as err:
        iso.margins(scene, traj, **kwargs)
    assert err.value.field == field


def test_a_scene_without_people_has_no_margin():
    scene, traj = _scene_and_path()
    with pytest.raises(sp.SceneError) as err:
        iso.margins(sp.Scene(scene.robot), traj)
    assert err.value.field == "humans"


def test_distance_factor_is_one_up_to_d_min_and_zero_from_d_max():
    f = iso.distance_factor([-0.1, 0.05, 0.3, 1.0, 2.0], 0.05, 1.0)
    assert f[0] == 1.0 and f[1] == pytest.approx(1.0) and f[3] == 0.0 and f[4] == 0.0
    assert 0.0 < f[2] < 1.0


def test_iso_danger_is_the_energy_ratio_at_the_reference_speed_times_the_distance_factor():
    scene, traj = _scene_and_path()
    qs = traj.sample(0.1).q
    d = iso.iso_danger(scene, qs, reference_speed=0.5)
    k = int(np.argmax(d.value))
    label = d.region[k]
    region = iso.load_body_model().region(label.split("/")[1])
    z = np.zeros_like(qs)
    m = iso.margins(scene, sp.trajectory.Samples(np.zeros(len(qs)), qs, z, z))
    m_r = m.regions[label].robot_mass[k]
    mu = 1 / (1 / region.mass + 1 / m_r)
    e = mu * region.spring_constant * 1000 * 0.25 / region.force**2
    f = iso.distance_factor(m.regions[label].distance[k])
    assert d.value[k] == pytest.approx(e * f, rel=1e-12)
    assert all(np.all(d.value >= d.energy_ratio[r] * d.distance_factor[r]) for r in d.energy_ratio)


def test_iso_danger_vanishes_when_every_region_is_beyond_d_max():
    robot = sp.robots.puma560()
    scene = sp.Scene(robot, [sp.Human.standing([4.0, 0.0, 0.0])])
    assert iso.iso_danger(scene, robot.q_home).value[0] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"reference_speed": 0.0}, "reference_speed"),
        ({"min_distance": -1.0}, "min_distance"),
        ({"min_distance": 0.5, "max_distance": 0.2}, "max_distance"),
    ],
)
def test_bad_criterion_parameters_are_input_errors(kwargs, field):
    scene, _ = _scene_and_path()
    with pytest.raises(sp.InputError) as err:
        iso.iso_danger(scene, scene.robot.q_home, **kwargs)
    assert err.value.field == field


# -- harm-aware timing (speed_limit="iso_ts_15066") -------------------------------------------


def _iso_case(speed: float):
    scene, _ = _scene_and_path()
    robot = scene.robot
    q0 = np.array(robot.q_home)
    path = np.array([q0, q0 + [0.8, 0.3, -0.3, 0, 0.2, 0], q0 + [1.2, 0.5, -0.4, 0.3, 0.2, 0]])
    return scene, path


def test_iso_timing_keeps_every_approach_speed_within_v_max_on_dense_samples():
    scene, path = _iso_case(1.0)
    robot = scene.robot
    plain = sp.Trajectory.from_path(path, robot, speed=1.0)
    traj = sp.Trajectory.from_path(path, robot, speed=1.0, speed_limit="iso_ts_15066", scene=scene)
    assert traj.iso.bound and traj.iso.rounds >= 1
    assert iso.margins(scene, plain, dt=0.001, allow_head_contact=True).min_margin < 0
    # Ten times denser than the samples the timing checked: within 1 mm/s of v_max.
    dense = iso.margins(scene, traj, dt=iso.timing.CHECK_PERIOD / 10, allow_head_contact=True)
    assert dense.min_margin >= -1e-3
    assert traj.duration > plain.duration
    peaks = traj.peaks()
    for name, key in (("velocity", "max_velocity"), ("acceleration", "max_acceleration"),
                      ("jerk", "max_jerk")):  # fmt: skip
        assert (peaks[name] <= np.asarray(robot.limits[key]) * (1 + 1e-8)).all()
    q = traj.sample().q
    np.testing.assert_allclose(q[0], path[0], atol=1e-12)
    np.testing.assert_allclose(q[-1], path[-1], atol=1e-12)


def test_iso_timing_without_a_binding_region_is_the_unlimited_trajectory():
    scene, path = _iso_case(0.1)
    plain = sp.Trajectory.from_path(path, scene.robot, speed=0.1)
    traj = sp.Trajectory.from_path(path, scene.robot, speed=0.1, speed_limit="iso_ts_15066",
                                   scene=scene)  # fmt: skip
    assert not traj.iso.bound and traj.iso.factors is None
    np.testing.assert_array_equal(traj.knots, plain.knots)
    np.testing.assert_array_equal(traj.coefficients, plain.coefficients)


def test_metrics_show_the_iso_margin_per_region_and_where_it_binds():
    scene, path = _iso_case(1.0)
    traj = sp.Trajectory.from_path(path, scene.robot, speed=1.0, speed_limit="iso_ts_15066",
                                   scene=scene)  # fmt: skip
    m = traj.metrics()
    assert set(m.iso.regions) == {f"person/{r}" for r in REGIONS}
    table = m.iso_table()
    assert [row["margin"] for row in table] == sorted(row["margin"] for row in table)
    worst = table[0]
    assert 0 <= worst["t"] <= traj.duration and 0 <= worst["link"] < scene.robot.dof
    # Within the limit, and not far below it where it binds (the slowing is by whole steps).
    assert worst["margin"] >= -1e-9 and worst["approach_speed"] > 0.5 * worst["v_max"]
    assert sp.Trajectory.from_path(path, scene.robot).metrics().iso is None


def test_the_segment_speed_factors_slow_only_where_a_region_binds():
    scene, path = _iso_case(1.0)
    traj = sp.Trajectory.from_path(path, scene.robot, speed=1.0, speed_limit="iso_ts_15066",
                                   scene=scene)  # fmt: skip
    f = traj.iso.factors
    assert len(f) == len(traj.iso.path) - 1 and (f > 0).all() and (f <= 1).all()
    assert f.min() < 1


@pytest.mark.parametrize(
    ("kwargs", "error", "field"),
    [
        ({"speed_limit": "iso"}, sp.InputError, "speed_limit"),
        ({"speed_limit": "iso_ts_15066"}, sp.InputError, "scene"),
        ({"speed_limit": "iso_ts_15066", "scene": "empty"}, sp.SceneError, "humans"),
        (
            {"speed_limit": "iso_ts_15066", "scene": "ok", "iso_options": {"mass": 1}},
            sp.InputError,
            "iso_options",
        ),  # fmt: skip
        (
            {"speed_limit": "iso_ts_15066", "scene": "ok", "iso_options": {"robot_mass": "heavy"}},
            sp.InputError,
            "robot_mass",
        ),  # fmt: skip
    ],
)
def test_bad_speed_limit_input_is_an_error_naming_the_field(kwargs, error, field):
    scene, path = _iso_case(1.0)
    scenes = {"empty": sp.Scene(scene.robot), "ok": scene}
    if "scene" in kwargs:
        kwargs = {**kwargs, "scene": scenes[kwargs["scene"]]}
    with pytest.raises(error) as err:
        sp.Trajectory.from_path(path, scene.robot, **kwargs)
    assert err.value.field == field
    if field == "humans":
        assert "nothing to limit" in str(err.value)


def test_iso_timing_of_a_robot_without_inertials_is_a_model_error_naming_its_joint():
    rows = [
        {"a": 0.5, "alpha": 0.0, "d": 0.0, "mass": 2.0, "com": (-0.25, 0, 0)},
        {"a": 0.4, "alpha": 0.0, "d": 0.0, "mass": 0.0},
    ]
    robot = sp.robots.from_dh(rows, allow_massless=True, gross_joints=2)
    scene = sp.Scene(robot, [sp.Human.standing([0.6, 0.6, -1.0])])
    with pytest.raises(sp.ModelError) as err:
        sp.Trajectory.from_path([[0.0, 0.3], [0.8, 0.6]], robot, speed_limit="iso_ts_15066",
                                scene=scene)  # fmt: skip
    assert err.value.field == "joints[1]"


def test_iso_danger_of_a_batch_is_that_of_each_configuration():
    scene, path = _iso_case(1.0)
    qs = iso.timing.split(path, 0.2)
    batch = iso.iso_danger(scene, qs)
    one = [float(iso.iso_danger(scene, q).value[0]) for q in qs[:4]]
    np.testing.assert_allclose(batch.value[:4], one, rtol=1e-12)
