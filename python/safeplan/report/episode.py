"""The report of an online episode (``safeplan run``) and of the executives' comparison
(``safeplan bench online``): per-step plots of the speed factor, the distance to the person
beside S_p, the danger, the ISO margin and the actions taken; tables of the summary numbers;
sections for ``page.page``. Every file is written whole or not at all (``safeplan.atomic``).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import _save  # noqa: E402
from .page import image, table, viewer  # noqa: E402

__all__ = [
    "ACTION_COLOURS",
    "REPORT_OUTPUTS",
    "action_rows",
    "action_spells",
    "comparison_section",
    "episode_plot",
    "episode_section",
    "summary_rows",
    "write_episode_report",
]

#: Colours of the actions in the plots (others: grey).
ACTION_COLOURS = {
    "follow": "tab:green",
    "stop": "tab:red",
    "deviate": "tab:purple",
    "hold": "tab:orange",
    "return": "tab:blue",
    "replan": "tab:cyan",
}
#: Summary fields shown in the episode's table, in order, with their labels.
SUMMARY_FIELDS = (
    ("executive", "executive"),
    ("motion", "motion"),
    ("completed", "completed"),
    ("time", "time [s]"),
    ("steps", "steps"),
    ("min_distance", "min distance [m]"),
    ("contacts", "contacts"),
    ("contacts_moving", "contacts, robot moving"),
    ("contacts_above_iso", "contacts above ISO"),
    ("contacts_pfl", "contacts in power and force limiting"),
    ("contacts_pfl_above_iso", "of those above ISO"),
    ("pfl_steps", "steps in power and force limiting"),
    ("protective_stops", "protective stops"),
    ("deviations", "deviations"),
    ("replans", "replans"),
    ("switches", "path switches"),
    ("max_speed_factor_jump", "largest speed factor change per step"),
)


def action_spells(t: np.ndarray, actions: Sequence[str]) -> list[tuple[str, float, float]]:
    """(action, start [s], end [s]) of each run of equal actions, the end being the next run's
    start (or the last step's time plus one step)."""
    t = np.asarray(t, float)
    if len(t) == 0:
        return []
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.01
    out, start = [], 0
    for i in range(1, len(actions) + 1):
        if i == len(actions) or actions[i] != actions[start]:
            end = float(t[i]) if i < len(t) else float(t[-1]) + dt
            out.append((str(actions[start]), float(t[start]), end))
            start = i
    return out


def episode_plot(path_png: Path, log: dict, actions: Sequence[str], title: str) -> Path:
    """Five panels over time: speed factor (and approval), distance to the person beside S_p,
    danger, ISO margin (inf not drawn), the actions as coloured spans."""
    t = np.asarray(log["t"], float)
    fig, axes = plt.subplots(5, 1, figsize=(8, 9), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1, 1, 0.35]})  # fmt: skip
    ax_k, ax_d, ax_c, ax_m, ax_a = axes
    ax_k.plot(t, log["speed_factor"], label="speed factor")
    if "approval" in log:
        ax_k.plot(t, log["approval"], label="approval", alpha=0.6)
    ax_k.set(ylabel="[0, 1]", ylim=(-0.05, 1.05))
    ax_d.plot(t, log["distance"], label="distance to the person")
    ax_d.plot(t, log["protective_distance"], "--", label="S_p")
    ax_d.axhline(0.0, color="k", lw=0.6)
    ax_d.set(ylabel="[m]")
    ax_c.plot(t, log["danger"], label="danger (eq. 8)")
    ax_c.set(ylabel="DC")
    margin = np.asarray(log["iso_margin"], float)
    ax_m.plot(t, np.where(np.isfinite(margin), margin, np.nan), label="ISO margin")
    ax_m.axhline(0.0, color="tab:red", lw=0.8)
    ax_m.set(ylabel="[m/s]")
    for start_action, start, end in action_spells(t, actions):
        ax_a.axvspan(start, end, color=ACTION_COLOURS.get(start_action, "grey"), lw=0)
    seen = list(dict.fromkeys(actions))
    handles = [plt.Rectangle((0, 0), 1, 1, color=ACTION_COLOURS.get(a, "grey")) for a in seen]
    ax_a.legend(handles, seen, ncol=max(1, len(seen)), fontsize=7, loc="upper center",
                bbox_to_anchor=(0.5, -0.6), frameon=False)  # fmt: skip
    ax_a.set(yticks=[], xlabel="t [s]", ylabel="action")
    for ax in axes[:4]:
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path_png)


