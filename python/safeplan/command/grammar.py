"""Reading a command: words -> clauses -> actions (``Clause``), before any scene lookup.

The text is lower-cased; punctuation other than "," ";" "." is dropped; "Anna's" is "anna"
"'s". Commands are split at "," ";" "." "then", and at "and" when a verb follows; articles,
politeness and fillers (``lexicon.SKIP``, ``lexicon.PREFIXES``) are dropped. Each command is
then one of the forms of ``docs/commands.md``. What a noun means (which cup, whose hand) is
``resolve``'s business; the grammar only needs the people's names and the place words, to
tell "give Anna the cup" from "give the cup to Anna" and "Anna's lap" from "the table".
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from ..errors import refused
from . import lexicon as L

__all__ = ["Clause", "ObjectRef", "PersonRef", "Words", "parse", "tokens"]


@dataclass(frozen=True)
class Words:
    """What the grammar must know of a scene, as words: people's names, place names and
    object nouns."""

    people: tuple[tuple[str, ...], ...] = ()
    places: tuple[tuple[str, ...], ...] = ()
    nouns: frozenset[str] = frozenset()


@dataclass(frozen=True)
class ObjectRef:
    """An object named by words ("red cup"), or ``("it",)`` for the one held or last named."""

    words: tuple[str, ...]

    @property
    def pronoun(self) -> bool:
        return len(self.words) == 1 and self.words[0] in L.IT

    @property
    def text(self) -> str:
        return " ".join(self.words)


@dataclass(frozen=True)
class PersonRef:
    """A person (``who``: name words, or a pronoun such as ("her",); None: the only person)
    and optionally one of their places (``place``: ("right", "hand"), ...)."""

    who: tuple[str, ...] | None
    place: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Clause:
    """One action. kind: pick, put, give, take, reach, retract, home or start. thing: the
    object acted on; dest: where it goes or what is reached (an object or a person);
    back: "put it back" (where it was picked)."""

    kind: str
    text: str
    thing: ObjectRef | None = None
    dest: ObjectRef | PersonRef | None = None
    back: bool = False


def tokens(text: str) -> list[str]:
    """The command's words, lower-cased, with "'s" and the separators "," ";" "." apart."""
    text = text.lower().replace("\u2019", "'")
    text = re.sub(r"([a-z0-9])'s\b", r"\1 's", text)
    return re.findall(r"'s|[a-z0-9]+(?:-[a-z0-9]+)*|[,;.]", text)


def parse(text: str, words: Words = Words()) -> list[Clause]:
    """The clauses of ``text``, in order; a CommandError names what cannot be read."""
    clauses = [_clause(c, words) for c in _split(tokens(text))]
    if not clauses:
        raise refused("command", text, "nothing to do: the command has no action")
    return clauses


# ----- splitting -------------------------------------------------------------------------------


def _strip(ws: list[str]) -> list[str]:
    """Drops fillers and leading politeness ("could you please ...")."""
    ws = [w for w in ws if w not in L.SKIP]
    changed = True
    while changed and ws:
        changed = False
        for p in L.PREFIXES:
            if tuple(ws[: len(p)]) == p:
                ws, changed = ws[len(p) :], True
        if ws and ws[0] == "and":
            ws, changed = ws[1:], True
    return ws


def _split(ws: list[str]) -> list[list[str]]:
    out, current = [], []
    for i, w in enumerate(ws):
        if w in L.SEPARATORS or (w == "and" and _starts_command(ws[i + 1 :])):
            out.append(current)
            current = []
        else:
            current.append(w)
    out.append(current)
    return [c for c in (_strip(c) for c in out) if c]


def _starts_command(rest: list[str]) -> bool:
    rest = _strip(rest)
    return not rest or rest[0] in L.VERBS or rest[0] in L.SEPARATORS


# ----- one clause ------------------------------------------------------------------------------


