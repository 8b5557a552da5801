"""A MoveIt allowed collision matrix's link-object entries and default entries: a link allowed
to touch an object is never measured against it (the query, brute force, the planners), the
entries survive a round trip through YAML, and a bad entry is an error naming it."""

from pathlib import Path

import numpy as np
import pytest
import yaml

import safeplan as sp
from safeplan import moveit, robots
from safeplan.errors import SceneError
from safeplan.scene import Obstacle, Scene, load_scene
from safeplan.shapes import Box, Sphere

MBM = Path("/work/shared/benchmarks/motionbenchmaker")
PANDA = MBM / "panda_spherized.urdf"
needs_panda = pytest.mark.skipif(not PANDA.is_file(), reason="the spherized Panda is not present")


def _puma_wrist_box():
    """The PUMA560 and a box around its wrist centre at home, which several links reach."""
    robot = robots.builtin("puma560")
    balls, links = Scene(robot).core.link_spheres(robot.q_home, 0)
    center = balls[np.asarray(links) == 4][0, :3]
    return robot, Obstacle("box", (Box(center, [0.06, 0.06, 0.06]),))


def _touching(robot, box) -> list[str]:
    """The links that touch ``box`` at home, each measured alone (every other link allowed)."""
    names = robot.link_names
    out = []
    for name in names:
        others = [("box", n) for n in names if n != name]
        scene = Scene(robot, obstacles=[box], allowed_contacts=others)
        if bool(scene.distance(robot.q_home).collision):
            out.append(name)
    return out


def test_a_link_allowed_to_touch_a_box_is_not_in_collision_but_another_link_still_is():
    robot, box = _puma_wrist_box()
    touching = _touching(robot, box)
    assert len(touching) >= 2, touching
    home = robot.q_home
    assert bool(Scene(robot, obstacles=[box]).distance(home).collision)
    one = Scene(robot, obstacles=[box], allowed_contacts=[("box", touching[0])])
    d = one.distance(home)
    assert bool(d.collision) and robot.link_names[int(d.link)] in touching[1:]
    assert bool(one.distance_brute_force(home).collision)
    every = Scene(robot, obstacles=[box], allowed_contacts=[("box", n) for n in touching])
    assert not bool(every.distance(home).collision)
    assert not bool(every.distance_brute_force(home).collision)
    # The people and the other obstacles are still measured against the allowed links.
    ball = Obstacle("ball", (Sphere(box.shapes[0].center, 0.01),))
    both = Scene(robot, obstacles=[box, ball], allowed_contacts=every.allowed_contacts)
    assert str(both.distance(home).object) == "ball"
    assert both.with_humans([]).allowed_contacts == every.allowed_contacts


def test_brute_force_agrees_with_the_engine_under_the_mask():
    robot = robots.builtin("puma560")
    rng = np.random.default_rng(13)
    obstacles = [
        Obstacle(f"o{i}", (Box(rng.uniform(-0.6, 0.6, 3), rng.uniform(0.05, 0.4, 3)),))
        for i in range(4)
    ]
    contacts = [(o.name, n) for o in obstacles for n in robot.link_names if rng.random() < 0.4]
    scene = Scene(robot, obstacles=obstacles, allowed_contacts=contacts)
    plain = Scene(robot, obstacles=obstacles)
    lim = robot.limits
    qs = rng.uniform(lim["lower"], lim["upper"], size=(300, robot.dof))
    fast, slow = scene.distance(qs), scene.distance_brute_force(qs)
    np.testing.assert_array_equal(fast.collision, slow.collision)
    np.testing.assert_allclose(fast.distance, slow.distance, atol=1e-12)
    # The mask changes answers (else this test could not fail) and only ever raises distance.
    unmasked = plain.distance(qs)
    assert (np.asarray(fast.collision) != np.asarray(unmasked.collision)).any()
    assert (np.asarray(fast.distance) >= np.asarray(unmasked.distance)).all()
    allowed = set(contacts)
    for obj, link, hit in zip(fast.object, fast.link, fast.collision, strict=True):
        if hit:
            assert (str(obj), robot.link_names[int(link)]) not in allowed


