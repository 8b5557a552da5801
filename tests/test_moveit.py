"""MoveIt planning scenes and motion plan requests: read, written, read back; errors name the
file and the key or object; MotionBenchMaker problems (extracted at run time) load."""

import tarfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from safeplan import moveit, robots
from safeplan.errors import SceneError
from safeplan.scene import Obstacle, Scene
from safeplan.shapes import Box, Capsule, Cylinder, Sphere, rpy_matrix

MBM = Path("/work/shared/benchmarks/motionbenchmaker")
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def _obstacles():
    return [
        Obstacle("shelf", (Box([0.5, 0.1, 0.3], [0.4, 0.2, 0.05], rpy_matrix(0.3, -0.2, 0.9)),)),
        Obstacle("can", (Cylinder([0.4, -0.3, 0.2], 0.04, 0.15, rpy_matrix(1.0, 0.4, 0.0)),)),
        Obstacle("ball", (Sphere([-0.3, 0.4, 0.5], 0.1),)),
        Obstacle("pole", (Capsule([0.0, 0.5, 0.0], [0.2, 0.5, 0.6], 0.05),)),
    ]


def test_a_scene_written_as_moveit_yaml_reads_back_to_the_same_distances(tmp_path):
    robot = robots.builtin("puma560")
    obstacles = _obstacles()
    allowed = {("link1", "link2"): True, ("link2", "link1"): True}
    moveit.write_scene(tmp_path / "s.yaml", obstacles, allowed, name="round")
    back = moveit.read_scene(tmp_path / "s.yaml")
    assert [o.name for o in back.obstacles] == [o.name for o in obstacles]
    assert back.allowed[("link1", "link2")] and not back.allowed[("link1", "link1")]
    assert isinstance(back.obstacles[1].shapes[0], Cylinder)
    assert len(back.obstacles[3].shapes) == 3  # capsule: a cylinder and two end spheres
    a, b = Scene(robot, obstacles=obstacles), Scene(robot, obstacles=back.obstacles)
    rng = np.random.default_rng(3)
    lim = robot.limits
    qs = rng.uniform(lim["lower"], lim["upper"], size=(40, robot.dof))
    # The capsule's cylinder and end balls are covered by other balls: close, not equal.
    np.testing.assert_allclose(a.distance(qs).distance, b.distance(qs).distance, atol=0.05)
    # Boxes, spheres and cylinders come back exactly (rotations to rounding).
    for k in (0, 1):
        r, r0 = back.obstacles[k].shapes[0].rotation, obstacles[k].shapes[0].rotation
        np.testing.assert_allclose(r, r0, atol=1e-12)


def test_a_request_round_trips_and_maps_joints_by_name(tmp_path):
    robot = robots.builtin("puma560")
    start, goal = np.linspace(-0.5, 0.5, 6), np.linspace(0.3, -0.2, 6)
    moveit.write_request(tmp_path / "r.yaml", robot, start, goal, group="arm")
    r = moveit.read_request(tmp_path / "r.yaml", robot)
    np.testing.assert_array_equal(r.start, start)
    np.testing.assert_array_equal(r.goal, goal)
    assert r.group == "arm"
    text = (tmp_path / "r.yaml").read_text()
    (tmp_path / "bad.yaml").write_text(text.replace(robot.joint_names[2], "elbow_joint", 1))
    with pytest.raises(SceneError, match=r"bad\.yaml.*elbow_joint"):
        moveit.read_request(tmp_path / "bad.yaml", robot)


def test_bad_moveit_input_names_the_file_and_the_object(tmp_path):
    mesh = "world:\n  collision_objects:\n    - id: mug\n      meshes: [{vertices: []}]\n"
    (tmp_path / "mesh.yaml").write_text(mesh)
    with pytest.raises(SceneError, match=r"mesh\.yaml.*mug"):
        moveit.read_scene(tmp_path / "mesh.yaml")
    cone = (
        "world:\n  collision_objects:\n    - id: funnel\n      primitives: [{type: cone, "
        "dimensions: [1, 1]}]\n      primitive_poses: [{position: [0, 0, 0]}]\n"
    )
    (tmp_path / "cone.yaml").write_text(cone)
    with pytest.raises(SceneError, match=r"cone\.yaml.*primitives\[0\]\.type.*funnel"):
        moveit.read_scene(tmp_path / "cone.yaml")
    (tmp_path / "broken.yaml").write_text("world: [\n")
    with pytest.raises(SceneError, match=r"broken\.yaml.*malformed YAML"):
        moveit.read_scene(tmp_path / "broken.yaml")
    neg = (
        "world:\n  collision_objects:\n    - id: slab\n      primitives: [{type: box, "
        "dimensions: [1, -1, 1]}]\n      primitive_poses: [{position: [0, 0, 0]}]\n"
    )
    (tmp_path / "neg.yaml").write_text(neg)
    with pytest.raises(SceneError, match=r"neg\.yaml.*slab"):
        moveit.read_scene(tmp_path / "neg.yaml")


