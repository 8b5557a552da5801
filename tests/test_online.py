"""The online half of Fig. 1 (safeplan.online): person motion as input, the jerk-limited path
follower, the safety module (engine SafetyStepper against numpy), the ISO/TS 15066 S_p,
replanning that never blocks the loop, episodes deterministic per seed, the executives'
comparison (small, seeded), the callback API with a fake driver, and ``safeplan run``."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

import safeplan as sp
from safeplan import online
from safeplan.data import scene_path
from safeplan.errors import InputError
from safeplan.human import COCO17
from safeplan.online.compare import _plan, compare, table
from safeplan.online.episode import _masks, run_episode
from safeplan.online.executive import Executive, StepInput
from safeplan.online.interfaces import FakeDriver, OnlineLoop, joint_state
from safeplan.online.motion import KeypointStream, body_primitives, keypoints_of, read_motion
from safeplan.online.replan import Replanner
from safeplan.online.safety import SafetyModule, SafetySettings
from safeplan.online.separation import SeparationSettings, person_distance, protective_distance


@pytest.fixture(scope="module")
def handover():
    return _plan("planar_handover")


def _person():
    return sp.Human.seated((1.05, 0.1, -0.66), (-1, 0, 0), right_hand=(0.55, 0.25, 0.0))


# ----- person motion ---------------------------------------------------------------------------


def test_body_primitives_are_the_regions_of_human_from_keypoints():
    person = _person()
    kp = keypoints_of(person)
    h = sp.Human.from_keypoints(kp, height=person.height)
    p = body_primitives(kp, person.height)
    for i, name in enumerate(p.capsule_regions):
        prim = h.regions[name][0]
        a, b = (prim.center, prim.center) if name == "head" else (prim.a, prim.b)
        np.testing.assert_allclose(p.capsules[0, i], [*a, *b, prim.radius], atol=1e-12)
    for i, name in enumerate(p.box_regions):
        box = h.regions[name][0]
        np.testing.assert_allclose(p.boxes[0, i, :3], box.center, atol=1e-12)
        np.testing.assert_allclose(p.boxes[0, i, 3:6] * 2, box.size, atol=1e-12)
        np.testing.assert_allclose(p.boxes[0, i, 6:].reshape(3, 3), box.rotation, atol=1e-12)
    np.testing.assert_allclose(p.com[0], h.com, atol=1e-12)


def _stream(n=10, rate=30.0):
    kp = np.repeat(keypoints_of(_person())[None], n, 0)
    return np.arange(n) / rate, kp


def test_timestamps_that_do_not_increase_are_refused():
    t, kp = _stream()
    t[4] = t[3]
    with pytest.raises(InputError, match=r"t\[4\]"):
        KeypointStream(t, kp)


def test_infinite_keypoints_are_refused_and_nan_is_missing():
    t, kp = _stream()
    bad = kp.copy()
    bad[2, 3, 0] = np.inf
    with pytest.raises(InputError):
        KeypointStream(t, bad)
    kp[2, 3] = np.nan  # one frame: filled from the frame before (within max_gap)
    s = KeypointStream(t, kp)
    assert s.usable.all()
    np.testing.assert_allclose(s.keypoints[2, 3], s.keypoints[1, 3])


def test_low_confidence_keypoints_are_held_for_max_gap_then_the_frames_are_unusable():
    t, kp = _stream(30)
    conf = np.ones((30, 17))
    conf[5:, COCO17.index("right_wrist")] = 0.1  # lost from frame 5 on
    s = KeypointStream(t, kp, conf, max_gap=0.2, stale_after=0.2)
    gap_frames = int(0.2 * 30)
    assert s.usable[: 5 + gap_frames].all() and not s.usable[5 + gap_frames + 1 :].any()
    last_good = t[np.flatnonzero(s.usable)[-1]]
    assert not s.stale(last_good + 0.19) and s.stale(last_good + 0.21)


def test_a_stream_that_stops_is_stale_after_stale_after():
    t, kp = _stream(10)
    s = KeypointStream(t, kp, stale_after=0.2)
    assert not s.stale(t[-1] + 0.1) and s.stale(t[-1] + 0.25)
    _, stale = s.at(np.array([0.0, t[-1] + 0.5]))
    assert stale.tolist() == [False, True]


def test_csv_and_json_streams_read_back(tmp_path):
    s = online.scripted_motion("reach", _person(), seed=3, duration=2.0)
    (tmp_path / "m.csv").write_text(s.to_csv_text())
    (tmp_path / "m.json").write_text(json.dumps(s.to_json_dict()))
    for name in ("m.csv", "m.json"):
        back = read_motion(tmp_path / name)
        np.testing.assert_allclose(back.t, s.t)
        np.testing.assert_allclose(back.keypoints, s.keypoints)


def test_a_csv_with_a_bad_number_names_row_and_column(tmp_path):
    s = online.scripted_motion("reach", _person(), seed=3, duration=0.2)
    lines = s.to_csv_text().splitlines()
    cells = lines[2].split(",")
    cells[1] = "abc"
    lines[2] = ",".join(cells)
    (tmp_path / "m.csv").write_text("\n".join(lines))
    with pytest.raises(InputError, match="nose_x"):
        read_motion(tmp_path / "m.csv")


@pytest.mark.parametrize("kind", online.MOTIONS)
def test_scripted_motions_are_seeded_and_move_the_person(kind):
    person = _person()
    a = online.scripted_motion(kind, person, seed=1, duration=8.0)
    b = online.scripted_motion(kind, person, seed=1, duration=8.0)
    c = online.scripted_motion(kind, person, seed=2, duration=8.0)
    np.testing.assert_array_equal(a.keypoints, b.keypoints)
    assert not np.array_equal(a.keypoints, c.keypoints)
    assert np.abs(a.keypoints - a.keypoints[0]).max() > 0.05


def test_approval_file_and_mapping(tmp_path):
    (tmp_path / "a.csv").write_text("t,approval\n0,1\n1,0\n")
    a = online.ApprovalSignal.read(tmp_path / "a.csv")
    assert a(0.5) == pytest.approx(0.5) and a(5.0) == 0.0
    (tmp_path / "b.csv").write_text("t,approval\n0,1\n1,1.5\n")
    with pytest.raises(InputError, match="approval"):
        online.ApprovalSignal.read(tmp_path / "b.csv")
    ks = [online.speed_from_approval(x) for x in np.linspace(0, 1, 11)]
    assert ks == sorted(ks) and ks[0] == 0.25 and ks[-1] == 1.0


# ----- the path follower -----------------------------------------------------------------------


def test_slowing_stopping_and_resuming_stay_within_the_joint_limits():
    robot = sp.robots.puma560()
    path = np.array(
        [[0, 0.2, -0.4, 0, 0, 0], [0.8, 0.5, -0.9, 0.3, 0, 0], [1.2, 0.2, -0.4, 0, 0.5, 0]]
    )
    f = online.PathFollower.along(path, robot)
    rng = np.random.default_rng(7)
    dt, qs, qds, qdds, targets = 0.01, [], [], [], []
    target = 1.0
    for k in range(4000):
        if k % 60 == 0:
            target = float(rng.choice([0.0, 0.2, 0.6, 1.0]))
        f.step(target, dt)
        q, qd, qdd = f.state()
        qs.append(q), qds.append(qd), qdds.append(qdd), targets.append(f.rate)
        if f.done:
            break
    assert f.done
    lim = robot.limits
    qs, qds, qdds = np.array(qs), np.array(qds), np.array(qdds)
    assert (np.abs(qds) <= np.array(lim["max_velocity"]) * 1.001).all()
    assert (np.abs(qdds) <= np.array(lim["max_acceleration"]) * 1.001).all()
    jerk = np.abs(np.diff(qdds, axis=0)) / dt
    assert (jerk <= np.array(lim["max_jerk"]) * 1.05).all()
    assert 0.0 <= min(targets) and max(targets) <= 1.0
    # positions integrate the velocities (no jump)
    assert np.abs(np.diff(qs, axis=0) - (qds[1:] + qds[:-1]) / 2 * dt).max() < 1e-3


@pytest.mark.parametrize("rate", [0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.0])
@pytest.mark.parametrize("warm", [20, 150])
def test_a_stop_lands_at_rest_within_the_stop_time(rate, warm):
    robot = sp.robots.puma560()
    f = online.PathFollower.along(np.array([[0.0] * 6, [2.5, 0.5, -0.5, 0, 0, 0]]), robot)
    for _ in range(warm):  # 20 steps: still accelerating; 150: at the rate
        f.step(rate, 0.01)
    predicted = f.stop_time()
    steps = 0
    while f.rate > 0:
        f.step(0.0, 0.01)
        steps += 1
    assert f.rate_dot == 0.0
    assert steps * 0.01 <= predicted


# ----- the safety module -----------------------------------------------------------------------


def test_protective_distance_is_the_sum_of_its_terms():
    s = SeparationSettings(human_speed_source="iso13855")
    got = protective_distance(s, robot_speed=0.5, stop_time=0.3, stop_distance=0.07)
    assert got == pytest.approx(1.6 * (0.1 + 0.3) + 0.5 * 0.1 + 0.07 + 0.0 + 0.05 + 0.01)
    m = SeparationSettings()
    assert protective_distance(m, 0.0, 0.0, 0.0, human_speed=0.0) == pytest.approx(0.1 * 0.1 + 0.06)


def test_engine_safety_step_agrees_with_numpy_and_the_danger_criterion(handover):
    sf = handover.scene_file
    stream = online.scripted_motion("reach", sf.scene.humans[0], seed=0, duration=3.0)
    prims, _ = stream.at(np.arange(200) * 0.01)
    safety = SafetyModule(sf.scene, sf.cost)
    safety.set_motion(prims)
    rng = np.random.default_rng(0)
    lo, hi = (np.array(sf.scene.robot.limits[k]) for k in ("lower", "upper"))
    for i in range(0, 200, 7):
        q = rng.uniform(lo, hi)
        d, _, p, _, _, com, i_s, danger, _ = safety.stepper.step(list(q), i, 0.01)
        ref = person_distance(safety.balls(q), prims.capsules[i], prims.boxes[i])
        assert d == pytest.approx(ref[0], abs=1e-9) and p == ref[2]
        d_cm = float(np.linalg.norm(sf.scene.robot.center_of_mass(q) - prims.com[i]))
        k = (safety.d_min * safety.d_max / (safety.d_min - safety.d_max)) ** 2  # eq. 7
        f_cm = k * (1 / d_cm - 1 / safety.d_max) ** 2 if d_cm <= safety.d_max else 0.0
        eq8 = float(sf.scene.robot.scalar_inertia(q)) / safety.i_max * f_cm
        assert danger == pytest.approx(eq8, rel=1e-9, abs=1e-12)
        assert safety.danger(q, prims.com[i]) == pytest.approx(danger, rel=1e-12)
        assert i_s == pytest.approx(float(sf.scene.robot.scalar_inertia(q)), rel=1e-9)


def test_engine_distance_never_exceeds_the_finest_balls_distance(handover):
    """The balls of a coarser level enclose the finer ones: never farther than the finest."""
    sf = handover.scene_file
    person = sf.scene.humans[0]
    prims = body_primitives(keypoints_of(person), person.height)
    safety = SafetyModule(sf.scene, sf.cost)
    safety.set_motion(prims)
    finest = safety.static.core.max_level
    for q in np.vstack(handover.paths)[::3]:
        d = safety.stepper.step(list(q), 0, 0.01)[0]
        balls = safety.static.core.link_spheres(q, finest)[0]
        assert d <= person_distance(balls, prims.capsules[0], prims.boxes[0])[0] + 1e-9


# ----- replanning ------------------------------------------------------------------------------


def test_replanning_never_blocks_the_loop(handover):
    """Steps per wall second do not depend on the planner: the same 200 steps with a planner
    that takes 2 s pending and with none, each step's wall time bounded."""
    sf = handover.scene_file
    stream = online.scripted_motion("reach", sf.scene.humans[0], seed=0, duration=4.0)
    prims, stale = stream.at(np.arange(400) * 0.01)

    def slow(start, context):
        time.sleep(2.0)
        return None

    def steps(replanner):
        safety = SafetyModule(sf.scene, sf.cost)
        safety.set_motion(prims)
        ex = Executive("full", handover.paths, sf.scene.robot, safety, None, replanner)
        if replanner is not None:
            replanner.request(0.0, handover.paths[0][0], None)
        worst, t0 = 0.0, time.perf_counter()
        for i in range(200):
            s0 = time.perf_counter()
            ex.step(StepInput(i * 0.01, i, prims.frame(i), bool(stale[i]), 1.0))
            worst = max(worst, time.perf_counter() - s0)
        return time.perf_counter() - t0, worst

    r = Replanner(slow, lockstep=False)
    with_planner, worst = steps(r)
    assert r.pending is not None  # still planning after all 200 steps
    r.close()
    without, _ = steps(None)
    assert worst < 0.1
    assert with_planner < 1.8  # 200 steps ran while the 2 s plan had not returned
    assert with_planner < 3 * without + 0.05