def _grasp_problem():
    """The spherized Panda, a start and a goal where the hand is inside a small box."""
    robot = robots.from_urdf(PANDA, "panda_link0", "panda_grasptarget", allow_massless=True)
    goal = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.1, 0.8])
    start = np.array([0.0, -0.5, 0.0, -2.4, 0.0, 1.9, 0.8])
    balls, links = Scene(robot).core.link_spheres(goal, 1)
    hand = balls[np.asarray(links) == 6]
    center = hand[np.argmin(hand[:, 2]), :3]
    return robot, start, goal, Obstacle("target", (Box(center, [0.04, 0.04, 0.04]),))


# The hand and its fingers: each a URDF link of its own, merged into panda_link7, each allowed
# alone (panda_link7's own balls are still measured).
GRIPPER = ["panda_hand", "panda_leftfinger", "panda_rightfinger"]
GRASP_ACM_PAIRS = [(n, "target") for n in GRIPPER]
GRASP_ACM = {
    "entry_names": [*GRIPPER, "target"],
    "entry_values": [[False, False, False, True]] * 3 + [[True, True, True, False]],
}


@needs_panda
def test_a_plan_to_a_goal_the_gripper_touches_succeeds_when_the_matrix_allows_it(tmp_path):
    robot, start, goal, target = _grasp_problem()
    planner = sp.RRTConnectPlanner(seed=1, max_time=5.0)
    with pytest.raises(sp.InputError, match="goal configuration is in collision"):
        planner.plan(Scene(robot, obstacles=[target]), start, {"configuration": goal})
    moveit.write_scene(tmp_path / "grasp.yaml", [target])
    data = yaml.safe_load((tmp_path / "grasp.yaml").read_text())
    data["allowed_collision_matrix"] = GRASP_ACM
    (tmp_path / "grasp.yaml").write_text(yaml.safe_dump(data))
    ms = moveit.read_scene(tmp_path / "grasp.yaml")
    scene = Scene(robot, obstacles=ms.obstacles, allowed_contacts=ms.contacts(robot.link_names))
    assert scene.core.allowed_contacts == [("target", n) for n in sorted(GRIPPER)]
    result = planner.plan(scene, start, {"configuration": goal})
    assert result.status == "solved"
    np.testing.assert_allclose(result.path[-1], goal)
    # Its metrics, evaluate and the dense re-measure skip the pair too (unmasked: touching).
    assert result.min_clearance > 0.0
    ends = np.stack([start, goal])
    blind = planner.evaluate(Scene(robot, obstacles=[target]), ends, {"configuration": goal})
    seen = planner.evaluate(scene, ends, {"configuration": goal})
    assert blind["obstacle_distance"][1] == 0.0 < seen["obstacle_distance"][1]
    steps = np.linspace(0, 1, 50)[:, None]
    legs = zip(result.path[:-1], result.path[1:], strict=True)
    dense = np.concatenate([a + steps * (b - a) for a, b in legs])
    assert not np.asarray(scene.distance_brute_force(dense).collision).any()


@needs_panda
def test_allowing_the_hand_leaves_the_balls_of_the_link_it_is_merged_into_measured():
    """panda_hand, the fingers and panda_link7 are one moving link: a box at each of its
    finest balls is touched by the hand's balls alone, by link7's or a finger's, or by both;
    allowing the hand lets only its own balls pass, allowing every part lets all pass."""
    robot, _, goal, _ = _grasp_problem()
    level = Scene(robot).core.max_level
    balls, links = Scene(robot).core.link_spheres(goal, level)
    parts = ["panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"]
    hand_only, still = 0, 0
    for ball in balls[np.asarray(links) == 6]:
        box = Obstacle("box", (Box(ball[:3], [0.002, 0.002, 0.002]),))
        allow = [("box", "panda_hand")]
        scene = Scene(robot, obstacles=[box], allowed_contacts=allow)
        d, brute = scene.distance(goal), scene.distance_brute_force(goal)
        assert bool(d.collision) == bool(brute.collision)
        if bool(d.collision):
            assert int(d.link) == 6 or robot.link_names[int(d.link)] != "panda_link7"
            still += int(d.link) == 6
        else:
            hand_only += 1
        every = Scene(robot, obstacles=[box], allowed_contacts=[("box", n) for n in parts])
        d = every.distance(goal)
        assert not (bool(d.collision) and int(d.link) == 6)
        assert bool(d.collision) == bool(every.distance_brute_force(goal).collision)
    assert hand_only > 0 and still > 0, (hand_only, still)