def extract_mbm(where: Path, family: str, numbers) -> list[tuple[Path, Path]]:
    """Problems ``numbers`` of ``family``, extracted from the tarball into ``where``."""
    out = []
    with tarfile.open(MBM / "panda-table_pick-box-bookshelf_small.tar.bz2") as tar:
        for n in numbers:
            pair = []
            for kind in ("scene", "request"):
                member = tar.getmember(f"problems/{family}_panda/{kind}{n:04d}.yaml")
                tar.extract(member, where, filter="data")
                pair.append(where / member.name)
            out.append(tuple(pair))
    return out


def panda():
    return robots.from_urdf(MBM / "panda_spherized.urdf", "panda_link0", "panda_grasptarget",
                            allow_massless=True)  # fmt: skip


@pytest.mark.skipif(not MBM.is_dir(), reason="MotionBenchMaker problems not present")
def test_motionbenchmaker_problems_load_with_free_start_and_goal(tmp_path):
    robot = panda()
    for family in ("box", "table_pick", "bookshelf_small"):
        for scene_path, request_path in extract_mbm(tmp_path, family, [1, 2]):
            ms = moveit.read_scene(scene_path)
            req = moveit.read_request(request_path, robot, ignore=FINGERS)
            assert ms.obstacles and any(isinstance(s, Box) for o in ms.obstacles for s in o.shapes)
            scene = Scene(robot, obstacles=ms.obstacles)
            assert not bool(scene.distance(req.start).collision)
            if family == "box":
                # Some shelf and table goals touch our conservative covering (its finest balls
                # stand out of a box's faces): not asserted there.
                assert not bool(scene.distance(req.goal).collision)
    with pytest.raises(SceneError, match=r"request0001\.yaml.*panda_finger_joint1"):
        moveit.read_request(request_path.with_name("request0001.yaml"), robot)


SCENE_FILE = """
[robot]
urdf = "{urdf}"
base = "panda_link0"
tip = "panda_grasptarget"

[moveit]
scene = "{scene}"
request = "{request}"
ignore_joints = ["panda_finger_joint1", "panda_finger_joint2"]
"""


@pytest.mark.skipif(not MBM.is_dir(), reason="MotionBenchMaker problems not present")
def test_a_scene_file_naming_a_moveit_scene_plans_with_rrt_connect(tmp_path, capsys):
    from safeplan.cli import main
    from safeplan.scene import load_scene

    [(scene_path, request_path)] = extract_mbm(tmp_path, "box", [3])
    text = SCENE_FILE.format(
        urdf=MBM / "panda_spherized.urdf", scene=scene_path, request=request_path
    )
    (tmp_path / "p.toml").write_text(text)
    sf = load_scene(tmp_path / "p.toml")
    assert len(sf.scene.obstacles) == len(moveit.read_scene(scene_path).obstacles)
    assert sf.goals[0]["configuration"].shape == (7,)
    out = tmp_path / "out"
    assert (
        main(["plan", str(tmp_path / "p.toml"), "--planner", "rrt_connect", "--out", str(out)]) == 0
    )
    assert (out / "segment0.csv").is_file()
    (tmp_path / "twice.toml").write_text("start = [0, 0, 0, -1, 0, 1, 0]\n" + text)
    with pytest.raises(SceneError, match=r"twice\.toml.*start.*moveit\.request"):
        load_scene(tmp_path / "twice.toml")