# ----- episodes --------------------------------------------------------------------------------


def test_episodes_are_deterministic_per_seed(handover):
    a = online.run(handover.scene_file, "walk_past", seed=4, plan=handover)
    b = online.run(handover.scene_file, "walk_past", seed=4, plan=handover)
    for k in a.log:
        np.testing.assert_array_equal(a.log[k], b.log[k])
    assert a.actions == b.actions and a.summary == b.summary


@pytest.mark.parametrize("replans", ["found", "never"])
def test_switching_paths_never_jumps_in_q_or_qd(replans):
    """puma_person, a seated person reaching, the full loop without power and force limiting
    (its handover goal is inside S_p): with the loop's replanner it switches to replanned
    paths; with a replanner that finds nothing it deviates, holds and returns. Each switch
    is a new follower from rest, and none jumps in q or qd."""
    plan = _plan("puma_person")
    robot = plan.scene_file.scene.robot
    lim = robot.limits
    stream = online.scripted_motion("reach", plan.scene_file.scene.humans[0], 0, 40.0)
    replanner = Replanner(lambda start, context: None) if replans == "never" else None
    settings = SafetySettings(pfl="off")
    ep = run_episode(plan, stream, "full", settings=settings, replanner=replanner, max_time=34.0)
    if replans == "found":
        assert ep.summary["switches"] >= 1
    else:
        assert {"deviate", "hold", "return"} <= set(ep.actions)
    q, qd = ep.log["q"], ep.log["qd"]
    assert (np.abs(np.diff(q, axis=0)) <= np.array(lim["max_velocity"]) * 0.01 * 1.01).all()
    assert (np.abs(np.diff(qd, axis=0)) <= np.array(lim["max_acceleration"]) * 0.01 * 1.01).all()