@needs_panda
def test_a_default_entry_reaches_every_urdf_link_merged_into_a_moving_link(tmp_path):
    robot, _, goal, target = _grasp_problem()
    moveit.write_scene(tmp_path / "grasp.yaml", [target])
    data = yaml.safe_load((tmp_path / "grasp.yaml").read_text())
    data["allowed_collision_matrix"] = {
        "entry_names": [], "entry_values": [],
        "default_entry_names": ["target"], "default_entry_values": [True],
    }  # fmt: skip
    (tmp_path / "grasp.yaml").write_text(yaml.safe_dump(data))
    ms = moveit.read_scene(tmp_path / "grasp.yaml")
    contacts = ms.contacts(robot.urdf_link_names)
    assert {("target", n) for n in [*GRIPPER, "panda_link7"]} <= set(contacts)
    scene = Scene(robot, obstacles=ms.obstacles, allowed_contacts=contacts)
    assert scene.distance(goal).distance == np.inf  # nothing measured against it
    # The moving links' names alone reach only the geometry those URDF links gave.
    few = Scene(robot, obstacles=ms.obstacles, allowed_contacts=ms.contacts(robot.link_names))
    assert bool(few.distance(goal).collision)


@needs_panda
def test_a_scene_file_applies_the_matrix_and_names_a_bad_entry(tmp_path):
    robot, start, goal, target = _grasp_problem()
    moveit.write_scene(tmp_path / "grasp.yaml", [target], GRASP_ACM_PAIRS)
    moveit.write_request(tmp_path / "req.yaml", robot, start, goal)
    text = (
        f'[robot]\nurdf = "{PANDA}"\nbase = "panda_link0"\ntip = "panda_grasptarget"\n'
        '[moveit]\nscene = "grasp.yaml"\nrequest = "req.yaml"\n'
    )
    (tmp_path / "s.toml").write_text(text)
    sf = load_scene(tmp_path / "s.toml")
    assert sf.scene.allowed_contacts == [("target", n) for n in sorted(GRIPPER)]
    assert not bool(sf.scene.distance(goal).collision)
    # An entry that names no link of the robot: the file, the key and the entry.
    moveit.write_scene(tmp_path / "bad.yaml", [target], [("target", "panda_palm")])
    (tmp_path / "b.toml").write_text(text.replace("grasp.yaml", "bad.yaml"))
    with pytest.raises(SceneError, match=r"b\.toml.*moveit\.scene.*bad\.yaml.*target, panda_palm"):
        load_scene(tmp_path / "b.toml")


def test_an_unknown_object_or_link_is_an_error_naming_the_entry():
    robot, box = _puma_wrist_box()
    with pytest.raises(SceneError, match=r"allowed_contacts\[0\].*crate, link1.*no obstacle"):
        Scene(robot, obstacles=[box], allowed_contacts=[("crate", "link1")])
    with pytest.raises(SceneError, match=r"allowed_contacts\[1\].*box, gripper.*no link"):
        Scene(robot, obstacles=[box], allowed_contacts=[("box", "link1"), ("box", "gripper")])
    with pytest.raises(SceneError, match=r"allowed_contacts\[0\].*expected \(obstacle, link\)"):
        Scene(robot, obstacles=[box], allowed_contacts=["box"])


def _acm_scene(tmp_path, acm: dict) -> moveit.MoveItScene:
    ball = {"type": "sphere", "dimensions": [0.1]}
    objects = [
        {"id": n, "primitives": [ball], "primitive_poses": [{"position": [1.0, 0, 0]}]}
        for n in ("table", "cup")
    ]
    data = {"world": {"collision_objects": objects}, "allowed_collision_matrix": acm}
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(data))
    return moveit.read_scene(tmp_path / "d.yaml")


