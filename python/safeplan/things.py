"""Things to talk about: the named objects of a scene and the everyday places of its people,
which the command interpreter (``safeplan.interpret``) turns words into.

A :class:`Thing` is an object with a name ("cup"), attribute words ("red"), a grasp pose
(``position`` [m], optional tool ``orientation``) and, if things can be put on it, a
:class:`Support` (a surface: its ``top`` height and the ``place`` spot (x, y) where things go).
A thing may be an obstacle's shape (``obstacle``: the table), rest on a support (``on``) or be
held by a person (``held_by``). A :class:`Place` is an everyday name for a point of a person
and the body regions an interactive segment going there leaves out ("right hand" ->
the ``right_hand`` point and region); :class:`PersonPlaces` holds a person's places and the
one a hand-over goes to.

Putting thing X on support Y puts X's grasp point at (Y.place, Y.top + h), where h is X's
height above its support: ``X.position.z - top(X.on)`` when X rests on a support, else
``X.grasp_height``; X keeps its grasp orientation. Units: metres, radians, world frame, z up.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .errors import SceneError, invalid
from .human import REGIONS
from .shapes import Box, Capsule, Sphere, rpy_matrix

if TYPE_CHECKING:
    from .human import Human

__all__ = [
    "DEFAULT_HANDOVER",
    "DEFAULT_PLACES",
    "LAP",
    "PersonPlaces",
    "Place",
    "Support",
    "Thing",
    "check_things",
    "support_top",
]

#: The point name of a seated person's lap (computed, not one of ``Human.points``).
LAP = "lap"
#: Ours: thighs within this angle of the horizontal [rad] make a lap (a seated person).
LAP_MAX_TILT = np.radians(30.0)
#: Ours: the lap point lies this far above the thighs' axes [m] (the default thigh radius).
LAP_ABOVE_THIGHS = 0.07


@dataclass(frozen=True)
class Place:
    """A place of a person: ``point`` (one of ``Human.points``, e.g. "right_hand", or
    ``LAP``) and the body ``regions`` an interactive segment to it leaves out (default: the
    point's region, ``Human.target_region``; both thighs for the lap)."""

    point: str
    regions: tuple[str, ...] = ()

    def regions_of(self) -> tuple[str, ...]:
        if self.regions:
            return tuple(self.regions)
        if self.point == LAP:
            return ("right_thigh", "left_thigh")
        from .human import Human

        return (Human.target_region(self.point),)


#: Everyday places every person has unless the scene says otherwise (ours).
DEFAULT_PLACES: dict[str, Place] = {
    "right hand": Place("right_hand"),
    "left hand": Place("left_hand"),
    "lap": Place(LAP),
}
#: Where a hand-over goes when the command names no place ("hand it to Anna").
DEFAULT_HANDOVER = "right hand"


@dataclass(frozen=True)
class PersonPlaces:
    """The everyday places of one person (default ``DEFAULT_PLACES``) and the place a
    hand-over without a named place goes to (default ``DEFAULT_HANDOVER``, else the first
    place)."""

    places: Mapping[str, Place] = field(default_factory=lambda: dict(DEFAULT_PLACES))
    handover: str | None = None

    @property
    def handover_place(self) -> str:
        if self.handover is not None:
            return self.handover
        return DEFAULT_HANDOVER if DEFAULT_HANDOVER in self.places else next(iter(self.places))


@dataclass(frozen=True)
class Support:
    """A surface things can be put on: ``top`` height [m] (default: the top of the thing's
    obstacle) and ``place`` (x, y) [m], where things go (default: the obstacle's centre)."""

    top: float | None = None
    place: tuple[float, float] | None = None


@dataclass(frozen=True, init=False, eq=False)
class Thing:
    """A named object of a scene.

    name: the noun it answers to ("cup"); aliases: other nouns ("mug"); attributes: words
    that tell it from others ("small"; ``colour``, "red", is one more, named last: "small red
    cup"). position: where the
    tool grips it [m] (None: not where the robot can grip it); orientation: the tool's
    orientation when gripping, roll-pitch-yaw [rad] or 3x3 (base_from_tool). graspable:
    default True when it has a position or a person holds it. on: the support thing it
    rests on; grasp_height: its grip point's height above a surface it is put on [m]
    (default: ``position.z - top(on)``). held_by / held_in: the person holding it and the
    place (default: their hand-over place). obstacle: the scene obstacle that is its shape.
    support: a :class:`Support` when things can be put on it. Two things are equal only
    when they are the same object.
    """

    name: str
    attributes: tuple[str, ...]
    aliases: tuple[str, ...]
    position: np.ndarray | None
    orientation: np.ndarray | None
    graspable: bool
    on: str | None
    grasp_height: float | None
    held_by: str | None
    held_in: str | None
    obstacle: str | None
    support: Support | None

    def __init__(
        self,
        name: str,
        *,
        colour: str | None = None,
        attributes: Sequence[str] = (),
        aliases: Sequence[str] = (),
        position: Sequence[float] | None = None,
        orientation=None,
        graspable: bool | None = None,
        on: str | None = None,
        grasp_height: float | None = None,
        held_by: str | None = None,
        held_in: str | None = None,
        obstacle: str | None = None,
        support: Support | None = None,
    ):
        words = _words(name, "name")
        attrs = tuple(_words(a, "attributes")[0] for a in attributes)
        attrs = attrs + ((_words(colour, "colour")[0],) if colour else ())
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        put("name", " ".join(words))
        put("attributes", attrs)
        put("aliases", tuple(" ".join(_words(a, "aliases")) for a in aliases))
        put("position", None if position is None else _point(position, "position"))
        put("orientation", _orientation(orientation))
        put(
            "graspable",
            bool(position is not None or held_by is not None)
            if graspable is None
            else bool(graspable),
        )
        put("on", on)
        put("grasp_height", None if grasp_height is None else float(grasp_height))
        put("held_by", held_by)
        put("held_in", held_in)
        put("obstacle", obstacle)
        put("support", support)

    @property
    def label(self) -> str:
        """The words that name it alone: attributes then name ("red cup")."""
        return " ".join((*self.attributes, self.name))

    def __repr__(self) -> str:
        return f"Thing({self.label!r})"


def _words(text, field_name: str) -> list[str]:
    words = str(text).lower().split()
    if not words or not all(w.replace("-", "").isalnum() for w in words):
        raise invalid(SceneError, field_name, text, "expected words of letters and digits")
    return words


def _point(v, field_name: str) -> np.ndarray:
    p = np.asarray(v, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise invalid(SceneError, field_name, v, "expected a finite 3-D point [m]")
    return p


def _orientation(v) -> np.ndarray | None:
    if v is None:
        return None
    r = np.asarray(v, dtype=float)
    if r.shape == (3,):
        return rpy_matrix(*r)
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-6):
        raise invalid(SceneError, "orientation", v, "expected roll, pitch, yaw or a 3x3 rotation")
    return r


def shape_top(shape) -> float:
    """The highest z of a primitive [m]."""
    if isinstance(shape, Sphere):
        return float(shape.center[2] + shape.radius)
    if isinstance(shape, Capsule):
        return float(max(shape.a[2], shape.b[2]) + shape.radius)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return float(np.max((corners * (0.5 * shape.size)) @ shape.rotation.T[:, 2]) + shape.center[2])


def support_top(thing: Thing, shapes) -> float:
    """The height [m] things are put at on ``thing``: its support's ``top``, else the top of
    its obstacle's ``shapes``."""
    if thing.support is not None and thing.support.top is not None:
        return float(thing.support.top)
    return max(shape_top(s) for s in shapes)


def support_spot(thing: Thing, shapes) -> np.ndarray:
    """The (x, y) [m] things are put at on ``thing``: its support's ``place``, else the
    centre of its obstacle's first shape."""
    if thing.support is not None and thing.support.place is not None:
        return np.asarray(thing.support.place, dtype=float)
    s = shapes[0]
    centre = s.center if isinstance(s, Sphere | Box) else (s.a + s.b) / 2
    return np.asarray(centre[:2], dtype=float)


def lap_point(human: Human) -> np.ndarray | None:
    """The top of a seated person's lap, between the thighs' midpoints [m]; None when the
    thighs are not near level (the person stands)."""
    p = human.points
    mids, tilts = [], []
    for side in ("right", "left"):
        hip, knee = p[f"{side}_hip"], p[f"{side}_knee"]
        d = knee - hip
        tilts.append(np.arctan2(abs(d[2]), np.hypot(d[0], d[1])))
        mids.append((hip + knee) / 2)
    if max(tilts) > LAP_MAX_TILT:
        return None
    return np.mean(mids, axis=0) + np.array([0.0, 0.0, LAP_ABOVE_THIGHS * human.height / 1.75])


def place_point(human: Human, place: Place) -> np.ndarray | None:
    """Where ``place`` of ``human`` is [m]; None when the person has no such place now."""
    if place.point == LAP:
        return lap_point(human)
    return human.point(place.point)


def check_things(things: Sequence[Thing], people: Mapping[str, PersonPlaces], scene) -> None:
    """Refuses things and places that do not fit ``scene`` (a SceneError naming the field:
    ``objects[i].on``, ``humans[k].places``, ...)."""
    obstacles = {o.name: o for o in scene.obstacles}
    humans = {h.name: (k, h) for k, h in enumerate(scene.humans)}
    labels = [t.label for t in things]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise invalid(
            SceneError,
            "objects",
            dup,
            "two objects with the same words: add an attribute (colour) that tells them apart",
        )
    by_name = dict(zip(labels, things, strict=True))
    for name in people:
        if name not in humans:
            raise invalid(SceneError, "people", name, f"no such person; known: {list(humans)}")
    for name, (k, human) in humans.items():
        _check_places(f"humans[{k}]", human, people.get(name, PersonPlaces()))
    for i, t in enumerate(things):
        _check_thing(f"objects[{i}]", t, by_name, obstacles, humans, people)


def _check_places(key: str, human: Human, pp: PersonPlaces) -> None:
    if not pp.places:
        raise invalid(SceneError, f"{key}.places", {}, "a person needs at least one place")
    for name, place in pp.places.items():
        if place.point != LAP and place.point not in human.points:
            raise invalid(
                SceneError,
                f"{key}.places.{name}.point",
                place.point,
                f"no such point; known: {sorted(human.points)} or '{LAP}'",
            )
        bad = [r for r in place.regions if r not in REGIONS]
        if bad:
            raise invalid(
                SceneError,
                f"{key}.places.{name}.regions",
                bad,
                f"no such regions; known: {list(REGIONS)}",
            )
        if place.point != LAP and not place.regions:
            from .human import Human

            try:
                Human.target_region(place.point)
            except SceneError:
                raise invalid(
                    SceneError,
                    f"{key}.places.{name}.point",
                    place.point,
                    "has no body region to leave out: give regions",
                ) from None
    if pp.handover is not None and pp.handover not in pp.places:
        raise invalid(
            SceneError,
            f"{key}.handover",
            pp.handover,
            f"not one of the person's places: {list(pp.places)}",
        )


def _check_thing(key, t: Thing, by_name, obstacles, humans, people) -> None:
    if t.obstacle is not None and t.obstacle not in obstacles:
        raise invalid(
            SceneError, f"{key}.obstacle", t.obstacle, f"no such obstacle; known: {list(obstacles)}"
        )
    if t.support is not None:
        if t.obstacle is None and (t.support.top is None or t.support.place is None):
            raise invalid(
                SceneError,
                f"{key}.support",
                t.label,
                "a support without an obstacle needs top and place",
            )
        if t.support.place is not None and np.shape(t.support.place) != (2,):
            raise invalid(
                SceneError, f"{key}.support.place", t.support.place, "expected (x, y) [m]"
            )
    if t.on is not None:
        base = by_name.get(t.on)
        if base is None or base.support is None:
            known = [n for n, b in by_name.items() if b.support is not None]
            raise invalid(SceneError, f"{key}.on", t.on, f"no such support; known: {known}")
        if t.position is None:
            raise invalid(
                SceneError,
                f"{key}.position",
                None,
                f"an object on '{t.on}' needs its grasp position",
            )
    if t.held_by is not None:
        if t.held_by not in humans:
            raise invalid(
                SceneError, f"{key}.held_by", t.held_by, f"no such person; known: {list(humans)}"
            )
        if t.position is not None or t.on is not None:
            raise invalid(
                SceneError,
                f"{key}.held_by",
                t.held_by,
                "an object a person holds has no position or support of its own",
            )
        pp = people.get(t.held_by, PersonPlaces())
        if t.held_in is not None and t.held_in not in pp.places:
            raise invalid(
                SceneError,
                f"{key}.held_in",
                t.held_in,
                f"not one of {t.held_by}'s places: {list(pp.places)}",
            )
    if t.graspable and t.position is None and t.held_by is None:
        raise invalid(
            SceneError,
            f"{key}.position",
            None,
            "a graspable object needs a grasp position or a person holding it",
        )