def _still(person, duration: float) -> KeypointStream:
    t = np.arange(0.0, duration, 1 / 30)
    return KeypointStream(t, np.repeat(keypoints_of(person)[None], len(t), 0), height=person.height)


def test_a_robot_at_rest_inside_sp_whose_path_ahead_moves_away_resumes(handover):
    """At the handover (~0.1 m from the forearm) with Z_d raised to 0.1 m, the robot rests
    inside S_p; a path ahead moving away resumes, one from the same start moving toward
    does not."""
    sf = handover.scene_file
    robot = sf.scene.robot
    prims, stale = _still(sf.scene.humans[0], 3.0).at(np.arange(150) * 0.01)
    settings = SafetySettings(separation=SeparationSettings(human_uncertainty=0.1))
    masks = _masks(handover, prims)
    q0 = handover.paths[1][0]
    probe = SafetyModule(sf.scene, sf.cost, settings)

    def profile(c):  # the distance along q0 -> c
        return [
            person_distance(
                probe.balls(q0 + x * (c - q0)), prims.capsules[0], prims.boxes[0], *masks(0)
            )[0]
            for x in np.linspace(0, 1, 6)
        ]

    # Steps along each joint, the longest first: the plan's hand-over posture sets how far
    # the robot may move toward the forearm without touching it.
    steps = (0.4, -0.4, 0.2, -0.2, 0.1, -0.1)
    ends = [q0 + d * np.eye(robot.dof)[j] for d in steps for j in range(robot.dof)]
    rising = [c for c in ends if (np.diff(profile(c)) > 0).all()]
    falling = [c for c in ends if (np.diff(profile(c)) < 0).all() and min(profile(c)) > 0]
    assert rising and falling  # both directions exist at the handover
    away, toward = np.vstack([q0, rising[0]]), np.vstack([q0, falling[0]])
    rates = {}
    for name, path in (("away", away), ("toward", toward)):
        safety = SafetyModule(sf.scene, sf.cost, settings)
        safety.set_motion(prims)
        ex = Executive("separation", [path], robot, safety, masks)
        outs = [ex.step(StepInput(i * 0.01, i, prims.frame(i), False, 1.0)) for i in range(150)]
        a = outs[0].assessment
        assert a.distance < a.protective and a.distance > 0  # at rest, inside S_p
        g = ex.guard(StepInput(0.0, 0, prims.frame(0), False, 1.0), a)
        assert g.approaches == (name == "toward")
        rates[name] = max(o.rate for o in outs)
    assert rates["away"] > 0.5 and rates["toward"] == 0.0


