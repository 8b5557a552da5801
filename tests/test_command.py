"""The command interpreter (Fig. 1, Sec. 2): English commands -> the segments a scene file
gives, in tests/data/commands.toml (two cups, a box, a bottle Ben holds, a table and a shelf;
Anna seated with a right hand and a lap only, Ben standing). Each phrasing is asserted
segment by segment: goal, interactive flag, target regions, action, tool orientation."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import safeplan as sp
from safeplan.cli import main
from safeplan.command import segments_equal
from safeplan.data import scene_path
from safeplan.shapes import rpy_matrix
from safeplan.task import segments_for

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def sf():
    return sp.load_scene(DATA / "commands.toml")


# Where things are, from the values written in commands.toml: the table's top is at
# z = -0.10 and its place point (0.5, -0.6); the shelf's top z = 0.0, place (-0.4, 0.5). The
# red cup grips 0.10 m above its table, the blue one 0.12 m, the bottle 0.15 m (grasp_height).
POSITIONS = {
    "red cup": [0.55, -0.55, 0.0],
    "blue cup": [0.45, -0.75, 0.02],
    "box": [0.65, -0.8, -0.05],
    "table<red": [0.5, -0.6, 0.0],
    "table<blue": [0.5, -0.6, 0.02],
    "table<bottle": [0.5, -0.6, 0.05],
    "shelf<red": [-0.4, 0.5, 0.10],
    "shelf<blue": [-0.4, 0.5, 0.12],
    "shelf<bottle": [-0.4, 0.5, 0.15],
}
REGIONS = {"right hand": ["right_hand"], "left hand": ["left_hand"],
           "lap": ["right_thigh", "left_thigh"]}  # fmt: skip
#: The blue cup is gripped from above: roll pi (commands.toml).
DOWN = rpy_matrix(np.pi, 0.0, 0.0)


def _lap(human) -> np.ndarray:
    p = human.points
    mid = np.mean([p["right_hip"], p["right_knee"], p["left_hip"], p["left_knee"]], axis=0)
    return mid + [0.0, 0.0, 0.07 * human.height / 1.75]


def expected_goal(sf, key: str):
    """The goal a key of the table below names."""
    if key == "home":
        return {"configuration": list(sf.scene.robot.q_home)}
    if key == "start":
        return {"configuration": list(sf.start)}
    if "/" in key:
        name, place = key.split("/")
        _, human = sf.scene.human(name)
        return _lap(human) if place == "lap" else human.point(place.replace(" ", "_"))
    return np.asarray(POSITIONS[key])


def check(sf, text: str, expected: list[tuple]) -> None:
    task = sp.interpret(sf, text)
    assert len(task) == len(expected), task.describe()
    for k, (seg, (key, interactive, action)) in enumerate(zip(task, expected, strict=True)):
        goal = expected_goal(sf, key)
        if isinstance(goal, dict):
            assert isinstance(seg.goal, dict), (k, seg.goal)
            assert np.allclose(seg.goal["configuration"], goal["configuration"]), k
        else:
            assert np.allclose(seg.goal, goal, atol=1e-12), (k, key, seg.goal)
        assert seg.interactive == interactive, (k, key)
        assert seg.action == action, (k, key)
        assert seg.name == f"segment{k}"
        if "/" in key:
            name, place = key.split("/")
            assert seg.target == [(name, r) for r in REGIONS[place]], (k, seg.target)
        else:
            assert seg.target is None, (k, seg.target)
        blue = key.startswith("blue") or key.endswith("<blue")
        if blue:
            assert np.allclose(seg.orientation, DOWN), k
        else:
            assert seg.orientation is None, (k, key)


GRIP_RED = ("red cup", False, "grip")
GRIP_BLUE = ("blue cup", False, "grip")
HOME = ("home", False, "none")


def give(person: str, place: str = "right hand", action: str = "release") -> tuple:
    return (f"{person}/{place}", True, action)


def put(where: str, action: str = "release") -> tuple:
    return (where, False, action)


PHRASES = [
    # pick up X: the paper's example first (Sec. 2)
    ("pick up the red cup", [GRIP_RED]),
    ("Pick up the red cup.", [GRIP_RED]),
    ("pick the red cup up", [GRIP_RED]),
    ("grab the red cup", [GRIP_RED]),
    ("take the red cup", [GRIP_RED]),
    ("lift the red cup", [GRIP_RED]),
    ("grasp the red cup", [GRIP_RED]),
    ("get the red cup", [GRIP_RED]),
    ("fetch the red cup", [GRIP_RED]),
    ("kindly collect the red cup", [GRIP_RED]),
    ("please pick up the red cup", [GRIP_RED]),
    ("could you pick up the red cup?", [GRIP_RED]),
    ("Could you please grab the red mug!", [GRIP_RED]),
    ("can you take the red cup", [GRIP_RED]),
    ("would you lift the red cup, please", [GRIP_RED]),
    ("I want you to pick up the red cup", [GRIP_RED]),
    ("I'd like you to pick up the red cup", [GRIP_RED]),
    ("PICK UP THE RED CUP", [GRIP_RED]),
    ("Robot, please pick up the red cup", [GRIP_RED]),
    ("pick up a red cup", [GRIP_RED]),
    ("pick up the mug", [GRIP_RED]),
    ("pick up the blue cup", [GRIP_BLUE]),
    ("pick up the small cup", [GRIP_BLUE]),
    ("pick up the small blue cup", [GRIP_BLUE]),
    ("pick up the blue small cup", [GRIP_BLUE]),
    # put / place / set X on Y
    ("put the red cup on the table", [GRIP_RED, put("table<red")]),
    ("place the red cup on the table", [GRIP_RED, put("table<red")]),
    ("set the red cup on the shelf", [GRIP_RED, put("shelf<red")]),
    ("put the red cup down on the shelf", [GRIP_RED, put("shelf<red")]),
    ("put down the red cup on the table", [GRIP_RED, put("table<red")]),
    ("put the red cup onto the shelf", [GRIP_RED, put("shelf<red")]),
    ("place the red cup on top of the shelf", [GRIP_RED, put("shelf<red")]),
    ("lay the blue cup on the table", [GRIP_BLUE, put("table<blue")]),
    ("leave the small cup on the shelf", [GRIP_BLUE, put("shelf<blue")]),
    ("pick up the red cup and put it on the shelf", [GRIP_RED, put("shelf<red")]),
    ("pick up the red cup then put it on the shelf", [GRIP_RED, put("shelf<red")]),
    ("pick up the red cup, then place it on the table", [GRIP_RED, put("table<red")]),
    ("pick up the red cup and then set it onto the shelf", [GRIP_RED, put("shelf<red")]),
    ("grab the red cup; put it on the shelf.", [GRIP_RED, put("shelf<red")]),
    ("pick up the red cup, put it back", [GRIP_RED, put("red cup")]),
    ("move the red cup to the shelf", [GRIP_RED, put("shelf<red")]),
    ("take the red cup to the shelf", [GRIP_RED, put("shelf<red")]),
    ("bring the blue cup to the shelf", [GRIP_BLUE, put("shelf<blue")]),
    ("return the red cup to the table", [GRIP_RED, put("table<red")]),
    ("put the blue cup on the shelf then put it back",
     [GRIP_BLUE, put("shelf<blue"), put("shelf<blue", "grip"), put("blue cup")]),
    ("put the red cup on the table and go home", [GRIP_RED, put("table<red"), HOME]),
    ("put the red cup on the shelf, then pick it up",
     [GRIP_RED, put("shelf<red"), put("shelf<red", "grip")]),
    # hand / give / pass X to P; give P X
    ("hand the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("give the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("pass the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("bring the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("deliver the red cup to anna", [GRIP_RED, give("Anna")]),
    ("offer the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("give Anna the red cup", [GRIP_RED, give("Anna")]),
    ("hand Anna the red cup", [GRIP_RED, give("Anna")]),
    ("pass anna the red cup", [GRIP_RED, give("Anna")]),
    ("hand the red cup over to Anna", [GRIP_RED, give("Anna")]),
    ("hand the red cup to Anna's right hand", [GRIP_RED, give("Anna")]),
    ("give the red cup to the right hand of Anna", [GRIP_RED, give("Anna")]),
    ("hand the red cup to Anna\u2019s hand", [GRIP_RED, give("Anna")]),
    ("put the red cup in Anna's lap", [GRIP_RED, give("Anna", "lap")]),
    ("place the red cup on Anna's lap", [GRIP_RED, give("Anna", "lap")]),
    ("put the red cup into Anna's right hand", [GRIP_RED, give("Anna")]),
    ("pick up the red cup and hand it to Anna", [GRIP_RED, give("Anna")]),
    ("pick up the red cup, then give it to Anna", [GRIP_RED, give("Anna")]),
    ("hand the small blue cup to Ben", [GRIP_BLUE, give("Ben")]),
    ("give the blue cup to Ben's left hand", [GRIP_BLUE, give("Ben", "left hand")]),
    ("give Ben the red cup", [GRIP_RED, give("Ben")]),
    ("move the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("take the red cup to Anna", [GRIP_RED, give("Anna")]),
    ("hand the red cup to Anna then go home", [GRIP_RED, give("Anna"), HOME]),
    ("hand the red cup to Anna and go home", [GRIP_RED, give("Anna"), HOME]),
    ("hand the red cup to Anna, and then return", [GRIP_RED, give("Anna"), HOME]),
    ("give the red cup to Anna then retract", [GRIP_RED, give("Anna"), put("red cup", "none")]),
    ("give the red cup to Anna then reach to her lap",
     [GRIP_RED, give("Anna"), give("Anna", "lap", "none")]),
    # take X from P
    ("take the bottle from Ben", [give("Ben", action="grip")]),
    ("get the bottle from Ben", [give("Ben", action="grip")]),
    ("receive the bottle from Ben", [give("Ben", action="grip")]),
    ("accept the bottle from Ben", [give("Ben", action="grip")]),
    ("take the bottle from Ben's right hand", [give("Ben", action="grip")]),
    ("take the bottle from Ben's hand", [give("Ben", action="grip")]),
    ("grab the bottle from Ben", [give("Ben", action="grip")]),
    ("take the bottle from the right hand of Ben", [give("Ben", action="grip")]),
    ("please take the bottle from Ben and put it on the table",
     [give("Ben", action="grip"), put("table<bottle")]),
    ("take the bottle from Ben and hand it to Anna",
     [give("Ben", action="grip"), give("Anna")]),
    ("take the bottle from Ben then give it to Anna's lap",
     [give("Ben", action="grip"), give("Anna", "lap")]),
    ("take the bottle from Ben, then put it on the shelf and go home",
     [give("Ben", action="grip"), put("shelf<bottle"), HOME]),
    ("give the red cup to Anna then take it from Anna",
     [GRIP_RED, give("Anna"), give("Anna", action="grip")]),
    ("give the red cup to Anna, take it from her, put it back",
     [GRIP_RED, give("Anna"), give("Anna", action="grip"), put("red cup")]),
    ("put the red cup in Anna's lap then take it from her",
     [GRIP_RED, give("Anna", "lap"), give("Anna", "lap", "grip")]),
    # reach to P's hand, then retract
    ("reach to Anna's hand", [give("Anna", action="none")]),
    ("reach for Anna's right hand", [give("Anna", action="none")]),
    ("reach out to Anna", [give("Anna", action="none")]),
    ("reach towards Ben's left hand", [give("Ben", "left hand", "none")]),
    ("move to Anna's hand", [give("Anna", action="none")]),
    ("go to Anna's right hand", [give("Anna", action="none")]),
    ("approach Ben", [give("Ben", action="none")]),
    ("reach to Anna's hand then retract", [give("Anna", action="none"), put("start", "none")]),
    ("reach to Anna's hand and back off", [give("Anna", action="none"), put("start", "none")]),
    ("reach for Ben's left hand, then withdraw",
     [give("Ben", "left hand", "none"), put("start", "none")]),
    ("reach to Anna's lap then pull back", [give("Anna", "lap", "none"), put("start", "none")]),
    ("reach to Anna's hand then move away", [give("Anna", action="none"), put("start", "none")]),
    ("pick up the red cup, reach to Anna's hand, retract",
     [GRIP_RED, give("Anna", action="none"), put("red cup", "none")]),
    ("go to the red cup", [put("red cup", "none")]),
    ("move to the box", [put("box", "none")]),
    # go home, sequences
    ("go home", [HOME]),
    ("return", [HOME]),
    ("return home", [HOME]),
    ("go back home", [HOME]),
    ("come back", [HOME]),
    ("home", [HOME]),
    ("go to the home position", [HOME]),
    ("return to the home pose", [HOME]),
    ("park", [HOME]),
    ("move home", [HOME]),
    ("go back to the start", [put("start", "none")]),
    ("pick up the red cup then go home", [GRIP_RED, HOME]),
    ("pick up the red cup. Go home.", [GRIP_RED, HOME]),
    ("first pick up the red cup, next put it on the shelf, finally go home",
     [GRIP_RED, put("shelf<red"), HOME]),
    ("pick up the red cup; after that put it on the table", [GRIP_RED, put("table<red")]),
    ("grab the red cup and then return to the home position", [GRIP_RED, HOME]),
    ("pick up the red cup thanks", [GRIP_RED]),
]  # fmt: skip


def test_there_are_at_least_a_hundred_phrasings():
    assert len(PHRASES) >= 100
    assert len({p for p, _ in PHRASES}) == len(PHRASES)


@pytest.mark.parametrize(("text", "expected"), PHRASES, ids=[p for p, _ in PHRASES])
def test_phrasing_gives_the_segments(sf, text, expected):
    check(sf, text, expected)


ERRORS = [
    ("pick up the cupp", "object", "no object 'cupp'; did you mean 'cup'?"),
    ("pick up the cup", "object", "two cups: red cup, small blue cup; which one?"),
    ("pick up the green cup", "object",
     "no green cup in this scene; the cups: red cup, small blue cup"),
    ("pick up the spoon", "object", "no object 'spoon' in this scene; objects: red cup, "
     "small blue cup, box, bottle, table, shelf"),
    ("lift the box", "object", "the box is not graspable"),
    ("pick up the table", "object", "the table is not graspable"),
    ("put the shelf on the table", "object", "the shelf is not graspable"),
    ("pick up Anna", "object", "Anna is a person, not an object"),
    ("pick up the red cup then hand it to Anna's left hand", "place",
     "Anna has no left hand in this scene"),
    ("put the red cup in Ben's lap", "place", "Ben has no lap in this scene (not seated)"),
    ("give the red cup to Anna's elbow", "place",
     "no place 'elbow' of Anna; known: right hand, lap"),
    ("give the red cup to Anna's rihgt hand", "place",
     "no place 'rihgt hand' of Anna; did you mean 'right hand'?"),
    ("give the red cup to Ana", "person", "no person 'ana'; did you mean 'Anna'?"),
    ("give Ana the red cup", "person", "no person 'ana'; did you mean 'Anna'?"),
    ("give the red cup to Carl", "person", "no person 'carl' in this scene; people: Anna, Ben"),
    ("hand the red cup to her", "person", "which person? two people here: Anna, Ben"),
    ("hand the red cup to the shelf's hand", "person", "the shelf is not a person"),
    ("hand it to Anna", "object", "'it': nothing is held or named before it; name the object"),
    ("pick up the red cup then pick up the blue cup", "object",
     "already holding the red cup: put it down or hand it over first"),
    ("pick up the red cup then pick it up", "object", "already holding the red cup"),
    ("pick up the red cup then take the bottle from Ben", "object",
     "already holding the red cup: put it down or hand it over first"),
    ("pick up the red cup then put the blue cup on the table", "object",
     "holding the red cup, not the small blue cup: put it down first"),
    ("give the bottle to Anna", "object", "Ben holds the bottle: say 'take the bottle from Ben'"),
    ("take the red cup from Ben", "object", "the red cup is on the table, not with Ben"),
    ("take the bottle from Anna", "object", "the bottle is with Ben, not Anna"),
    ("take the bottle from Ben's left hand", "place",
     "Ben holds the bottle in the right hand, not the left hand"),
    ("put the red cup on the box", "object",
     "the box is not a surface to put things on; surfaces: table, shelf"),
    ("put the red cup on itself", "object", "cannot put the red cup on itself"),
    ("put the red cup on the red cup", "object", "cannot put the red cup on itself"),
    ("put the red cup", "object", "put the red cup where? say on what: table, shelf"),
    ("move to the table", "object",
     "the table has no position to move to; say 'put ... on the table'"),
    ("fly to the moon", "verb", "unknown verb 'fly'"),
    ("dance", "verb", "unknown verb 'dance'; commands start with pick up, put, hand, take"),
    ("pik up the red cup", "verb", "unknown verb 'pik'; did you mean 'pick'?"),
    ("retract", "command", "'retract': from where? nothing has been done yet"),
    ("reach to Anna's hand then retract then retract", "command", "already retracted"),
    ("pick up the red cup and the blue cup", "object", "'red cup and blue cup': one object at "
     "a time"),
    ("", "command", "nothing to do: the command has no action"),
    ("please.", "command", "nothing to do: the command has no action"),
    ("go to", "command", "'go to': where to?"),
    ("give the red cup", "person", "'give red cup': to whom? say 'to' and a person"),
    ("take the bottle from", "person", "'take bottle from': from whom?"),
    ("pick up", "object", "'pick up': which object?"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "field", "message"), ERRORS, ids=[e[0] for e in ERRORS])
def test_bad_command_is_refused_naming_the_word(sf, text, field, message):
    with pytest.raises(sp.CommandError) as info:
        sp.interpret(sf, text)
    assert str(info.value).startswith(message), str(info.value)
    assert info.value.field == field
    assert info.value.value is not None
    assert isinstance(info.value, sp.InputError)


def test_the_task_is_told_in_words_numbered_as_plan_numbers_segments(sf):
    task = sp.interpret(sf, "hand the red cup to Anna, then go home")
    assert task.describe() == (
        "segment0: move to red cup (grip)\n"
        "segment1: move to Anna's right hand (interactive, release)\n"
        "segment2: home (leaving Anna's right hand)"
    )
    assert task.held is None
    assert sp.interpret(sf, "take the bottle from Ben").held.label == "bottle"


def test_the_lap_is_above_the_thighs_between_hips_and_knees(sf):
    _, anna = sf.scene.human("Anna")
    lap = sp.interpret(sf, "reach to Anna's lap")[0].goal
    p = anna.points
    assert lap[2] > max(p["right_hip"][2], p["right_knee"][2])
    xs = sorted([p["right_hip"][0], p["right_knee"][0]])
    assert xs[0] < lap[0] < xs[1]


def test_the_pp_command_is_the_scene_files_task():
    """Sec. 6's PP task said as a command (the demo's section) is crs_pp.toml's task."""
    pp = sp.load_scene(scene_path("crs_pp"))
    from safeplan.cli.demo import PP_COMMAND

    task = sp.interpret(pp, PP_COMMAND)
    assert segments_equal(task.segments, segments_for(pp))
    assert not segments_equal(sp.interpret(pp, "pick up the cup").segments, segments_for(pp))