def test_default_entries_allow_what_has_no_entry_as_moveit_reads_them(tmp_path):
    acm = {
        "entry_names": ["link1", "cup"],
        "entry_values": [[False, False], [False, False]],
        "default_entry_names": ["table", "link2", "cup"],
        "default_entry_values": [True, True, False],
    }
    ms = _acm_scene(tmp_path, acm)
    # table: every link may touch it; link2: every object but the cup (whose default says no);
    # link1 and cup: their own entry says no.
    assert ms.allows("table", "link5") and ms.allows("link2", "table")
    assert not ms.allows("link2", "cup") and not ms.allows("link1", "cup")
    assert not ms.allows("link3", "cup") and not ms.allows("link3", "link4")
    links = ["link1", "link2", "link3"]
    assert ms.contacts(links) == [("table", "link1"), ("table", "link2"), ("table", "link3")]
    # link2's default lets it touch the other links the matrix names.
    assert ms.link_pairs == [("link1", "link2")]
    # A bad default entry names the key.
    with pytest.raises(SceneError, match=r"default_entry_values\[1\]"):
        _acm_scene(tmp_path, {**acm, "default_entry_values": [True, 1, False]})


def test_the_matrix_and_its_defaults_round_trip(tmp_path):
    acm = {
        "entry_names": ["panda_hand", "panda_link1", "target"],
        "entry_values": [[False, True, True], [True, False, False], [True, False, False]],
        "default_entry_names": ["table"],
        "default_entry_values": [True],
    }
    ms = _acm_scene(tmp_path, acm)
    moveit.write_scene(tmp_path / "back.yaml", ms.obstacles, ms.allowed, "back", ms.defaults)
    back = moveit.read_scene(tmp_path / "back.yaml")
    assert back.allowed == ms.allowed and back.defaults == ms.defaults
    assert back.contacts() == ms.contacts() and back.link_pairs == ms.link_pairs
    # A Scene's own allowed contacts written back read as the same contacts.
    robot, box = _puma_wrist_box()
    scene = Scene(robot, obstacles=[box], allowed_contacts=[("box", "link5"), ("box", "link6")])
    moveit.write_scene(tmp_path / "scene.yaml", scene.obstacles, scene.allowed_contacts)
    again = moveit.read_scene(tmp_path / "scene.yaml")
    assert again.contacts(robot.link_names) == scene.allowed_contacts


def test_a_builtin_robot_warns_that_link_object_entries_are_not_applied(tmp_path):
    """As its link pairs: a built-in robot's links are not the matrix's URDF names, so a
    scene file loads, warns, and applies no contact (it used to load, and must still)."""
    box = Obstacle("box", (Box([2.0, 2.0, 0.5], [0.1, 0.1, 0.1]),))
    moveit.write_scene(tmp_path / "acm.yaml", [box], [("box", "link1")])
    (tmp_path / "s.toml").write_text('[robot]\nbuiltin = "puma560"\n[moveit]\nscene = "acm.yaml"\n')
    with pytest.warns(UserWarning, match=r"link-object entries \[\('box', 'link1'\)\] are not"):
        sf = load_scene(tmp_path / "s.toml")
    assert sf.scene.allowed_contacts == []


def _contacts_file(tmp_path, robot_table: str, box, links, start='"home"', name="s.toml") -> Path:
    """A scene file with ``box`` as its one obstacle and ``links`` allowed to touch it."""
    b = box.shapes[0]
    text = (
        f"start = {start}\n{robot_table}[floor]\nenabled = false\n"
        f'[[obstacles]]\ntype = "box"\nname = "{box.name}"\n'
        f"center = {b.center.tolist()}\nsize = {b.size.tolist()}\n"
        f'[[allowed_contacts]]\nobstacle = "{box.name}"\nlinks = {list(links)!r}\n'
    ).replace("'", '"')
    (tmp_path / name).write_text(text)
    return tmp_path / name