def test_a_stop_keeps_the_standing_distance_along_the_path_ahead(handover):
    """Against a person who keeps still, the guarded executives never come closer than
    the standing part of S_p (S_h + C + Z_d + Z_r at the measured speed's floor); the full
    loop without power and force limiting, which enters S_p (tests/test_online_pfl.py)."""
    from safeplan.online.separation import standing_distance

    sf = handover.scene_file
    stream = _still(sf.scene.humans[0], 30.0)
    separation = SeparationSettings(human_uncertainty=0.08)
    settings = SafetySettings(pfl="off", separation=separation)
    floor = standing_distance(settings.separation, 0.02, 0.0)
    for executive in ("separation", "full"):
        ep = run_episode(handover, stream, executive, settings=settings, max_time=25.0)
        moving = ep.log["robot_speed"] > 0.01
        assert moving.any() and ep.log["distance"][moving].min() > floor


def test_the_full_loop_finishes_an_episode_the_old_executive_did_not():
    """crs_pp, a person standing up next to it (seed 0): the old executive (S_p with the
    fastest ball's speed, deviation and return into the blocked path) did not finish; the
    guard, a deviation and replans around the person grown by S_p do, without contact."""
    plan = _plan("crs_pp")
    person = plan.scene_file.scene.humans[0]
    stream = online.scripted_motion("stand_up", person, 0, 3 * plan.nominal_duration + 11.0)
    s = run_episode(plan, stream, "full").summary
    assert s["completed"] and s["contacts"] == 0 and s["switches"] >= 1