def _clause(ws: list[str], words: Words) -> Clause:
    text = " ".join(ws)
    verb, rest = ws[0], ws[1:]
    if _is_home(verb, rest):
        return Clause("start" if "start" in rest else "home", text)
    if _is_retract(verb, rest):
        return Clause("retract", text)
    if verb in L.PICK:
        return _pick(verb, rest, text, words)
    if verb in L.PUT:
        return _put(rest, text, words)
    if verb in L.GIVE or verb == "return":
        return _give(rest, text, words)
    if verb in L.RECEIVE:
        thing, person = _around(rest, L.FROM, text, "from whom")
        return Clause("take", text, _object(thing, text), _person(person, words, text))
    if verb in L.REACH or verb == "come":
        return _reach(rest, text, words)
    raise _unknown_verb(verb, text)


def _unknown_verb(verb: str, text: str):
    near = difflib.get_close_matches(verb, sorted(L.VERBS), n=3, cutoff=0.7)
    hint = (
        f"; did you mean {_either(near)}?"
        if near
        else "; commands start with pick up, put, hand, take, reach, go home, retract ..."
    )
    return refused("verb", verb, f"unknown verb '{verb}'{hint}")


def _either(names) -> str:
    quoted = [f"'{n}'" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def _is_home(verb: str, rest: list[str]) -> bool:
    """Whether it says go home: "go home", "return", "go back to the home position", "come
    back", "park"."""
    if verb in L.HOME:
        return not rest or set(rest) <= L.HOME_WORDS | {"to", "back"}
    if verb in ("go", "come", "head", "move"):
        inner = [w for w in rest if w not in ("back", "to")]
        if verb in ("go", "come") and rest == ["back"]:
            return True
        return bool(inner) and set(inner) <= L.HOME_WORDS and bool({"home", "start"} & set(inner))
    return False


def _is_retract(verb: str, rest: list[str]) -> bool:
    """Whether it says retract: "retract", "back off", "pull back", "move away", ..."""
    if verb in L.RETRACT:
        return not rest or rest in (["arm"], ["hand"])
    pairs = {
        ("back", "off"),
        ("back", "away"),
        ("pull", "back"),
        ("pull", "away"),
        ("move", "away"),
        ("move", "back"),
        ("step", "back"),
    }
    return len(rest) == 1 and (verb, rest[0]) in pairs


def _drop_particles(ws: list[str], *particles: str) -> list[str]:
    return [w for w in ws if w not in particles]


def _pick(verb: str, rest: list[str], text: str, words: Words) -> Clause:
    rest = _drop_particles(rest, "up")
    if "from" in rest:
        thing, person = _around(rest, L.FROM, text, "from whom")
        return Clause("take", text, _object(thing, text), _person(person, words, text))
    if verb in ("take", "get", "fetch") and any(w in L.TO for w in rest):
        return _give(rest, text, words)
    return Clause("pick", text, _object(rest, text))


def _put(rest: list[str], text: str, words: Words) -> Clause:
    rest = _drop_particles(rest, "down")
    for i in range(len(rest)):
        if tuple(rest[i : i + 3]) == L.ON_TOP_OF:
            rest = rest[:i] + ["on"] + rest[i + 3 :]
            break
    if rest and rest[-1] == "back":
        return Clause("put", text, _object(rest[:-1], text), back=True)
    k = next((i for i, w in enumerate(rest) if w in L.ON), None)
    if k is None:
        if any(w in L.TO for w in rest):
            return _give(rest, text, words)
        return Clause("put", text, _object(rest, text))
    return Clause("put", text, _object(rest[:k], text), _destination(rest[k + 1 :], words, text))


def _give(rest: list[str], text: str, words: Words) -> Clause:
    rest = _drop_particles(rest, "over", "back")
    if any(w in L.TO for w in rest):
        thing, dest = _around(rest, L.TO, text, "to whom")
        to = _destination(dest, words, text, to_person=True)
        kind = "give" if isinstance(to, PersonRef) else "put"  # "bring the cup to the table"
        return Clause(kind, text, _object(thing, text), to)
    n = _person_prefix(rest, words) or int(_misspelt_person(rest, words))
    if n:  # "give Anna the cup"
        return Clause("give", text, _object(rest[n:], text), _person(rest[:n], words, text))
    raise refused("person", text, f"'{text}': to whom? say 'to' and a person")


def _reach(rest: list[str], text: str, words: Words) -> Clause:
    rest = _drop_particles(rest, "out", "over")
    k = next((i for i, w in enumerate(rest) if w in L.TO), None)
    if k is not None and k > 0:  # "move the cup to the table"
        dest = _destination(rest[k + 1 :], words, text)
        kind = "give" if isinstance(dest, PersonRef) else "put"
        return Clause(kind, text, _object(rest[:k], text), dest)
    target = rest[k + 1 :] if k is not None else rest
    if not target:
        raise refused("command", text, f"'{text}': where to?")
    return Clause("reach", text, dest=_destination(target, words, text))


def _around(rest: list[str], preps, text: str, question: str) -> tuple[list[str], list[str]]:
    k = next((i for i, w in enumerate(rest) if w in preps), None)
    if k is None or k == len(rest) - 1:
        raise refused("person", text, f"'{text}': {question}?")
    return rest[:k], rest[k + 1 :]


def _object(ws: list[str], text: str) -> ObjectRef:
    if not ws:
        raise refused("object", text, f"'{text}': which object?")
    if "and" in ws:
        raise refused("object", " ".join(ws), f"'{' '.join(ws)}': one object at a time")
    return ObjectRef(tuple(ws))


def _is_place(ws: tuple[str, ...], words: Words) -> bool:
    return ws in words.places or (len(ws) >= 1 and ws[-1] in ("hand", "lap"))


def _person_prefix(ws: list[str], words: Words) -> int:
    """How many leading words of ``ws`` name a person (0: none)."""
    for name in sorted(words.people, key=len, reverse=True):
        if tuple(ws[: len(name)]) == name:
            return len(name)
    return 1 if ws and ws[0] in L.SOMEONE else 0


def _misspelt_person(ws: list[str], words: Words) -> bool:
    """Whether the first of several words reads as a misspelt name ("give Ana the cup")."""
    names = [" ".join(n) for n in words.people]
    return len(ws) > 1 and bool(difflib.get_close_matches(ws[0], names, n=1, cutoff=0.6))


def _destination(
    ws: list[str], words: Words, text: str, to_person: bool = False
) -> ObjectRef | PersonRef:
    """A person's place ("Anna's lap", "the lap of Anna", "her right hand", "Anna") or an
    object ("the table"). ``to_person`` (give, hand ... to): a person unless the last word
    is an object's noun ("give the cup to Ana" asks about a person 'ana')."""
    if not ws:
        raise refused("object", text, f"'{text}': on what?")
    t = tuple(ws)
    person_like = (
        "'s" in t
        or ("of" in t and _is_place(t[: t.index("of")], words))
        or t[0] in L.POSSESSIVE
        or _person_prefix(ws, words) == len(ws)
        or _is_place(t, words)
        or (to_person and t[-1] not in words.nouns)
    )
    return _person(ws, words, text) if person_like else _object(ws, text)


def _person(ws: list[str], words: Words, text: str) -> PersonRef:
    t = tuple(ws)
    if not t:
        raise refused("person", text, f"'{text}': who?")
    if "'s" in t:
        k = t.index("'s")
        return PersonRef(t[:k] or None, t[k + 1 :] or None)
    if "of" in t:
        k = t.index("of")
        return PersonRef(t[k + 1 :] or None, t[:k] or None)
    if t[0] in L.POSSESSIVE and len(t) > 1:
        return PersonRef((t[0],), t[1:])
    if _is_place(t, words) and _person_prefix(ws, words) != len(ws):
        return PersonRef(None, t)
    return PersonRef(t)