def test_a_scene_file_allows_contacts_and_names_a_bad_obstacle_or_link(tmp_path):
    robot, box = _puma_wrist_box()
    touching = _touching(robot, box)
    table = '[robot]\nbuiltin = "puma560"\n'
    # Without the entry the start (home) is in collision; with it the file loads.
    with pytest.raises(SceneError, match="start configuration is in collision"):
        load_scene(_contacts_file(tmp_path, table, box, touching[:1]))
    sf = load_scene(_contacts_file(tmp_path, table, box, touching))
    assert sf.scene.allowed_contacts == [("box", n) for n in touching]
    assert not bool(sf.distance().collision)
    path = _contacts_file(tmp_path, table, box, touching)
    path.write_text(path.read_text().replace('obstacle = "box"', 'obstacle = "crate"'))
    with pytest.raises(SceneError, match=r"allowed_contacts\[0\]\.obstacle = 'crate': no such"):
        load_scene(path)
    with pytest.raises(SceneError, match=r"allowed_contacts\[0\]\.links\[1\] = 'gripper': no such"):
        load_scene(_contacts_file(tmp_path, table, box, [touching[0], "gripper"]))
    with pytest.raises(SceneError, match=r"allowed_contacts\[0\]\.links"):
        load_scene(_contacts_file(tmp_path, table, box, []))


@needs_panda
def test_a_scene_file_s_contacts_round_trip_through_a_moveit_scene(tmp_path):
    """The gripper allowed to touch the target at the goal, as a scene file's entries; the
    scene written as MoveIt YAML and read back by a second file's ``[moveit]`` table gives the
    same contacts, and the same start is free."""
    robot, _, goal, target = _grasp_problem()
    table = f'[robot]\nurdf = "{PANDA}"\nbase = "panda_link0"\ntip = "panda_grasptarget"\n'
    start = goal.tolist()
    with pytest.raises(SceneError, match="start configuration is in collision"):
        load_scene(_contacts_file(tmp_path, table, target, ["panda_hand"], start))
    sf = load_scene(_contacts_file(tmp_path, table, target, GRIPPER, start))
    assert sf.scene.allowed_contacts == [("target", n) for n in GRIPPER]
    moveit.write_scene(tmp_path / "back.yaml", sf.scene.obstacles, sf.scene.allowed_contacts)
    text = f'start = {start}\n{table}[moveit]\nscene = "back.yaml"\n'
    (tmp_path / "again.toml").write_text(text)
    again = load_scene(tmp_path / "again.toml")
    assert sorted(again.scene.allowed_contacts) == sorted(sf.scene.allowed_contacts)
    assert not bool(again.distance().collision)


def test_with_explicit_balls_a_merged_urdf_link_allows_its_whole_moving_link():
    """Explicit balls (``link_spheres``) replace the URDF's primitives, so the hand's share of
    the last moving link cannot be told apart: allowing the hand allows that link whole (an
    allowed grasp never reads as a collision), and brute force agrees."""
    robot = robots.from_urdf(
        Path(__file__).parent / "data" / "merged_arm.urdf", "base", "hand", gross_joints=3
    )
    q = np.zeros(robot.dof)
    last = robot.dof - 1
    spheres = {name: [[0.0, 0.0, 0.0, 0.05]] for name in robot.link_names}
    probe = Scene(robot, link_spheres=spheres)
    balls, links = probe.core.link_spheres(q, probe.core.max_level)
    centre = balls[np.asarray(links) == last][0][:3]
    box = Obstacle("box", (Box(centre, [0.01, 0.01, 0.01]),))
    assert bool(Scene(robot, obstacles=[box], link_spheres=spheres).distance(q).collision)
    scene = Scene(robot, obstacles=[box], link_spheres=spheres, allowed_contacts=[("box", "hand")])
    d, brute = scene.distance(q), scene.distance_brute_force(q)
    assert not bool(d.collision) and not bool(brute.collision)
    # Without explicit balls the hand allows only its own primitives, not l3's.
    parts = Scene(robot, obstacles=[box], allowed_contacts=[("box", "hand")])
    assert parts.core.allowed_contacts == [("box", "hand")]
