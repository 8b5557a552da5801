"""Executing a plan next to a person who moves: the online half of Fig. 1 (Sec. 1.2) — the
local planner's time scaling, the safety control module, replanning in the background, and
an episode simulator.

>>> from safeplan import online
>>> online.speed_from_approval(0.0), online.speed_from_approval(1.0)
(0.25, 1.0)
"""

from __future__ import annotations

from .approval import ApprovalModel, ApprovalSignal, speed_from_approval
from .episode import CONTROL_PERIOD, Episode, GlobalPlan, global_plan, run, run_episode
from .executive import EXECUTIVES, Executive
from .follower import PathFollower, rate_limits
from .motion import (
    MOTIONS,
    BodyPrimitives,
    KeypointStream,
    body_primitives,
    keypoints_of,
    read_motion,
    scripted_motion,
)
from .replan import Replanner
from .safety import SafetyModule, SafetySettings
from .separation import SeparationSettings, person_distance, protective_distance

__all__ = [
    "CONTROL_PERIOD",
    "EXECUTIVES",
    "MOTIONS",
    "ApprovalModel",
    "ApprovalSignal",
    "BodyPrimitives",
    "Episode",
    "Executive",
    "GlobalPlan",
    "KeypointStream",
    "PathFollower",
    "Replanner",
    "SafetyModule",
    "SafetySettings",
    "SeparationSettings",
    "body_primitives",
    "global_plan",
    "keypoints_of",
    "person_distance",
    "protective_distance",
    "rate_limits",
    "read_motion",
    "run",
    "run_episode",
    "scripted_motion",
    "speed_from_approval",
]
