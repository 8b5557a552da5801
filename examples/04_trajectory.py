"""Time a planned path at the paper's three speeds (eqs. 13-14: k = 0.1, 0.5, 1.0)."""

import tempfile
from pathlib import Path

import safeplan as sp

robot = sp.robots.crs_a465()
path = [robot.q_home, [0.5, 0.3, 0.4, 0.0, 0.2, 0.0], [0.9, 0.5, 0.6, 0.0, 0.4, 0.0]]
out = Path(tempfile.mkdtemp())
for speed in ("slow", "medium", "fast"):
    traj = sp.Trajectory.from_path(path, robot, speed=speed)
    traj.to_joint_trajectory(out / f"{speed}.json", fmt="json")
    print(f"{speed:<7} duration {traj.duration:.2f} s")
