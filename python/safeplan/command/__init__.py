"""The command interpreter of Fig. 1 (Sec. 2): an English command such as "pick up the red
cup" becomes a task, the segments a scene file's ``[[task.segments]]`` give (goals,
interactive flags, target regions, a grip or release at each end), ready for
``safeplan.plan_task``. No network and no model: a small grammar with synonyms
(``grammar``, ``lexicon``; the reference is ``docs/commands.md``), names looked up in the
scene's objects and people (``resolve``, ``safeplan.things``), the task told back in words
(``describe``).

>>> import safeplan as sp
>>> from safeplan.data import scene_path
>>> sf = sp.load_scene(scene_path("crs_pp"))
>>> print(sp.interpret(sf, "Please pick up the red cup, put it on the table and go home."))
segment0: move to red cup (grip)
segment1: move to table (release)
segment2: home

A word that names nothing, more than one thing, or something impossible raises
:class:`~safeplan.errors.CommandError` with the answer: "no object 'cupp'; did you mean
'cup'?", "two cups: red cup, blue cup; which one?", "the table is not graspable".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..task import Segment
from ..things import Thing
from .describe import describe_steps
from .grammar import parse
from .resolve import Step, resolve, scene_words

__all__ = ["Task", "interpret", "segments_equal"]


@dataclass(frozen=True)
class Task:
    """An interpreted command: ``segments`` (numbered from 0, ``segment0``, ... as a scene
    file's), each with its ``steps`` words; ``held``: what the robot holds at the end."""

    command: str
    steps: tuple[Step, ...]
    held: Thing | None = None

    @property
    def segments(self) -> list[Segment]:
        return [s.segment for s in self.steps]

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.segments)

    def __getitem__(self, k: int) -> Segment:
        return self.steps[k].segment

    def describe(self) -> str:
        """The segments in words, one line each ("segment0: move to red cup (grip)")."""
        return describe_steps(list(self.steps))

    def __str__(self) -> str:
        return self.describe()


def interpret(scene, text: str, start=None) -> Task:
    """The task ``text`` commands in ``scene`` (a :class:`~safeplan.Scene` or a loaded scene
    file), from configuration ``start`` (default: the scene file's start, else the robot's
    home), without planning it. Raises CommandError on a word it cannot resolve."""
    sc = getattr(scene, "scene", scene)
    if start is None:
        start = getattr(scene, "start", None)
    if start is None:
        start = sc.robot.q_home
    steps, held = resolve(sc, start, parse(str(text), scene_words(sc)))
    return Task(str(text), tuple(steps), held)


def segments_equal(a: list[Segment], b: list[Segment], atol: float = 1e-12) -> bool:
    """Whether two tasks' segments are the same: goals (within ``atol`` [m, rad]),
    interactive flags, targets, actions and orientations (names are not compared)."""
    if len(a) != len(b):
        return False
    return all(_same_segment(x, y, atol) for x, y in zip(a, b, strict=True))


def _same_segment(x: Segment, y: Segment, atol: float) -> bool:
    return (
        x.interactive == y.interactive
        and x.action == y.action
        and _same_target(x.target, y.target)
        and _same_value(x.goal, y.goal, atol)
        and _same_value(x.orientation, y.orientation, atol)
    )


def _same_target(a, b) -> bool:
    norm = lambda t: None if not t else sorted(map(tuple, t))  # noqa: E731
    return norm(a) == norm(b)


def _same_value(a, b, atol: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, dict) or isinstance(b, dict):
        if not (isinstance(a, dict) and isinstance(b, dict)) or a.keys() != b.keys():
            return False
        return all(_same_value(a[k], b[k], atol) for k in a)
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=0.0, atol=atol))