def test_the_demo_section_states_that_its_segments_are_the_files():
    from safeplan.cli import demo

    setup = demo.load_setup("crs_pp", "crs_PP")
    plan = demo.Plan("PP-S", setup, "safe", "product", "solved", [])
    doc, claims = demo.command_section({"PP-S": plan})
    assert doc["same_as_file"] and claims[0]["matches?"] == "yes"
    assert [r["action"] for r in doc["segments"]] == ["grip", "release", "none"]


def test_segments_equal_sees_every_field():
    a = sp.Segment(goal=np.array([0.1, 0.2, 0.3]), action="grip")
    assert segments_equal([a], [sp.Segment(goal=np.array([0.1, 0.2, 0.3]), action="grip")])
    for b in (
        sp.Segment(goal=np.array([0.1, 0.2, 0.31]), action="grip"),
        sp.Segment(goal=np.array([0.1, 0.2, 0.3]), action="release"),
        sp.Segment(goal=np.array([0.1, 0.2, 0.3]), action="grip", interactive=True),
        sp.Segment(goal=np.array([0.1, 0.2, 0.3]), action="grip", orientation=np.eye(3)),
        sp.Segment(goal={"configuration": [0.1, 0.2, 0.3]}, action="grip"),
    ):
        assert not segments_equal([a], [b])
    assert not segments_equal([a], [a, a])


