"""Statistics of a benchmark run: per planner, its statuses, times and dense findings; per pair
(planner, reference), the per-scene ratios of its danger and path length to the reference's
on the scenes both solved.

A ratio a / b is taken where b > 0; where both are 0 (the person beyond D_max all along) it is
1, where only b is, infinite. "lower" counts scenes where a < b strictly, "lower or equal"
where a <= b (1e-12 apart at most).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np

#: The planners every other is compared with, where they ran.
REFERENCES = ("no_danger", "potential_field", "rrtstar")
#: Two dangers this close are equal.
TIE = 1e-12
#: The per-scene columns of the CSV, after the scene's own.
DENSE_COLUMNS = (
    "max_danger",
    "mean_danger",
    "danger_integral",
    "max_inertia",
    "min_com_distance",
    "min_clearance",
    "min_self_clearance",
    "collision",
    "self_collision",
    "outside_limits",
    "length",
    "samples",
    "danger_waypoint_error",
    "clearance_check_error",
    "iso_max_danger",
    "iso_mean_danger",
    "iso_product_correlation",
)
SCENE_COLUMNS = ("index", "robot", "pose", "interactive", "obstacles", "person_distance")


def _ran(results: Sequence[dict]) -> list[dict]:
    return [r for r in results if "runs" in r]


def _solved(run: dict) -> bool:
    return run["status"] == "solved" and "dense" in run


def _ratio(a: float, b: float) -> float:
    if b > 0:
        return a / b
    return 1.0 if a <= TIE else float("inf")


def _q(values: list[float], p: float) -> float | None:
    return float(np.percentile(values, p)) if values else None


def planner_rows(results: Sequence[dict], names: Sequence[str]) -> list[dict]:
    """Per planner: scenes, statuses, time (median, p90) [s], and what the dense check found
    on its paths (collision, self-collision, outside the joint limits; solved paths only)."""
    rows = []
    for name in names:
        runs = [r["runs"][name] for r in _ran(results)]
        solved = [r for r in runs if _solved(r)]
        times = [r["seconds"] for r in runs]
        errors = [r["dense"]["danger_waypoint_error"] for r in solved]
        errors = [e for e in errors if e is not None]
        rows.append(
            {
                "planner": name,
                "scenes": len(runs),
                "statuses": dict(Counter(r["status"] for r in runs).most_common()),
                "solved": len(solved),
                "time_median": _q(times, 50),
                "time_p90": _q(times, 90),
                "collisions": sum(r["dense"]["collision"] for r in solved),
                "self_collisions": sum(r["dense"]["self_collision"] for r in solved),
                "outside_limits": sum(r["dense"]["outside_limits"] for r in solved),
                "min_clearance": min((r["dense"]["min_clearance"] for r in solved), default=None),
                "danger_waypoint_error": max(errors, default=None),
            }
        )
    return rows


def _pair(results: Sequence[dict], name: str, ref: str) -> dict:
    pairs = [
        (r["runs"][name]["dense"], r["runs"][ref]["dense"])
        for r in _ran(results)
        if _solved(r["runs"][name]) and _solved(r["runs"][ref])
    ]
    out: dict = {"planner": name, "reference": ref, "scenes": len(pairs)}
    for key, label in (("max_danger", "max"), ("mean_danger", "mean"), ("length", "length")):
        ratios = [_ratio(a[key], b[key]) for a, b in pairs]
        out[f"{label}_median"] = _q(ratios, 50)
        out[f"{label}_p90"] = _q(ratios, 90)
        if label != "length":
            n = max(len(pairs), 1)
            out[f"{label}_lower"] = sum(a[key] < b[key] - TIE for a, b in pairs) / n
            out[f"{label}_lower_equal"] = sum(a[key] <= b[key] + TIE for a, b in pairs) / n
    return out


def pair_rows(results: Sequence[dict], names: Sequence[str]) -> list[dict]:
    """Every planner against every reference that ran (not itself)."""
    return [
        _pair(results, name, ref)
        for ref in REFERENCES
        if ref in names
        for name in names
        if name != ref
    ]


def _both(results: Sequence[dict], name: str, ref: str) -> list[tuple[dict, dict]]:
    return [
        (r["runs"][name]["dense"], r["runs"][ref]["dense"])
        for r in _ran(results)
        if _solved(r["runs"][name]) and _solved(r["runs"][ref])
    ]


def targets(results: Sequence[dict], names: Sequence[str], name: str = "safe") -> list[dict]:
    """Issue 12's targets for planner ``name``, each with the value measured (None where a
    planner it needs did not run): what the better safe planner is to reach."""
    out = []

    def add(what: str, value, bound: float, at_most: bool) -> None:
        ok = None if value is None else (value <= bound if at_most else value >= bound)
        out.append({"target": what, "value": value, "bound": bound, "at_most": at_most, "met": ok})

    if name not in names:
        return out
    if "no_danger" in names:
        pairs = _both(results, name, "no_danger")
        ratio = {k: [_ratio(a[k], b[k]) for a, b in pairs] for k in ("max_danger", "mean_danger")}
        lengths = [_ratio(a["length"], b["length"]) for a, b in pairs]
        n = max(len(pairs), 1)
        lower = sum(a["mean_danger"] < b["mean_danger"] - TIE for a, b in pairs) / n
        add("mean danger / no_danger, median", _q(ratio["mean_danger"], 50), 0.6, True)
        add("mean danger lower than no_danger, share", lower if pairs else None, 0.95, False)
        add(
            "max danger / no_danger, worst scene",
            max(ratio["max_danger"], default=None),
            1.01,
            True,
        )
        add("max danger / no_danger, median", _q(ratio["max_danger"], 50), 0.85, True)
        add("path length / no_danger, median", _q(lengths, 50), 1.5, True)
    ran = _ran(results)
    any_solved = [r for r in ran if any(_solved(v) for v in r["runs"].values())]
    share = sum(_solved(r["runs"][name]) for r in any_solved) / max(len(any_solved), 1)
    add("solved, share of scenes any planner solved", share if any_solved else None, 0.99, False)
    if "rrtstar" in names:
        pairs = _both(results, name, "rrtstar")
        both = sum(
            a["mean_danger"] <= b["mean_danger"] + TIE and a["max_danger"] <= b["max_danger"] + TIE
            for a, b in pairs
        )
        add(
            "mean and max danger <= rrtstar's, share",
            both / len(pairs) if pairs else None,
            0.9,
            False,
        )
    return out


def robot_rows(results: Sequence[dict], names: Sequence[str]) -> list[dict]:
    """The first planner (the safe one) against each reference, per robot."""
    robots = sorted({r["robot"] for r in _ran(results)})
    first = names[0]
    return [
        {"robot": robot, **_pair([r for r in _ran(results) if r["robot"] == robot], first, ref)}
        for ref in REFERENCES
        if ref in names and ref != first
        for robot in robots
    ]


def iso_rows(results: Sequence[dict], names: Sequence[str]) -> list[dict]:
    """The ISO criterion beside the product criterion: per planner against the no-danger
    planner, the per-scene ratios of the ISO criterion's maximum and mean (median, share
    lower) on the scenes both solved, and per planner the median over its solved paths of the
    correlation of the two criteria along the path."""
    rows = []
    for name in names:
        solved = [r["runs"][name]["dense"] for r in _ran(results) if _solved(r["runs"][name])]
        solved = [d for d in solved if "iso_max_danger" in d]  # results that measured it
        rs = [d["iso_product_correlation"] for d in solved]
        rs = [r for r in rs if r is not None]
        row: dict = {"planner": name, "paths": len(solved), "correlation_median": _q(rs, 50)}
        pairs = _both(results, name, "no_danger") if "no_danger" in names else []
        pairs = [(a, b) for a, b in pairs if "iso_max_danger" in a and "iso_max_danger" in b]
        row["scenes"] = len(pairs)
        for key, label in (("iso_max_danger", "max"), ("iso_mean_danger", "mean")):
            ratios = [_ratio(a[key], b[key]) for a, b in pairs]
            row[f"{label}_median"] = _q(ratios, 50)
            row[f"{label}_lower"] = (
                sum(a[key] < b[key] - TIE for a, b in pairs) / len(pairs) if pairs else None
            )
        if solved:
            rows.append(row)
    return rows


def summary(results: Sequence[dict], names: Sequence[str]) -> dict:
    """The tables and the skipped scenes, as data."""
    skipped = Counter(r["skipped"] for r in results if "skipped" in r)
    return {
        "planners": planner_rows(results, names),
        "pairs": pair_rows(results, names),
        "by_robot": robot_rows(results, names),
        "targets": targets(results, names),
        "iso": iso_rows(results, names),
        "skipped": dict(skipped),
    }


def _f(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def format_tables(s: dict) -> str:
    """The summary as the plain-text tables ``safeplan bench safety`` prints."""
    lines = [
        f"{'planner':<16} {'scenes':>6} {'solved':>6} {'median s':>9} {'p90 s':>8} "
        f"{'collide':>7} {'self':>5} {'limits':>6} {'min clear m':>11}  other statuses"
    ]
    for r in s["planners"]:
        other = ", ".join(f"{k} {v}" for k, v in r["statuses"].items() if k != "solved")
        lines.append(
            f"{r['planner']:<16} {r['scenes']:>6} {r['solved']:>6} "
            f"{_f(r['time_median'], '.3f'):>9} {_f(r['time_p90'], '.3f'):>8} "
            f"{r['collisions']:>7} {r['self_collisions']:>5} {r['outside_limits']:>6} "
            f"{_f(r['min_clearance'], '.4f'):>11}  {other or '-'}"
        )
    lines += [
        "",
        "per-scene ratios planner / reference, on the scenes both solved (median, p90; lower: "
        "share of scenes with the planner's value below the reference's)",
        *_pair_lines(s["pairs"], "planner"),
    ]
    if s["by_robot"]:
        lines += [
            "",
            f"{s['by_robot'][0]['planner']}, per robot",
            *_pair_lines(s["by_robot"], "robot"),
        ]
    if s.get("iso"):
        lines += [
            "",
            "the quasi-static ISO/TS 15066 criterion (safeplan.iso.iso_danger) beside the product "
            "criterion: ratios to no_danger on the scenes both solved, and the median correlation "
            "of the two criteria along each planner's paths",
            f"{'planner':<16} {'paths':>6} {'r median':>8} {'scenes':>6} {'ISO max med':>11} "
            f"{'lower':>6} {'ISO mean med':>12} {'lower':>6}",
        ]
        for r in s["iso"]:
            lines.append(
                f"{r['planner']:<16} {r['paths']:>6} {_f(r['correlation_median'], '.2f'):>8} "
                f"{r['scenes']:>6} {_f(r['max_median'], '.3f'):>11} "
                f"{_f(r['max_lower'], '.0%'):>6} {_f(r['mean_median'], '.3f'):>12} "
                f"{_f(r['mean_lower'], '.0%'):>6}"
            )
    if s["targets"]:
        lines += ["", "issue 12's targets for safe"]
    for t in s["targets"]:
        verdict = {True: "met", False: "not met", None: "-"}[t["met"]]
        bound = f"{'<=' if t['at_most'] else '>='} {t['bound']:g}"
        lines.append(f"  {t['target']:<46} {_f(t['value'], '.3f'):>7}  ({bound}: {verdict})")
    for why, count in s["skipped"].items():
        lines.append(f"skipped {count} scenes: {why}")
    return "\n".join(lines)


def _pair_lines(rows: list[dict], first: str) -> list[str]:
    """A ratio table whose first column is ``first`` ("planner" or "robot")."""
    lines = [
        f"{first:<16} {'reference':<16} {'scenes':>6} {'max med':>8} {'max p90':>8} "
        f"{'lower':>6} {'mean med':>8} {'mean p90':>8} {'lower':>6} {'len med':>8} {'len p90':>8}"
    ]
    for r in rows:
        lines.append(
            f"{r[first]:<16} {r['reference']:<16} {r['scenes']:>6} "
            f"{_f(r['max_median'], '.3f'):>8} {_f(r['max_p90'], '.3f'):>8} "
            f"{_f(r['max_lower'], '.0%'):>6} "
            f"{_f(r['mean_median'], '.3f'):>8} {_f(r['mean_p90'], '.3f'):>8} "
            f"{_f(r['mean_lower'], '.0%'):>6} "
            f"{_f(r['length_median'], '.2f'):>8} {_f(r['length_p90'], '.2f'):>8}"
        )
    return lines


def csv_rows(results: Sequence[dict], names: Sequence[str]) -> list[list]:
    """One row per scene and planner: the scene's parameters, status, time, dense measures."""
    head = [*SCENE_COLUMNS, "planner", "status", "seconds", *DENSE_COLUMNS]
    rows: list[list] = [head]
    for r in _ran(results):
        scene = r["scene"]
        for name in names:
            run = r["runs"][name]
            dense = run.get("dense", {})
            rows.append(
                [
                    *(scene[c] if c in scene else r.get(c) for c in SCENE_COLUMNS),
                    name,
                    run["status"],
                    run["seconds"],
                    *(dense.get(c) for c in DENSE_COLUMNS),
                ]
            )
    return rows
