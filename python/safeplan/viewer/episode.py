"""The viewer page of an online episode (``safeplan run``): the robot along the executed
configurations and the person who moves, both sampled at the same times, with the danger and
the distance to the person plotted against time and the action taken at each sample. The
person's regions are drawn from their primitives per sample (``doc["moving"]`` and each
sample's ``people`` row); the scene's own, static person is left out.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, invalid
from .document import MAX_SAMPLES, SAMPLE_RATE, _poses, _round, document
from .page import page

__all__ = ["episode_document", "episode_html", "sample_indices"]


def sample_indices(t: np.ndarray) -> np.ndarray:
    """The steps the page gets: at most ``SAMPLE_RATE`` per second and ``MAX_SAMPLES`` in
    all, evenly spaced, the first and the last always among them."""
    n = len(t)
    if n == 0:
        return np.zeros(0, int)
    duration = float(t[-1] - t[0])
    k = int(min(MAX_SAMPLES, max(2, np.ceil(duration * SAMPLE_RATE) + 1), n))
    return np.unique(np.round(np.linspace(0, n - 1, k)).astype(int))


def episode_document(scene, log: dict, actions, capsules, boxes, *, title: str = "") -> dict:
    """The page's data for an episode: ``log`` as ``Episode.log`` (t, q, danger, distance),
    ``actions`` one per step, ``capsules`` (steps, C, 7) and ``boxes`` (steps, K, 15) the
    person's primitives at each step (``BodyPrimitives``)."""
    t = np.asarray(log["t"], float)
    steps = len(t)
    capsules, boxes = np.asarray(capsules, float), np.asarray(boxes, float)
    if steps == 0:
        raise invalid(InputError, "log", "0 steps", "an episode with no step has nothing to show")
    if len(capsules) != steps or len(boxes) != steps or len(actions) != steps:
        raise invalid(InputError, "capsules", (len(capsules), len(boxes), len(actions)),
                      f"expected one row per step ({steps})")  # fmt: skip
    pick = sample_indices(t)
    q = np.asarray(log["q"], float)[pick]
    doc = document(scene.with_humans([]), [], planner=None, speed=1.0, title=title)
    people = np.concatenate(
        [capsules[pick].reshape(len(pick), -1), boxes[pick].reshape(len(pick), -1)], axis=1
    )
    doc["moving"] = {"capsules": int(capsules.shape[1]), "boxes": int(boxes.shape[1])}
    doc["plans"] = [
        {
            "name": "episode",
            "status": "executed",
            "speed": 1.0,
            "duration": float(t[pick[-1]] - t[0]),
            "t": np.round(t[pick] - t[0], 3).tolist(),
            "poses": _poses(scene.robot, q),
            "danger": _round(np.asarray(log["danger"], float)[pick], 5),
            "clearance": _round(np.asarray(log["distance"], float)[pick]),
            "excluded": [],
            "actions": [str(actions[i]) for i in pick],
            "people": _round(people),
        }
    ]
    doc["showBalls"] = False
    return doc


def episode_html(scene, log: dict, actions, capsules, boxes, *, title: str = "") -> str:
    """The episode's viewer page as one self-contained HTML text (:func:`episode_document`)."""
    return page(episode_document(scene, log, actions, capsules, boxes, title=title))