# ----- from Python --------------------------------------------------------------------------


def _python_scene(**kw):
    anna = sp.Human.seated([1.05, 0.1, -0.66], [-1.0, 0.0, 0.0], name="Anna")
    table = ("table", sp.Box([0.55, -0.65, -0.38], [0.6, 0.6, 0.56]))
    objects = kw.pop("objects", [
        sp.Thing("cup", colour="red", position=[0.55, -0.55, 0.0], on="table"),
        sp.Thing("table", obstacle="table", support=sp.Support(place=(0.5, -0.6))),
    ])  # fmt: skip
    return sp.Scene(sp.robots.puma560(), [anna], [table], objects=objects, **kw)


def test_a_scene_built_in_python_takes_commands():
    scene = _python_scene()
    task = sp.interpret(scene, "put the red cup on the table then hand it to Anna")
    assert [s.action for s in task] == ["grip", "release", "grip", "release"]
    assert np.allclose(task[1].goal, [0.5, -0.6, 0.0])
    assert np.allclose(task[2].goal, [0.5, -0.6, 0.0])
    assert task[3].target == [("Anna", "right_hand")]


def test_people_places_from_python_restrict_what_a_command_may_name():
    places = sp.PersonPlaces({"left hand": sp.Place("left_hand")})
    scene = _python_scene(people={"Anna": places})
    assert sp.interpret(scene, "hand the cup to Anna")[1].target == [("Anna", "left_hand")]
    with pytest.raises(sp.CommandError, match="Anna has no right hand in this scene"):
        sp.interpret(scene, "hand the cup to Anna's right hand")