@pytest.mark.skipif(not MBM.is_dir(), reason="MotionBenchMaker problems not present")
def test_bench_mbm_without_the_peer_runs_our_planners_only(capsys):
    from safeplan.cli import main

    argv = ["bench", "mbm", "--data", str(MBM), "--families", "box", "--problems", "1"]
    assert main([*argv, "--no-peer"]) == 0
    out = capsys.readouterr().out
    assert "safeplan RRT-Connect" in out and "no shortcuts" in out and "OMPL" not in out


def test_an_object_in_another_frame_is_read_in_the_base_frame_with_a_warning(tmp_path):
    text = (
        "world:\n  collision_objects:\n    - id: crate\n      header: {frame_id: world}\n"
        "      primitives: [{type: 2, dimensions: [0.1]}]\n"
        "      primitive_poses: [{position: [0.5, 0, 0.2]}]\n"
    )
    (tmp_path / "w.yaml").write_text(text)
    with pytest.warns(UserWarning, match=r"w\.yaml.*frame_id = 'world'.*crate"):
        scene = moveit.read_scene(tmp_path / "w.yaml")
    assert [o.name for o in scene.obstacles] == ["crate"]


#: A configuration of the spherized Panda where link 1 and link 7 (with the hand merged into
#: it) overlap and no other pair does (found by seeded sampling; clearance 0.054 m without it).
SELF_TOUCHING = [-2.91, 1.04, -0.69, -2.8, 0.28, 1.36, 0.63]

ACM_SCENE = """
world:
  collision_objects:
    - id: crate
      primitives: [{type: box, dimensions: [0.1, 0.1, 0.1]}]
      primitive_poses: [{position: [2.0, 0.0, 0.5]}]
allowed_collision_matrix:
  entry_names: [panda_link1, panda_hand, crate]
  entry_values:
    - [false, true, false]
    - [true, false, true]
    - [false, true, false]
"""


@pytest.mark.skipif(not MBM.is_dir(), reason="the spherized Panda is not present")
def test_the_allowed_collision_matrix_lets_its_link_pairs_touch(tmp_path):
    from safeplan.scene import load_scene

    (tmp_path / "acm.yaml").write_text(ACM_SCENE)
    ms = moveit.read_scene(tmp_path / "acm.yaml")
    assert ms.link_pairs == [("panda_hand", "panda_link1")]
    assert ms.contacts() == [("crate", "panda_hand")]
    plain, allowed = panda(), robots.from_urdf(
        MBM / "panda_spherized.urdf", "panda_link0", "panda_grasptarget",
        allow_massless=True, allowed_pairs=ms.link_pairs,
    )  # fmt: skip
    assert bool(Scene(plain).self_distance(SELF_TOUCHING).collision)
    assert not bool(Scene(allowed).self_distance(SELF_TOUCHING).collision)
    # A scene file naming the MoveIt scene applies the matrix the same way.
    text = f'start = {SELF_TOUCHING}\n[robot]\nurdf = "{MBM / "panda_spherized.urdf"}"\n'
    text += 'base = "panda_link0"\ntip = "panda_grasptarget"\n[moveit]\nscene = "acm.yaml"\n'
    (tmp_path / "s.toml").write_text(text)
    sf = load_scene(tmp_path / "s.toml")
    assert not bool(sf.scene.self_distance(SELF_TOUCHING).collision)
    assert sf.scene.allowed_contacts == [("crate", "panda_hand")]
    # One order allowing is not enough (the matrix must be symmetric to allow).
    (tmp_path / "half.yaml").write_text(
        ACM_SCENE.replace(
            "- [false, true, false]\n    - [true", "- [false, false, false]\n    - [true", 1
        )
    )
    assert moveit.read_scene(tmp_path / "half.yaml").link_pairs == []
    # An entry that is neither an object nor a link of the URDF names the file and the entry.
    (tmp_path / "ghost.yaml").write_text(ACM_SCENE.replace("panda_link1,", "ghost_link,"))
    (tmp_path / "g.toml").write_text(text.replace("acm.yaml", "ghost.yaml"))
    with pytest.raises(SceneError, match=r"g\.toml.*moveit\.scene.*ghost\.yaml.*ghost_link"):
        load_scene(tmp_path / "g.toml")


def _world(*objects) -> dict:
    return {"world": {"collision_objects": list(objects)}}


