"""What ``safeplan run`` reports of an episode and how the safety module measures it: the ISO
margin with the engine's effective mass (and its fallback), one rule for the skull and face,
the danger from the engine, the step timed inside the engine, the episode's animation and
report page (whole or nothing), the comparison as a report section, and episodes on a local
Ray with the answers of the local processes."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from safeplan import iso
from safeplan.online.compare import _plan
from safeplan.online.motion import scripted_motion
from safeplan.online.safety import SafetyModule, SafetySettings
from safeplan.online.separation import person_distance


@pytest.fixture(scope="module")
def handover():
    return _plan("planar_handover")


def _module(plan, settings=None, steps=120):
    sf = plan.scene_file
    stream = scripted_motion("reach", sf.scene.humans[0], seed=1, duration=steps * 0.01 + 1)
    prims, _ = stream.at(np.arange(steps) * 0.01)
    safety = SafetyModule(sf.scene, sf.cost, settings)
    safety.set_motion(prims)
    return safety, prims


# ----- the ISO margin --------------------------------------------------------------------------


def test_every_head_contact_default_is_the_one_rule():
    defaults = [
        inspect.signature(f).parameters["allow_head_contact"].default
        for f in (iso.transient_force, iso.permissible_speed, iso.margins, iso.iso_time)
    ]
    defaults += [iso.timing.DEFAULT_OPTIONS["allow_head_contact"]]
    defaults += [SafetySettings().allow_head_contact]
    assert defaults == [iso.ALLOW_HEAD_CONTACT] * len(defaults)
    head = iso.load_body_model().region("head")
    assert float(iso.permissible_speed(head, 10.0)) > 0  # held to its quasi-static force
    assert float(iso.permissible_speed(head, 10.0, allow_head_contact=False)) == 0.0


def test_the_online_head_margin_follows_the_rule(handover):
    on, _ = _module(handover)
    off, _ = _module(handover, SafetySettings(allow_head_contact=False))
    head = iso.load_body_model().region("head")
    assert on.v_max("head", 8.0) == pytest.approx(float(iso.permissible_speed(head, 8.0)))
    assert off.v_max("head", 8.0) == 0.0


def _nearest_point(prims, i, primitive, centre):
    """The nearest point of capsule ``primitive`` of frame i to ``centre`` (numpy)."""
    c = prims.capsules[i, primitive]
    a, b = c[:3], c[3:6]
    ab = b - a
    u = 0.0 if ab @ ab < 1e-18 else float(np.clip((centre - a) @ ab / (ab @ ab), 0, 1))
    return a + u * ab


def test_iso_margin_uses_the_effective_mass_at_the_nearest_ball_toward_the_person(handover):
    safety, prims = _module(handover)
    robot, core = handover.scene_file.scene.robot, safety.static.core
    body = iso.load_body_model()
    rng = np.random.default_rng(3)
    path = np.vstack(handover.paths)
    checked = 0
    for i in range(0, 120, 6):
        q = path[rng.integers(len(path))]
        d, ball, p, v_r, _, _, _, _, m_r = safety.stepper.step(list(q), i, 0.01)
        if p < 0 or p >= len(prims.capsule_regions):
            continue
        balls, links = core.link_spheres(q, safety.level)
        centre, link = np.asarray(balls)[ball, :3], int(links[ball])
        pose = robot.forward_kinematics(q)[link + 1]
        local = np.linalg.solve(pose, [*centre, 1.0])[:3]
        u = _nearest_point(prims, i, p, centre) - centre
        want = float(robot.effective_mass(q, link + 1, local, u / np.linalg.norm(u)))
        assert m_r == pytest.approx(want, rel=1e-9)
        region = prims.capsule_regions[p]
        v_max = float(iso.permissible_speed(body.region(region), want))
        assert safety.v_max(region, m_r) == pytest.approx(v_max, rel=1e-12)
        checked += 1
    assert checked >= 5


def test_iso_mode_and_missing_effective_mass_use_half_the_robot_mass(handover):
    safety, _ = _module(handover, SafetySettings(robot_mass="iso", payload=0.5))
    m = iso.iso_robot_mass(handover.scene_file.scene.robot.total_mass, 0.5)
    hand = iso.load_body_model().region("right_hand")
    want = float(iso.permissible_speed(hand, m))
    assert safety.v_max("right_hand", 123.0) == pytest.approx(want, rel=1e-12)
    effective, _ = _module(handover, SafetySettings(payload=0.5))
    assert effective.v_max("right_hand", None) == pytest.approx(want, rel=1e-12)
    assert effective.v_max("right_hand", 123.0) != pytest.approx(want)


def test_step_danger_is_the_engines_and_the_distance_numpys(handover):
    safety, prims = _module(handover)
    path = np.vstack(handover.paths)
    for i, q in zip(range(0, 120, 10), path[:: max(1, len(path) // 12)], strict=False):
        a = safety.assess(q, i, 0.01, 0.2, 0.5)
        assert a.danger == pytest.approx(safety.danger(q, prims.com[i]), rel=1e-12)
        ref = person_distance(safety.balls(q), prims.capsules[i], prims.boxes[i])
        assert a.distance == pytest.approx(ref[0], abs=1e-9)