@pytest.mark.parametrize(
    ("objects", "field", "reason"),
    [
        ([sp.Thing("cup", position=[0, 0, 0]), sp.Thing("cup", position=[0, 0, 0])], "objects",
         "two objects with the same words"),
        ([sp.Thing("cup", position=[0, 0, 0], on="floor")], "objects[0].on", "no such support"),
        ([sp.Thing("lamp", obstacle="lamp")], "objects[0].obstacle", "no such obstacle"),
        ([sp.Thing("cup", held_by="Ben")], "objects[0].held_by", "no such person"),
        ([sp.Thing("cup", graspable=True)], "objects[0].position", "needs a grasp position"),
        ([sp.Thing("shelf", support=sp.Support(top=0.1))], "objects[0].support", "needs top"),
    ],
)  # fmt: skip
def test_objects_that_do_not_fit_the_scene_are_refused(objects, field, reason):
    with pytest.raises(sp.SceneError, match=reason) as info:
        _python_scene(objects=objects)
    assert info.value.field == field


def test_a_name_of_several_words_answers_to_its_last_word_and_a_first_name():
    anna = sp.Human.seated([1.05, 0.1, -0.66], [-1.0, 0.0, 0.0], name="Anna Lee")
    bottle = sp.Thing("water bottle", colour="green", position=[0.5, 0.0, 0.0])
    scene = sp.Scene(sp.robots.puma560(), [anna], objects=[bottle])
    for text in ("hand the bottle to Anna", "give Anna Lee the green water bottle",
                 "pass the water bottle to anna lee's right hand"):  # fmt: skip
        task = sp.interpret(scene, text)
        assert np.allclose(task[0].goal, bottle.position) and task[0].action == "grip", text
        assert task[1].target == [("Anna Lee", "right_hand")], text
    with pytest.raises(sp.CommandError, match="no red bottle in this scene; the water bottles"):
        sp.interpret(scene, "pick up the red bottle")