_BOX = {"type": "box", "dimensions": [0.1, 0.1, 0.1]}
_AT = {"position": [0, 0, 0]}
#: (file stem, scene, where the error points: the key and the object).
BAD_SCENES = [
    ("plane", _world({"id": "ground", "planes": [{"coef": [0, 0, 1, 0]}]}),
     r"collision_objects\[0\]\.planes.*ground"),
    ("mesh_key", _world({"id": "mug", "meshes": [{"vertices": []}]}),
     r"collision_objects\[0\]\.meshes.*mug"),
    ("no_pose", _world({"id": "slab", "primitives": [_BOX]}),
     r"collision_objects\[0\]\.primitive_poses.*slab"),
    ("twice", _world(*[{"id": "a", "primitives": [_BOX], "primitive_poses": [_AT]}] * 2),
     r"collision_objects\[1\]\.id.*'a'"),
    ("quaternion", _world({"id": "q", "primitives": [_BOX],
                           "primitive_poses": [{"orientation": [0, 0, 0, 0]}]}),
     r"collision_objects\[0\]\.primitive_poses\[0\]\.orientation"),
    ("cylinder", _world({"id": "can", "primitives": [{"type": "cylinder", "dimensions": [0.1]}],
                         "primitive_poses": [_AT]}),
     r"collision_objects\[0\]\.primitives\[0\]\.dimensions"),
    ("top", ["just a list"], r"file.*expected a YAML mapping"),
    ("acm_rows", {"allowed_collision_matrix": {"entry_names": ["a", "b"],
                                               "entry_values": [[True, True]]}},
     r"allowed_collision_matrix\.entry_values"),
    ("acm_value", {"allowed_collision_matrix": {"entry_names": ["a"], "entry_values": [[1]]}},
     r"allowed_collision_matrix\.entry_values\[0\]\[0\]"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "text", "where"), BAD_SCENES, ids=[b[0] for b in BAD_SCENES])
def test_a_bad_planning_scene_names_the_file_and_the_key(tmp_path, name, text, where):
    (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(text))
    with pytest.raises(SceneError, match=rf"{name}\.yaml: .*{where}"):
        moveit.read_scene(tmp_path / f"{name}.yaml")


def test_a_bad_motion_plan_request_names_the_file_and_the_key(tmp_path):
    robot = robots.builtin("puma560")
    moveit.write_request(tmp_path / "r.yaml", robot, np.zeros(6), np.zeros(6))
    good = (tmp_path / "r.yaml").read_text()
    last = robot.joint_names[-1]
    cases = {
        # An unknown joint among the goal constraints (the start's is tested above).
        "goal_joint": ("wrist_roll".join(good.rsplit(last, 1)),
                       r"goal_constraints\[0\]\.joint_constraints\.joint_name.*wrist_roll"),
        "broken": ("start_state: {joint_state: [\n", r"file.*malformed YAML at line"),
        "two_goals": (good.replace("goal_constraints:\n", "goal_constraints:\n- {}\n", 1),
                      r"goal_constraints.*exactly one"),
        "no_start": ("goal_constraints: []\n", r"start_state\.joint_state\.name.*no value"),
        "not_a_number": (good.replace("position: 0.0", "position: zero", 1),
                         r"joint_constraints\[0\]\.position"),
    }  # fmt: skip
    for name, (text, where) in cases.items():
        (tmp_path / f"{name}.yaml").write_text(text)
        with pytest.raises(SceneError, match=rf"{name}\.yaml: .*{where}"):
            moveit.read_request(tmp_path / f"{name}.yaml", robot)


def test_link_pairs_for_a_robot_not_from_a_urdf_are_warned_not_applied(tmp_path):
    from safeplan.scene import load_scene

    acm = "allowed_collision_matrix:\n  entry_names: [link1, link3]\n"
    acm += "  entry_values: [[false, true], [true, false]]\n"
    (tmp_path / "acm.yaml").write_text(acm)
    (tmp_path / "s.toml").write_text('[robot]\nbuiltin = "puma560"\n[moveit]\nscene = "acm.yaml"\n')
    with pytest.warns(UserWarning, match=r"link pairs \[\('link1', 'link3'\)\] are not applied"):
        sf = load_scene(tmp_path / "s.toml")
    assert sf.scene.core.self_pairs == Scene(robots.builtin("puma560")).core.self_pairs