def test_a_stream_that_stops_stops_the_robot(handover):
    sf = handover.scene_file
    s = online.scripted_motion("withdraw", sf.scene.humans[0], seed=0, duration=1.0)
    for executive in ("separation", "full"):
        ep = online.run_episode(handover, s, executive, max_time=4.0)
        late = ep.log["t"] > 1.0 + 0.2 + 0.6  # stale after 0.2 s, then a stop
        assert ep.log["stale"][late].all()
        assert (ep.log["speed_factor"][late] == 0).all()


def test_run_writes_the_log_whole(tmp_path):
    out = tmp_path / "run"
    ep = sp.run(scene_path("planar_handover"), "reach", seed=0, out=out)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["log.csv", "motion.csv", "summary.json"] + [
        f"trajectory_{k}.json" for k in range(len(ep.replanned))
    ]
    rows = (out / "log.csv").read_text().splitlines()
    assert len(rows) == ep.summary["steps"] + 1
    assert rows[0].startswith("t,q_") and "speed_factor" in rows[0] and rows[0].endswith("action")
    assert json.loads((out / "summary.json").read_text())["executive"] == "full"


def test_cli_run_and_its_bad_input(tmp_path, capsys):
    from safeplan.cli import main

    assert (
        main(
            [
                "run",
                str(scene_path("planar_handover")),
                "--motion",
                "walk_past",
                "--out",
                str(tmp_path / "r"),
            ]
        )
        == 0
    )
    (tmp_path / "bad.csv").write_text("t,nose_x\n0,1\n")
    assert (
        main(
            [
                "run",
                str(scene_path("planar_handover")),
                "--motion",
                str(tmp_path / "bad.csv"),
                "--out",
                str(tmp_path / "s"),
            ]
        )
        == 1
    )
    assert "missing columns" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_the_executives_compared_on_a_few_seeded_episodes():
    rows = compare(1, backend="serial", scenes=("planar_handover",), motions=("walk_past", "reach"))
    t = {r["executive"]: r for r in table(rows)}
    assert set(t) == set(online.EXECUTIVES) and all(r["episodes"] == 2 for r in t.values())
    assert t["open_loop"]["completed"] == 1.0  # it ignores the person
    for ex in ("separation", "full"):
        assert t[ex]["contact_moving"] == 0 and t[ex]["completed"] == 1.0


# ----- interfaces ------------------------------------------------------------------------------