def test_a_scene_without_people_or_objects_still_goes_home_and_says_what_is_missing():
    scene = sp.Scene(sp.robots.puma560())
    assert sp.interpret(scene, "go home")[0].goal == {
        "configuration": list(sp.robots.puma560().q_home)
    }
    with pytest.raises(sp.CommandError, match="there are no people in this scene"):
        sp.interpret(scene, "reach to the person's hand")
    with pytest.raises(sp.CommandError, match="no object 'cup' in this scene; objects: none"):
        sp.interpret(scene, "pick up the cup")


# ----- from scene files -----------------------------------------------------------------------


def _scene_file(tmp_path, extra: str, humans: str = "") -> Path:
    text = (DATA / "command_planar.toml").read_text()
    text = text.replace("height = 1.75\n", "height = 1.75\n" + humans)
    path = tmp_path / "s.toml"
    path.write_text(text + extra)
    return path


@pytest.mark.parametrize(
    ("extra", "humans", "key"),
    [
        ('[[objects]]\nname = "cup"\ncolur = "red"\n', "", "objects[2].colur"),
        ('[[objects]]\nname = "cup"\non = "desk"\nposition = [0, 0, 0]\n', "", "objects[2].on"),
        ('[[objects]]\nname = "red cup!"\n', "", "objects[2].name"),
        ("", 'places = { hand = { point = "nose" } }\n', "humans[0].places.hand.point"),
        ("", 'places = { hand = { point = "right_hand", region = ["x"] } }\n',
         "humans[0].places.hand.region"),
        ("", 'handover = "lap"\nplaces = { hand = { point = "left_hand" } }\n',
         "humans[0].handover"),
    ],
)  # fmt: skip
def test_scene_file_objects_and_places_are_checked_naming_the_key(tmp_path, extra, humans, key):
    with pytest.raises(sp.SceneError) as info:
        sp.load_scene(_scene_file(tmp_path, extra, humans))
    assert info.value.field == key, str(info.value)
    assert key in str(info.value)


