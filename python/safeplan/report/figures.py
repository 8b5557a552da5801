"""Figures of ``safeplan demo``: frame sequences of the arm beside the person,
inertia and CoM distance per waypoint (Figs. 7, 9), danger along each path, one GIF per plan.

Every file is written whole or not at all (a temporary file, then ``os.replace``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from ..atomic import write_with
from .scene_picture import _ball  # noqa: E402

#: Bones of the person's stick figure, as pairs of ``Human.points`` names.
BONES = (
    ("head", "neck"),
    ("neck", "pelvis"),
    ("neck", "right_shoulder"),
    ("neck", "left_shoulder"),
    ("right_shoulder", "right_elbow"),
    ("right_elbow", "right_wrist"),
    ("right_wrist", "right_hand"),
    ("left_shoulder", "left_elbow"),
    ("left_elbow", "left_wrist"),
    ("left_wrist", "left_hand"),
    ("pelvis", "right_hip"),
    ("pelvis", "left_hip"),
    ("right_hip", "right_knee"),
    ("right_knee", "right_ankle"),
    ("left_hip", "left_knee"),
    ("left_knee", "left_ankle"),
)
#: Panels in a frame sequence, frames in a GIF, and the GIF's frame time [s] (ours).
SEQUENCE_PANELS = 4
GIF_FRAMES = 12
GIF_FRAME_SECONDS = 0.25
DPI = 110
#: Opacity of the robot's balls in the frame sequences (ours).
BALL_ALPHA = 0.35


def _save(fig, path: Path) -> Path:
    write_with(path, lambda tmp: fig.savefig(tmp, dpi=DPI, format="png"))
    plt.close(fig)
    return path


# ----- drawing ----------------------------------------------------------------------------------


def _box_edges(box) -> list[np.ndarray]:
    half = 0.5 * box.size
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    corners = box.center + (signs * half) @ box.rotation.T
    return [
        corners[[i, j]]
        for i in range(8)
        for j in range(i + 1, 8)
        if np.count_nonzero(signs[i] != signs[j]) == 1
    ]


def _draw_scene(ax, scene, q, planar: bool, colour: str = "tab:blue", balls: bool = False) -> None:
    for person in scene.humans:
        for a, b in BONES:
            seg = np.array([person.points[a], person.points[b]])
            ax.plot(*_coords(seg, planar), color="tab:orange", lw=2)
        ax.plot(*_coords(person.com[None], planar), "o", color="tab:orange", ms=4)
    for obstacle in scene.obstacles:
        for shape in obstacle.shapes:
            if hasattr(shape, "size"):
                for edge in _box_edges(shape):
                    ax.plot(*_coords(edge, planar), color="grey", lw=0.8)
            elif hasattr(shape, "a"):
                seg = np.array([shape.a, shape.b])
                ax.plot(*_coords(seg, planar), color="grey", lw=2, alpha=0.6)
    q = np.asarray(q, float)
    if balls:
        _draw_balls(ax, scene, q, planar, colour)
    origins = scene.robot.forward_kinematics(q)[..., :3, 3].reshape(-1, 3)
    ax.plot(*_coords(origins, planar), "-o", color="k" if balls else colour, lw=1 if balls else 3,
            ms=2 if balls else 3)  # fmt: skip


def _draw_balls(ax, scene, q: np.ndarray, planar: bool, colour: str) -> None:
    """The robot as the planner sees it: its balls at the finest level of the hierarchy."""
    core = scene.core
    robot_balls, _ = core.link_spheres(q, core.max_level)
    for b in robot_balls:
        if planar:
            ax.add_patch(Circle((b[0], b[1]), b[3], color=colour, alpha=BALL_ALPHA, lw=0))
        else:
            _ball(ax, b[:3], b[3], colour, BALL_ALPHA)


def _coords(points: np.ndarray, planar: bool):
    pts = np.asarray(points, float).reshape(-1, 3)
    return (pts[:, 0], pts[:, 1]) if planar else (pts[:, 0], pts[:, 1], pts[:, 2])


def _axes(fig, pos, planar: bool, limits):
    ax = fig.add_subplot(*pos) if planar else fig.add_subplot(*pos, projection="3d")
    lo, hi = limits
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    if planar:
        ax.set_aspect("equal")
    else:
        ax.set_zlim(lo[2], hi[2])
        ax.view_init(elev=25, azim=-60)
        ax.set_box_aspect(hi - lo)
    ax.tick_params(labelsize=8)
    return ax


def scene_limits(scene, path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box [m] around the arm along ``path``, the people and the obstacles."""
    pts = [scene.robot.forward_kinematics(path)[..., :3, 3].reshape(-1, 3)]
    pts += [np.array(list(h.points.values())) for h in scene.humans]
    for obstacle in scene.obstacles:
        for shape in obstacle.shapes:
            if hasattr(shape, "size"):
                pts.append(np.vstack(_box_edges(shape)))
    allp = np.vstack(pts)
    return allp.min(axis=0) - 0.1, allp.max(axis=0) + 0.1