def test_the_callback_loop_drives_a_fake_robot_and_stops_on_stale_poses(handover):
    sf = handover.scene_file
    robot = sf.scene.robot
    kp = keypoints_of(sf.scene.humans[0])

    class Tracker:
        def __init__(self):
            self.t = 0.0

        def latest(self):
            return (self.t, kp, np.ones(17)) if self.t < 1.0 else None  # the tracker dies at 1 s

    tracker = Tracker()
    driver = FakeDriver(robot.joint_names, handover.paths[0][0])
    safety = SafetyModule(sf.scene, sf.cost)
    ex = Executive("full", handover.paths, robot, safety)
    loop = OnlineLoop(ex, tracker, driver)
    for i in range(250):
        tracker.t = i * 0.01
        out = loop.step(i * 0.01)
    assert len(driver.sent) == 250 and driver.sent[-1]["name"] == list(robot.joint_names)
    assert out.rate == 0.0 and np.abs(driver.qd).max() == 0.0  # stale since 1.2 s: stopped
    assert max(np.abs(m["velocity"]).max() for m in driver.sent) > 0.0  # it moved before


def test_joint_state_has_the_ros_shape():
    msg = joint_state(1.25, ["a", "b"], [0.1, 0.2], [0.0, 1.0])
    assert msg["header"]["stamp"] == {"sec": 1, "nanosec": 250_000_000}
    assert set(msg) == {"header", "name", "position", "velocity", "effort"}


def test_run_into_its_own_earlier_output_replaces_it(tmp_path):
    out = tmp_path / "run"
    sp.run(scene_path("planar_handover"), "reach", seed=0, out=out)
    (out / "log.csv").write_text("old\n")
    sp.run(scene_path("planar_handover"), "reach", seed=0, out=out)
    assert (out / "log.csv").read_text().startswith("t,q_")
    (out / "notes.txt").write_text("somebody's own file\n")
    with pytest.raises(FileExistsError):
        sp.run(scene_path("planar_handover"), "reach", seed=0, out=out)


def test_a_person_with_no_boxes_or_no_capsules_steps_without_a_panic():
    from safeplan._core import SafetyStepper

    scene = sp.Scene(sp.robots.planar3(), [], [])
    stepper = SafetyStepper(scene.core, 2)
    capsules = np.tile([0.8, 0.0, 0.0, 0.8, 0.0, 0.5, 0.1], (3, 1, 1))
    for caps, boxes in (
        (capsules, np.zeros((3, 0, 15))),
        (np.zeros((3, 0, 7)), np.zeros((3, 0, 15))),
    ):
        stepper.set_motion(caps, boxes)
        d = stepper.step([0.0, 0.0, 0.0], 1, 0.01)[0]
        assert (d < 1.0) if caps.shape[1] else d == float("inf")


def test_the_loops_scenes_keep_the_floor_and_the_hierarchies():
    sf = sp.load_scene(scene_path("crs_pp"))
    moved = sf.scene.with_humans([])
    assert moved.floor == sf.scene.floor is not None
    assert moved.core.max_level == sf.scene.core.max_level and not moved.humans
    q = sf.start
    assert moved.core.floor_distance(q.tolist()) == sf.scene.core.floor_distance(q.tolist())


def test_sample_distances_are_person_distance_per_configuration(handover):
    from safeplan.online.separation import sample_distances

    sf = handover.scene_file
    prims, _ = online.scripted_motion("reach", sf.scene.humans[0], 0, 3.0).at(np.arange(3) * 0.5)
    safety = SafetyModule(sf.scene, sf.cost)
    balls = np.array([safety.balls(q) for q in np.vstack(handover.paths)])
    masks = (np.arange(len(prims.capsule_regions)) % 3 > 0, np.array([True, False]))
    for i in range(3):
        got = sample_distances(
            balls[..., :3], balls[0, :, 3], prims.capsules[i], prims.boxes[i], *masks
        )
        want = [person_distance(b, prims.capsules[i], prims.boxes[i], *masks)[0] for b in balls]
        np.testing.assert_allclose(got, want, atol=1e-9)


def test_a_person_walking_into_the_robot_meets_it_stopped():
    """puma_person, walking past (seed 1) into the robot's path ahead: moving away is no
    exception while the person moves, so the robot has stopped before the contact."""
    plan = _plan("puma_person")
    person = plan.scene_file.scene.humans[0]
    stream = online.scripted_motion("walk_past", person, 1, 3 * plan.nominal_duration + 11.0)
    s = run_episode(plan, stream, "full", max_time=8.0).summary
    assert s["contacts"] >= 1 and s["contacts_moving"] == 0
