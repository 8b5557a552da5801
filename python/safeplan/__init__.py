"""safeplan: motion planning for robot arms next to people, after Kulić & Croft, "Safe motion
planning for human-robot interaction: design and experiments".

>>> import safeplan as sp
>>> robot = sp.robots.puma560()
>>> round(robot.total_mass, 2)
23.45
"""

from __future__ import annotations

from . import online, robots
from ._core import Robot, __version__
from .command import Task, interpret
from .errors import CommandError, InputError, ModelError, SafeplanError, SceneError
from .human import Human
from .online import run
from .planner import (
    BestFirstPlanner,
    CostSettings,
    PlannerSettings,
    PotentialFieldPlanner,
    PotentialFieldSettings,
    RRTConnectPlanner,
    SafePlanner,
    SamplingSettings,
    Stages,
)
from .result import PlanResult, Status
from .scene import Box, Capsule, Cylinder, Scene, Sphere, load_scene
from .task import Segment, TaskPlan, plan_task
from .things import PersonPlaces, Place, Support, Thing
from .trajectory import Trajectory, TrajectorySettings, compare_speeds
from .trajectory_export import export_timed

__all__ = [
    "BestFirstPlanner",
    "Box",
    "Capsule",
    "Cylinder",
    "CommandError",
    "CostSettings",
    "Human",
    "InputError",
    "ModelError",
    "PersonPlaces",
    "Place",
    "PlanResult",
    "PlannerSettings",
    "PotentialFieldPlanner",
    "PotentialFieldSettings",
    "RRTConnectPlanner",
    "SamplingSettings",
    "Robot",
    "SafePlanner",
    "SafeplanError",
    "Scene",
    "SceneError",
    "Segment",
    "Sphere",
    "Stages",
    "Status",
    "Support",
    "Task",
    "TaskPlan",
    "Thing",
    "Trajectory",
    "TrajectorySettings",
    "__version__",
    "compare_speeds",
    "export_timed",
    "interpret",
    "load_scene",
    "plan_task",
    "online",
    "robots",
    "run",
]