def test_a_scene_file_s_task_and_the_command_for_it_agree():
    planar = sp.load_scene(DATA / "command_planar.toml")
    task = sp.interpret(planar, "take the ball from the person and put it on the shelf")
    assert segments_equal(task.segments, segments_for(sp.load_scene(scene_path("planar_handover"))))


# ----- safeplan do -------------------------------------------------------------------------------


def test_do_plans_the_command_and_writes_what_plan_writes(tmp_path, capsys):
    said, filed = tmp_path / "do", tmp_path / "plan"
    command = "Please take the ball from the person and put it on the shelf."
    assert main(["do", str(DATA / "command_planar.toml"), command, "--out", str(said)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("segment0: move to the person's right hand (interactive, grip)\n")
    assert main(["plan", str(scene_path("planar_handover")), "--out", str(filed)]) == 0
    assert sorted(p.name for p in said.iterdir()) == sorted(p.name for p in filed.iterdir())
    assert (said / "task.csv").read_text() == (filed / "task.csv").read_text()
    assert '"command": "Please take the ball' in (said / "task.json").read_text()


def test_do_refuses_an_unknown_word_in_one_line_with_status_1(tmp_path, capsys):
    scene = str(DATA / "command_planar.toml")
    assert main(["do", scene, "take the bal from the person", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["safeplan do: error: no object 'bal'; did you mean 'ball'?"]
    assert not (tmp_path / "o").exists()


def test_do_dry_run_prints_the_task_and_plans_nothing(capsys):
    assert main(["do", str(DATA / "command_planar.toml"), "reach to the person's hand "
                 "then go home", "--dry-run"]) == 0  # fmt: skip
    assert capsys.readouterr().out.splitlines() == [
        "segment0: move to the person's right hand (interactive)",
        "segment1: home (leaving the person's right hand)",
    ]
    with pytest.raises(SystemExit) as info:  # neither --out nor --dry-run: a usage error
        main(["do", str(DATA / "command_planar.toml"), "go home"])
    assert info.value.code == 2


# ----- any words at all ------------------------------------------------------------------------

#: Random commands per run (ours: a second or so); SAFEPLAN_COMMAND_CASES raises it.
CASES = int(os.environ.get("SAFEPLAN_COMMAND_CASES", "2000"))


def test_any_word_sequence_gives_a_task_or_a_command_error(sf):
    """Seeded random commands from the lexicon, the scene's names and junk: each is a task
    whose segments are numbered in order, or a CommandError with its field and value."""
    from safeplan.command import lexicon as L

    vocabulary = sorted(
        L.VERBS | L.SKIP | L.SOMEONE | L.POSSESSIVE | L.IT | L.HOME_WORDS
        | set(L.PARTICLES + L.ON + L.TO + L.FROM)
        | {"cup", "red", "blue", "small", "mug", "box", "bottle", "table", "shelf", "anna",
           "ben", "anna's", "ben's", "hand", "right", "left", "lap", "of", "and", "then", ",",
           ".", ";", "?", "up", "top", "could", "you", "xyzzy", "'s", "7", ""}
    )  # fmt: skip
    rng = np.random.default_rng(18)
    outcomes = {"task": 0, "refused": 0}
    for _ in range(CASES):
        words = rng.choice(vocabulary, size=int(rng.integers(1, 12)))
        text = " ".join(words)
        try:
            task = sp.interpret(sf, text)
        except sp.CommandError as e:
            assert e.field in ("verb", "object", "person", "place", "command"), (text, e.field)
            assert e.value is not None and str(e), text
            outcomes["refused"] += 1
            continue
        assert [s.name for s in task] == [f"segment{k}" for k in range(len(task))], text
        assert len(task.describe().splitlines()) == len(task)
        outcomes["task"] += 1
    assert outcomes["task"] > 0 and outcomes["refused"] > 0, outcomes