def _frame_indices(n: int, k: int) -> list[int]:
    return sorted({int(round(i)) for i in np.linspace(0, n - 1, min(n, k))})


def frame_sequence(
    path_png: Path, scene, path: np.ndarray, title: str, planar: bool, stops=None
) -> Path:
    """Frames of the arm along ``path`` beside the person (Figs. 5, 6, 8, 10): the robot's
    balls as the planner sees them, over faint earlier poses. stops: (waypoint, label) pairs
    to show instead of evenly spaced frames (a task's grip and release points)."""
    limits = scene_limits(scene, path)
    frames = (
        [(0, "start"), *stops]
        if stops
        else [(i, "") for i in _frame_indices(len(path), SEQUENCE_PANELS)]
    )
    fig = plt.figure(figsize=(4.2 * len(frames), 4.4))
    for k, (i, label) in enumerate(frames):
        ax = _axes(fig, (1, len(frames), k + 1), planar, limits)
        for j in range(0, i, max(1, len(path) // 12)):
            origins = scene.robot.forward_kinematics(path[j])[..., :3, 3].reshape(-1, 3)
            ax.plot(*_coords(origins, planar), color="tab:blue", alpha=0.15, lw=1)
        _draw_scene(ax, scene, path[i], planar, balls=True)
        ax.set_title(f"waypoint {i}/{len(path) - 1} {label}".rstrip(), fontsize=10)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path_png)


def animation(path_gif: Path, scene, path: np.ndarray, title: str, planar: bool) -> Path:
    """A GIF of the arm along ``path`` (few frames, for speed)."""
    import imageio.v2 as imageio

    limits = scene_limits(scene, path)
    frames = []
    for i in _frame_indices(len(path), GIF_FRAMES):
        fig = plt.figure(figsize=(4.8, 4.4), dpi=DPI)
        ax = _axes(fig, (1, 1, 1), planar, limits)
        _draw_scene(ax, scene, path[i], planar, balls=True)
        ax.set_title(f"{title}  {i}/{len(path) - 1}", fontsize=9)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        plt.close(fig)
    if len(frames) == 1:
        frames.append(frames[0])
    return write_with(
        path_gif,
        lambda tmp: imageio.mimsave(tmp, frames, format="GIF", duration=GIF_FRAME_SECONDS, loop=0),
    )


def factor_plot(path_png: Path, series: Sequence[tuple[str, dict]], title: str) -> Path:
    """Robot inertia and CoM distance per waypoint for each labelled plan (Figs. 7, 9)."""
    fig, (ax_i, ax_d) = plt.subplots(1, 2, figsize=(8, 3))
    for label, metrics in series:
        ax_i.plot(metrics["inertia"], label=label)
        ax_d.plot(metrics["com_distance"], label=label)
    ax_i.set(xlabel="waypoint", ylabel="robot inertia [kg m²]", title="inertia")
    ax_d.set(xlabel="waypoint", ylabel="D_CM [m]", title="CoM distance")
    for ax in (ax_i, ax_d):
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path_png)


def _line_plot(path_png: Path, lines, xlabel: str, ylabel: str, title: str) -> Path:
    """One axes of labelled lines (label, x, y), legend and grid: the danger and speed plots."""
    fig, ax = plt.subplots(figsize=(5, 3))
    for label, x, y in lines:
        ax.plot(x, y, label=label)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path_png)


def danger_plot(path_png: Path, series: Sequence[tuple[str, np.ndarray]], title: str) -> Path:
    """The danger criterion along each path, the safe plan beside its baseline."""
    lines = [
        (label, np.linspace(0, 1, len(danger)) if len(danger) > 1 else [0.0], danger)
        for label, danger in series
    ]
    xlabel = "fraction of the path (waypoints)"
    return _line_plot(path_png, lines, xlabel, "danger criterion", title)


def speed_plot(path_png: Path, series: Sequence[tuple[str, np.ndarray, np.ndarray]], title: str):
    """End-effector speed over time for trajectories (label, t [s], speed [m/s])."""
    return _line_plot(path_png, series, "t [s]", "tool speed [m/s]", title)
