"""safeplan: motion planning for robot arms next to people, after Kulić & Croft, "Safe motion
planning for human-robot interaction: design and experiments".

>>> import safeplan as sp
>>> robot = sp.robots.puma560()
>>> round(robot.total_mass, 2)
23.45
"""

from __future__ import annotations

from . import robots
from ._core import Robot, __version__
from .errors import InputError, ModelError, SafeplanError, SceneError
from .trajectory import Trajectory, TrajectorySettings, compare_speeds

__all__ = [
    "InputError",
    "ModelError",
    "Robot",
    "SafeplanError",
    "SceneError",
    "Trajectory",
    "TrajectorySettings",
    "compare_speeds",
    "__version__",
    "robots",
]
