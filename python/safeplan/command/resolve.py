"""From clauses to segments: names looked up in the scene, what the robot holds tracked from
one action to the next, and a CommandError for every word that names nothing, more than one
thing, or something the robot cannot do. Nothing is guessed."""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field

import numpy as np

from ..errors import refused
from ..task import Segment
from ..things import DEFAULT_PLACES, Place, Thing, place_point, support_spot, support_top
from . import lexicon as L
from .grammar import Clause, ObjectRef, PersonRef, Words

__all__ = ["Step", "resolve", "scene_words"]


@dataclass(frozen=True)
class Step:
    """One segment and its words: ``where`` it goes ("red cup", "Anna's right hand"), the
    ``clause`` it came from and that clause's ``kind`` (pick, put, give, ...)."""

    segment: Segment
    where: str
    clause: str
    kind: str


@dataclass
class _At:
    """Where a thing is: at ``position`` (gripped with ``orientation``), on ``support``."""

    position: np.ndarray
    orientation: object = None
    support: str | None = None


@dataclass
class _With:
    """A thing a person holds, in ``place``."""

    person: str
    place: str


def scene_words(scene) -> Words:
    """The people's names and the place words of ``scene``, for the grammar."""
    names = [h.name.lower().split() for h in scene.humans]
    people = tuple({tuple(n) for n in names} | {tuple(n[:1]) for n in names})
    places = {tuple(p.split()) for pp in scene.people.values() for p in pp.places}
    places |= {tuple(p.split()) for p in DEFAULT_PLACES}
    nouns = {w for t in scene.objects for n in (t.name, *t.aliases) for w in n.split()[-1:]}
    return Words(people, tuple(sorted(places)), frozenset(nouns))


def display(name: str) -> str:
    """A person's name as the task's words print it ("Anna"; "the person")."""
    return f"the {name}" if name.lower() in L.SOMEONE else name


def _possessive(name: str) -> str:
    return f"{display(name)}'s"


def _plural(noun: str) -> str:
    return noun + ("es" if noun.endswith(("s", "x", "ch", "sh")) else "s")


