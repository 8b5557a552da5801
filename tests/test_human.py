"""The human model: regions, named points, centre of mass (de Leva 1996), builders."""

from __future__ import annotations

import numpy as np
import pytest

import safeplan as sp
from safeplan.human import COCO17, MASS_FRACTION, REGIONS


def test_a_person_has_every_body_region():
    person = sp.Human.standing(position=[0, 0, 0])
    assert tuple(person.regions) == REGIONS


def test_de_leva_segment_fractions_sum_to_the_whole_body():
    limbs = sum(v for k, v in MASS_FRACTION.items() if k not in ("head", "trunk"))
    assert MASS_FRACTION["head"] + MASS_FRACTION["trunk"] + 2 * limbs == pytest.approx(
        1.0, abs=1e-9
    )
    person = sp.Human.standing(position=[0, 0, 0], mass=80.0)
    assert sum(m for _, m, _ in person.segment_masses()) == pytest.approx(80.0)


def test_a_standing_persons_centre_of_mass_is_a_little_above_the_hips():
    person = sp.Human.standing(position=[1.0, 2.0, 0.0], height=1.75)
    # Winter (2009): the whole-body CoM of a standing adult is at about 0.55-0.57 H.
    assert 0.53 * 1.75 < person.com[2] < 0.60 * 1.75
    np.testing.assert_allclose(person.com[:2], [1.0, 2.0], atol=0.03)


def test_a_seated_person_faces_the_given_direction():
    person = sp.Human.seated(position=[1.0, 0.0, 0.0], facing=[-1.0, 0.0, 0.0])
    knee, hip = person.point("right_knee"), person.point("right_hip")
    assert knee[0] < hip[0]  # thighs point along -x
    assert person.point("right_hip")[1] > person.point("left_hip")[1]  # facing -x: right is +y


def test_a_hand_target_puts_the_hand_centre_there():
    target = [0.6, 0.3, 1.0]
    person = sp.Human.standing(position=[1.0, 0.2, 0.0], facing=[-1, 0, 0], right_hand=target)
    np.testing.assert_allclose(person.hand_position("right"), target, atol=1e-9)
    lengths = np.linalg.norm(person.point("right_elbow") - person.point("right_shoulder"))
    assert lengths == pytest.approx(0.186 * 1.75)


def test_a_hand_target_out_of_reach_is_rejected():
    with pytest.raises(sp.SceneError, match="right_hand"):
        sp.Human.standing(position=[0, 0, 0], right_hand=[3.0, 0.0, 1.0])


def test_named_points_are_usable_as_goals():
    person = sp.Human.seated(position=[0.9, 0, -0.66], facing=[-1, 0, 0])
    assert np.array_equal(person.point("right_hand"), person.hand_position("right"))
    with pytest.raises(sp.SceneError, match="tail"):
        person.point("tail")


def test_a_person_from_coco_keypoints_matches_the_person_it_came_from():
    source = sp.Human.standing(position=[0.5, -0.2, 0.0], facing=[0, 1, 0])
    kp = {n: source.point(n) for n in COCO17 if n in source.points}
    for face in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
        kp[face] = source.point("head")
    person = sp.Human.from_keypoints(kp)
    assert person.height == pytest.approx(source.height)
    np.testing.assert_allclose(person.com, source.com, atol=1e-9)
    array = np.array([kp[n] for n in COCO17])
    np.testing.assert_allclose(sp.Human.from_keypoints(array).com, source.com, atol=1e-9)


def test_keypoints_with_the_wrong_shape_are_rejected():
    with pytest.raises(sp.SceneError, match="COCO-17"):
        sp.Human.from_keypoints(np.zeros((16, 3)))


def test_the_hand_region_keeps_the_forearm_a_margin_from_the_hand_centre():
    from safeplan.human import HAND_MARGIN

    person = sp.Human.seated(position=[0.9, 0, -0.66], facing=[-1, 0, 0])
    forearm = person.regions["right_forearm"][0]
    gap = np.linalg.norm(person.hand_position("right") - forearm.b) - forearm.radius
    assert gap > HAND_MARGIN


def test_interactive_segments_leave_out_only_the_target_region():
    robot = sp.robots.puma560()
    person = sp.Human.seated(
        position=[1.15, 0.1, -0.66], facing=[-1, 0, 0], right_hand=[0.7, 0.25, 0.05]
    )
    scene = sp.Scene(robot, humans=[person])
    assert scene.excluded("right_hand") == [(0, "right_hand")]
    assert scene.excluded(("person", "right_hand")) == [(0, "right_hand")]
    assert sp.Human.target_region("right_wrist") == "right_hand"
