"""Power and force limiting inside S_p in the full loop (safeplan.online.executive): a
hand-over whose goal lies inside S_p of a still person completes, a person approaching fast
still gets a protective stop, and the contacts PFL admits are counted apart."""

from __future__ import annotations

import numpy as np
import pytest

from safeplan.online.compare import _plan
from safeplan.online.episode import run_episode
from safeplan.online.motion import KeypointStream, keypoints_of
from safeplan.online.safety import SafetySettings
from safeplan.online.separation import standing_distance


@pytest.fixture(scope="module")
def puma():
    return _plan("puma_person")


def _keypoints(plan, duration: float):
    person = plan.scene_file.scene.humans[0]
    t = np.arange(0.0, duration, 1 / 30)
    return t, np.repeat(keypoints_of(person)[None], len(t), 0), person.height


@pytest.fixture(scope="module")
def still_run(puma):
    t, kp, h = _keypoints(puma, 40.0)
    return run_episode(puma, KeypointStream(t, kp, height=h), "full", max_time=35.0)


def test_the_puma_handover_completes_next_to_a_still_person(puma, still_run):
    """The hand-over goal is 0.037 m from the seated person's thigh, inside S_p even at rest
    (S_h + Z_d + Z_r = 0.072 m): pure SSM never lets the robot finish; PFL does, without a
    contact and without a protective stop, and the log shows where PFL let it in."""
    s, log = still_run.summary, still_run.log
    at_rest = standing_distance(SafetySettings().separation, 0.0, 0.0)
    assert s["completed"] and s["contacts"] == 0 and s["protective_stops"] == 0
    assert log["distance"].min() < at_rest  # inside S_p at rest: only PFL allows this
    approach = (log["distance"] < at_rest) & (log["robot_speed"] > 0.01) & (log["segment"] == 0)
    assert approach.any() and log["pfl"][np.argmax(approach)] == 1  # PFL let it in
    assert s["pfl_steps"] > 0 and (log["iso_margin"][log["pfl"] > 0] > 0).all()


def test_pfl_off_is_pure_ssm_and_the_separation_executive_never_uses_it(puma):
    t, kp, h = _keypoints(puma, 25.0)
    stream = KeypointStream(t, kp, height=h)
    at_rest = standing_distance(SafetySettings().separation, 0.0, 0.0)
    off = run_episode(puma, stream, "full", settings=SafetySettings(pfl="off"), max_time=20.0)
    sep = run_episode(puma, stream, "separation", max_time=20.0)
    for ep in (off, sep):
        moving = ep.log["robot_speed"] > 0.01
        assert not ep.summary["completed"] and (ep.log["pfl"] == 0).all()
        assert ep.log["distance"][moving].min() > at_rest - 0.01


def test_a_person_approaching_fast_inside_pfl_still_gets_a_protective_stop(puma, still_run):
    """Where PFL let the robot in (inside the standing part of S_p), the person leans toward
    it at 0.5 m/s (faster than ``still_speed``): the next step is a protective stop."""
    log = still_run.log
    at_rest = standing_distance(SafetySettings().separation, 0.0, 0.0)
    inside = (log["pfl"] > 0) & (log["distance"] < at_rest) & (log["robot_speed"] > 0.01)
    assert inside.any()
    t0 = float(log["t"][np.argmax(inside)])
    t, kp, h = _keypoints(puma, 40.0)
    kp = kp.copy()
    kp[:, :, 0] -= np.clip((t - t0) * 0.5, 0.0, 0.02)[:, None]  # facing -x: toward the robot
    ep = run_episode(puma, KeypointStream(t, kp, height=h), "full", max_time=t0 + 1.0)
    after = ep.log["t"] > t0 + 0.05  # one camera frame and a control step
    assert ep.actions[int(np.argmax(after))] == "stop"
    assert ep.summary["protective_stops"] >= 1 and ep.summary["contacts_moving"] == 0


# ----- the moving contact of planar_handover, walk_past, seed 1 ------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_a_scripted_walk_never_jumps(seed):
    """The walk went from the person's place to the start of its pass in one frame (a jump
    of about 1 m, tens of m/s: no S_p covers it); now it is walked, at most ISO 13855's
    1.6 m/s."""
    from safeplan.online.motion import scripted_motion

    plan = _plan("planar_handover")
    stream = scripted_motion("walk_past", plan.scene_file.scene.humans[0], seed, 12.0)
    prims, _ = stream.at(np.arange(1200) * 0.01)
    ends = prims.capsules[:, :, :6].reshape(1200, -1, 3)
    speed = np.linalg.norm(np.diff(ends, axis=0), axis=-1).max(axis=1) / 0.01
    assert 0.5 < speed.max() <= 1.6 + 1e-6


@pytest.mark.parametrize("executive", ["separation", "full"])
def test_the_walk_that_touched_a_moving_robot_meets_it_stopped(executive):
    """planar_handover, walk_past, seed 1: main's run touched the robot while it moved (the
    jump above, straight into its path); walked, the person still meets the robot (the target
    allows a person walking into a stopped robot), but never while it moves."""
    from safeplan.online.episode import SLACK
    from safeplan.online.motion import scripted_motion

    plan = _plan("planar_handover")
    person = plan.scene_file.scene.humans[0]
    stream = scripted_motion("walk_past", person, 1, 3 * plan.nominal_duration + SLACK + 1.0)
    s = run_episode(plan, stream, executive).summary
    assert s["completed"] and s["contacts_moving"] == 0 and s["contacts_pfl"] == 0


def test_a_pfl_mode_that_does_not_exist_is_refused(puma):
    from safeplan.errors import InputError
    from safeplan.online.safety import SafetyModule

    sf = puma.scene_file
    with pytest.raises(InputError, match="pfl"):
        SafetyModule(sf.scene, sf.cost, SafetySettings(pfl="sometimes"))