@dataclass
class _State:
    scene: object
    start: np.ndarray
    steps: list[Step] = field(default_factory=list)
    holding: Thing | None = None
    last_thing: Thing | None = None
    last_person: str | None = None
    where: dict = field(default_factory=dict)

    def __post_init__(self):
        for t in self.scene.objects:
            if t.held_by is not None:
                pp = self.scene.people[t.held_by]
                self.where[t.label] = _With(t.held_by, t.held_in or pp.handover_place)
            elif t.position is not None:
                self.where[t.label] = _At(t.position.copy(), t.orientation, t.on)

    # ----- words to things -------------------------------------------------------------------

    def thing(self, ref: ObjectRef) -> Thing:
        if ref.pronoun:
            t = self.holding or self.last_thing
            if t is None:
                raise refused(
                    "object",
                    ref.text,
                    f"'{ref.text}': nothing is held or named before it; name the object",
                )
        else:
            t = self._match(ref)
        self.last_thing = t
        return t

    def _match(self, ref: ObjectRef) -> Thing:
        w, things = ref.words, self.scene.objects
        named, hits = [], []
        for t in things:
            for noun in (t.name, *t.aliases):
                # "water bottle": "the bottle" and "the green water bottle" name it too
                n = noun.split()
                if w[-1] == n[-1]:
                    named.append(t)
                    if set(w[:-1]) <= {*t.attributes, *n[:-1]}:
                        hits.append(t)
                    break
        if len(hits) == 1:
            return hits[0]
        if hits:
            noun = _plural(w[-1])
            raise refused(
                "object",
                ref.text,
                f"{L.count(len(hits))} {noun}: {', '.join(t.label for t in hits)}; which one?",
            )
        if named:
            raise refused(
                "object",
                ref.text,
                f"no {ref.text} in this scene; the "
                f"{_plural(named[0].name)}: {', '.join(t.label for t in named)}",
            )
        raise self._unknown_object(ref)

    def _unknown_object(self, ref: ObjectRef):
        head = ref.words[-1]
        for h in self.scene.humans:
            if h.name.lower() == head:
                return refused("object", ref.text, f"{display(h.name)} is a person, not an object")
        nouns = sorted({n for t in self.scene.objects for n in (t.name, *t.aliases)})
        near = difflib.get_close_matches(head, nouns, n=3, cutoff=0.6)
        if near:
            return refused("object", head, f"no object '{head}'; did you mean {_either(near)}?")
        known = ", ".join(t.label for t in self.scene.objects) or "none"
        return refused("object", head, f"no object '{head}' in this scene; objects: {known}")

    def person(self, ref: PersonRef) -> tuple[str, str, Place]:
        """(person's name, place name, place) of ``ref``."""
        name = self._who(ref.who)
        self.last_person = name
        pp = self.scene.people[name]
        if ref.place is None or ref.place == ("hand",):
            return name, pp.handover_place, pp.places[pp.handover_place]
        wanted = " ".join(ref.place)
        if wanted in pp.places:
            return name, wanted, pp.places[wanted]
        if wanted in DEFAULT_PLACES:
            raise refused("place", wanted, f"{display(name)} has no {wanted} in this scene")
        near = difflib.get_close_matches(wanted, [*pp.places, "hand"], n=3, cutoff=0.6)
        hint = f"did you mean {_either(near)}?" if near else f"known: {', '.join(pp.places)}"
        raise refused("place", wanted, f"no place '{wanted}' of {display(name)}; {hint}")

    def _who(self, who: tuple[str, ...] | None) -> str:
        humans = [h.name for h in self.scene.humans]
        if not humans:
            raise refused("person", " ".join(who or ()), "there are no people in this scene")
        text = " ".join(who or ())
        if who is None or (len(who) == 1 and who[0] in L.SOMEONE | L.POSSESSIVE):
            for h in humans:
                if h.lower() == text:
                    return h
            if who and who[0] in ("her", "him", "his", "their", "them") and self.last_person:
                return self.last_person
            if len(humans) == 1:
                return humans[0]
            raise refused(
                "person",
                text or "person",
                f"which person? {L.count(len(humans))} people here: {', '.join(humans)}",
            )
        for h in humans:
            if tuple(h.lower().split()) == who:
                return h
        first = [h for h in humans if tuple(h.lower().split()[: len(who)]) == who]
        if len(first) == 1:  # "Anna" for "Anna Lee"
            return first[0]
        if first:
            raise refused("person", text, f"which {text}? {', '.join(first)}")
        if any(t.name == text or text in t.aliases for t in self.scene.objects):
            raise refused("person", text, f"the {text} is not a person")
        near = difflib.get_close_matches(text, [h.lower() for h in humans], n=3, cutoff=0.6)
        if near:
            names = [next(h for h in humans if h.lower() == n) for n in near]
            raise refused("person", text, f"no person '{text}'; did you mean {_either(names)}?")
        raise refused(
            "person", text, f"no person '{text}' in this scene; people: {', '.join(humans)}"
        )

    # ----- segments --------------------------------------------------------------------------

    def add(self, clause: Clause, where: str, goal, **kw) -> None:
        k = len(self.steps)
        seg = Segment(goal=goal, name=f"segment{k}", **kw)
        self.steps.append(Step(seg, where, clause.text, clause.kind))

    def person_goal(self, clause: Clause, ref: PersonRef, action: str) -> tuple[str, str]:
        name, place_name, place = self.person(ref)
        _, human = self.scene.human(name)
        point = place_point(human, place)
        if point is None:
            raise refused(
                "place",
                place_name,
                f"{display(name)} has no {place_name} in this scene (not seated)",
            )
        target = [(name, r) for r in place.regions_of()]
        where = f"{_possessive(name)} {place_name}"
        self.add(clause, where, point, interactive=True, target=target, action=action)
        return name, place_name

    def pick(self, clause: Clause, t: Thing) -> None:
        if self.holding is t:
            raise refused("object", t.label, f"already holding the {t.label}")
        if self.holding is not None:
            raise refused(
                "object",
                t.label,
                f"already holding the {self.holding.label}: put it down or hand it over first",
            )
        if not t.graspable:
            raise refused("object", t.label, f"the {t.label} is not graspable")
        loc = self.where[t.label]
        if isinstance(loc, _With):
            who = display(loc.person)
            raise refused(
                "object", t.label, f"{who} holds the {t.label}: say 'take the {t.label} from {who}'"
            )
        self.add(clause, t.label, loc.position.copy(), action="grip", orientation=loc.orientation)
        self.holding = t

    def carry(self, clause: Clause, t: Thing) -> None:
        """Picks ``t`` first unless the robot holds it."""
        if self.holding is not t:
            self.pick(clause, t)

    def put(self, clause: Clause) -> None:
        t = self.thing(clause.thing)
        if isinstance(clause.dest, PersonRef):
            return self.give(clause)
        if not clause.back and clause.dest is None:
            raise refused(
                "object",
                clause.text,
                f"put the {t.label} where? say on what: "
                f"{', '.join(self._supports()) or 'no surfaces here'}",
            )
        if self.holding is not None and self.holding is not t:
            raise refused(
                "object",
                t.label,
                f"holding the {self.holding.label}, not the {t.label}: put it down first",
            )
        if not t.graspable:
            raise refused("object", t.label, f"the {t.label} is not graspable")
        if clause.back:
            goal, where, support = self._back(t)
        else:
            goal, where, support = self._on(t, self.thing(clause.dest))
        self.carry(clause, t)
        loc = self.where[t.label]
        orientation = loc.orientation if isinstance(loc, _At) else t.orientation
        self.add(clause, where, goal, action="release", orientation=orientation)
        self.where[t.label] = _At(goal.copy(), orientation, support)
        self.holding, self.last_thing = None, t

    def _supports(self) -> list[str]:
        return [s.label for s in self.scene.objects if s.support is not None]

    def _on(self, t: Thing, base: Thing):
        if base is t:
            raise refused("object", t.label, f"cannot put the {t.label} on itself")
        if base.support is None:
            raise refused(
                "object",
                base.label,
                f"the {base.label} is not a surface to put "
                f"things on; surfaces: {', '.join(self._supports()) or 'none'}",
            )
        height = self._height(t)
        shapes = self._shapes(base)
        spot = support_spot(base, shapes)
        goal = np.array([spot[0], spot[1], support_top(base, shapes) + height])
        return goal, base.label, base.label

    def _height(self, t: Thing) -> float:
        if t.grasp_height is not None:
            return t.grasp_height
        if t.on is not None and t.position is not None:
            base = next(s for s in self.scene.objects if s.label == t.on)
            return float(t.position[2]) - support_top(base, self._shapes(base))
        raise refused(
            "object",
            t.label,
            f"how high is the {t.label}'s grip above a surface? "
            "the scene gives neither its 'on' nor its grasp_height",
        )

    def _shapes(self, t: Thing):
        if t.obstacle is None:
            return ()
        return next(o.shapes for o in self.scene.obstacles if o.name == t.obstacle)

    def _back(self, t: Thing):
        if t.position is None:
            raise refused(
                "object", t.label, f"the {t.label} had no place of its own to put it back to"
            )
        return t.position.copy(), f"where the {t.label} was", t.on

    def give(self, clause: Clause) -> None:
        t = self.thing(clause.thing)
        if self.holding is not None and self.holding is not t:
            raise refused(
                "object",
                t.label,
                f"holding the {self.holding.label}, not the "
                f"{t.label}: hand it over or put it down first",
            )
        self.carry(clause, t)
        name, place = self.person_goal(clause, clause.dest, "release")
        self.where[t.label] = _With(name, place)
        self.holding, self.last_thing = None, t

    def take(self, clause: Clause) -> None:
        if self.holding is not None:
            raise refused(
                "object",
                self.holding.label,
                f"already holding the {self.holding.label}: put it down or hand it over first",
            )
        t = self.thing(clause.thing)
        if not t.graspable:
            raise refused("object", t.label, f"the {t.label} is not graspable")
        name, place_name, _ = self.person(clause.dest)
        loc = self.where[t.label]
        if not isinstance(loc, _With):
            on = f"on the {loc.support}" if loc.support else "not held by anyone"
            raise refused("object", t.label, f"the {t.label} is {on}, not with {display(name)}")
        if loc.person != name:
            raise refused(
                "object",
                t.label,
                f"the {t.label} is with {display(loc.person)}, not {display(name)}",
            )
        if clause.dest.place not in (None, ("hand",)) and place_name != loc.place:
            raise refused(
                "place",
                place_name,
                f"{display(name)} holds the {t.label} in the {loc.place}, not the {place_name}",
            )
        self.person_goal(clause, PersonRef(clause.dest.who, tuple(loc.place.split())), "grip")
        self.holding, self.last_thing = t, t

    def reach(self, clause: Clause) -> None:
        if isinstance(clause.dest, PersonRef):
            self.person_goal(clause, clause.dest, "none")
            return
        t = self.thing(clause.dest)
        loc = self.where.get(t.label)
        if isinstance(loc, _With):
            self.person_goal(
                clause,
                PersonRef(tuple(loc.person.lower().split()), tuple(loc.place.split())),
                "none",
            )
            return
        if loc is None:
            raise refused(
                "object",
                t.label,
                f"the {t.label} has no position to move to; say 'put ... on the {t.label}'",
            )
        if self.holding is t:
            raise refused("object", t.label, f"already holding the {t.label}")
        self.add(clause, t.label, loc.position.copy(), orientation=loc.orientation)

    def retract(self, clause: Clause) -> None:
        if not self.steps:
            raise refused(
                "command", clause.text, f"'{clause.text}': from where? nothing has been done yet"
            )
        if self.steps[-1].kind == "retract":
            raise refused("command", clause.text, "already retracted")
        if len(self.steps) >= 2:
            before = self.steps[-2]
            goal, where = before.segment.goal, before.where
            orientation = before.segment.orientation
            goal = goal.copy() if isinstance(goal, np.ndarray) else dict(goal)
        else:
            goal, where, orientation = self._configuration(self.start), "the start", None
        self.add(clause, where, goal, orientation=orientation)

    @staticmethod
    def _configuration(q) -> dict:
        return {"configuration": list(np.asarray(q, dtype=float))}

    def home(self, clause: Clause) -> None:
        if clause.kind == "start":
            self.add(clause, "the start", self._configuration(self.start))
        else:
            self.add(clause, "home", self._configuration(self.scene.robot.q_home))


def _either(names) -> str:
    quoted = [f"'{n}'" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def resolve(scene, start, clauses: list[Clause]) -> tuple[list[Step], Thing | None]:
    """The steps of ``clauses`` in ``scene`` from configuration ``start``, and what the robot
    holds at the end."""
    state = _State(scene, np.asarray(start, dtype=float))
    act = {
        "pick": lambda c: state.pick(c, state.thing(c.thing)),
        "put": state.put,
        "give": state.give,
        "take": state.take,
        "reach": state.reach,
        "retract": state.retract,
        "home": state.home,
        "start": state.home,
    }
    for c in clauses:
        act[c.kind](c)
    return state.steps, state.holding