def summary_rows(summary: dict) -> list[dict]:
    """The summary as (quantity, value) rows."""
    return [
        {"quantity": label, "value": _value(summary.get(key))}
        for key, label in SUMMARY_FIELDS
        if key in summary
    ]


def _value(v):
    if isinstance(v, bool):
        return "yes" if v else "no"
    return v


def action_rows(t: np.ndarray, actions: Sequence[str]) -> list[dict]:
    """Per action: how many spells, and the time spent in it [s]."""
    rows: dict[str, dict] = {}
    for action, start, end in action_spells(t, actions):
        r = rows.setdefault(action, {"action": action, "spells": 0, "time [s]": 0.0})
        r["spells"] += 1
        r["time [s]"] += end - start
    return list(rows.values())


def episode_section(summary: dict, log: dict, actions: Sequence[str], *, plot: str,
                    animation: str | None) -> str:  # fmt: skip
    """The episode's section: the summary, the actions, the per-step plots (``plot``, a file
    name beside the page) and the animation (``animation``, a viewer page, or None)."""
    parts = [
        table(summary_rows(summary), ("quantity", "value"), "episode-summary"),
        table(action_rows(log["t"], actions), ("action", "spells", "time [s]"), "episode-actions"),
        image(plot, "speed factor, distance and S_p, danger, ISO margin and actions over time"),
    ]
    if animation is not None:
        parts.append(viewer(animation))
    return "\n".join(parts)


#: The comparison's columns: (key of ``compare.table``'s rows, label).
COMPARISON_COLUMNS = (
    ("executive", "executive"),
    ("v_h", "v_h"),
    ("episodes", "episodes"),
    ("completed", "completed"),
    ("time", "time [s]"),
    ("min_distance", "min distance [m]"),
    ("median_min_distance", "median min distance [m]"),
    ("contact", "contact episodes"),
    ("contact_moving", "robot moving"),
    ("contact_above_iso", "above ISO"),
    ("contact_pfl", "in power and force limiting"),
    ("contact_pfl_above_iso", "of those above ISO"),
    ("stops", "stops per episode"),
)


def comparison_section(rows: Sequence[dict], note: str = "") -> str:
    """The executives' comparison (``online.compare.table`` rows) as a report section."""
    labels = [label for _, label in COMPARISON_COLUMNS]
    shown = [
        {label: (f"{r[key]:.0%}" if key == "completed" else r[key])
         for key, label in COMPARISON_COLUMNS}
        for r in rows
    ]  # fmt: skip
    head = f"<p>{html.escape(note)}</p>\n" if note else ""
    return head + table(shown, labels, "online-comparison")


#: What ``write_episode_report`` adds to an episode folder.
REPORT_OUTPUTS = ("report.html", "episode.png", "animation.html")


def write_episode_report(folder, episode, *, title: str) -> None:
    """Writes ``REPORT_OUTPUTS`` of ``episode`` (an ``online.Episode`` from ``online.run``,
    which carries its plan and motion) into ``folder``: the viewer page of the robot and the
    moving person, the per-step plots and the report page. ``folder`` is the one being
    written whole (``atomic.folder``) with the episode's log."""
    from ..viewer.episode import episode_html
    from .page import page

    folder = Path(folder)
    scene = episode.plan.scene_file.scene
    prims, _ = episode.stream.at(np.asarray(episode.log["t"], float))
    text = episode_html(scene, episode.log, episode.actions, prims.capsules, prims.boxes,
                        title=title)  # fmt: skip
    (folder / "animation.html").write_text(text, encoding="utf-8")
    episode_plot(folder / "episode.png", episode.log, episode.actions, title)
    body = episode_section(episode.summary, episode.log, episode.actions, plot="episode.png",
                           animation="animation.html")  # fmt: skip
    (folder / "report.html").write_text(page(title, [("episode", body)]), encoding="utf-8")
