"""``safeplan bench safety``: the randomized safety benchmark. N seeded scenes (PUMA560, CRS
A465, Panda; a seated or standing person; tables and shelves; hand-over and reach goals;
random clear starts; see ``safeplan.benchmark.scenes``), every planner on each, every returned
path re-measured at most 0.01 rad apart (danger from eqs. 5-8, inertia, D_CM, clearance,
self-clearance). Prints per planner its statuses and times, and the per-scene ratios of its
maximum and mean danger and of its path length to the no-danger planner's, the potential
field's and RRT*'s. Scenes run on a local process pool (--workers) or a Ray cluster (--ray).
Scene K of a seed is the same whatever N, so --only K re-runs it alone.
"""

from __future__ import annotations

import argparse
import csv
import io
import shlex
import sys
import time

from safeplan import atomic
from safeplan.benchmark import measure, planners, runner, scenes, table
from safeplan.cli import out_folder, plain
from safeplan.cli.arguments import positive, seed, whole, workers
from safeplan.cli.bench import machine

#: Largest scene count and index (ours: a run of this size takes days on one machine).
MAX_SCENES = 1_000_000
#: What --out writes.
OUTPUTS = ("scenes.csv", "results.json", "summary.txt")

_seconds = positive("the time budget [s]")


def _max_time(text: str) -> float | None:
    if text == "none":
        return planners.UNBOUNDED_TIME
    if text == "default":
        return None
    return _seconds(text)


def _planner_list(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in planners.PLANNERS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown planner {unknown[0] if unknown else text!r}; known: "
            f"{', '.join(planners.PLANNERS)}"
        )
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"{text!r} names a planner twice")
    return names


def _index_list(text: str) -> tuple[int, ...]:
    parse = whole(0, MAX_SCENES - 1, "a scene index")
    return tuple(parse(k) for k in text.split(","))


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="safeplan bench safety",
        description=plain(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--n", type=whole(1, MAX_SCENES, "the scene count"), default=200,
                   help="scenes 0..N-1 (default 200)")  # fmt: skip
    p.add_argument("--seed", type=seed, default=1,
                   help="seed of the scene set (default 1)")  # fmt: skip
    p.add_argument("--only", type=_index_list, metavar="K[,K...]",
                   help="run these scene indices only (any index, whatever --n)")  # fmt: skip
    p.add_argument("--planners", type=_planner_list, default=planners.default_planners(),
                   help=f"comma-separated, of {', '.join(planners.PLANNERS)} (default: "
                   f"{','.join(planners.default_planners())})")  # fmt: skip
    p.add_argument("--workers", type=workers,
                   default=runner.default_workers(),
                   help="local processes (default: the cores, here %(default)s)")  # fmt: skip
    p.add_argument(
        "--ray",
        metavar="ADDRESS",
        help="run the scenes on a Ray cluster (ADDRESS, or 'local' for one here)",
    )
    p.add_argument(
        "--rrt-factor",
        type=positive("the RRT* time factor"),
        default=planners.RRT_FACTOR,
        help="RRT*'s time as a multiple of the safe planner's (default 1)",
    )
    p.add_argument("--max-time", type=_max_time, default=planners.UNBOUNDED_TIME, metavar="S",
                   help="our planners' time budget [s]; 'default' = their own (10 s), 'none' "
                   "(the default here) = none: searches end on their expansion budget, so "
                   "that every machine gets the same answers")  # fmt: skip
    p.add_argument("--out", type=out_folder, metavar="DIR",
                   help=f"write {', '.join(OUTPUTS)} here, whole or not at all")  # fmt: skip
    return p


def _header(args, argv: list[str], indices) -> list[str]:
    params = scenes.parameters()
    gen = ", ".join(f"{k}={v}" for k, v in params.items())
    where = f"Ray at {args.ray}" if args.ray else f"{args.workers} local processes"
    if args.max_time is None:
        budget = "our planners' own time budget (not deterministic where it ends a search)"
    elif args.max_time >= planners.UNBOUNDED_TIME:
        budget = "no time budget (searches end on max_expansions)"
    else:
        budget = f"time budget {args.max_time:g} s (not deterministic where it ends a search)"
    lines = [
        f"command: safeplan bench safety {shlex.join(argv)}".rstrip(),
        f"seed {args.seed}, {len(indices)} scenes, planners {','.join(args.planners)}, "
        f"on {where}; {budget}; RRT* gets {args.rrt_factor:g}x the safe planner's time; "
        f"dense step {measure.STEP} rad. Machine: {machine()}",
        f"generator (safeplan.benchmark.scenes): {gen}",
    ]
    missing, _ = scenes.available_robots()
    for name, why in missing.items():
        lines.append(f"{name} is not available, its scenes are skipped: {why}")
    if "paper" in args.planners and not planners.has_paper_preset():
        lines.append("paper: the safe planner has no paper preset; 'paper' runs SafePlanner()")
    return lines


def _csv(rows) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()


def _run(args, indices) -> list[dict]:
    from tqdm import tqdm

    extra = (args.rrt_factor, args.max_time)
    with tqdm(total=len(indices), unit="scene", file=sys.stderr, leave=False) as bar:
        if args.ray:
            return runner.run_ray(args.seed, indices, args.planners, args.ray, bar.update, *extra)
        return runner.run_local(args.seed, indices, args.planners, args.workers, bar.update, *extra)


def _check_peers(parser: argparse.ArgumentParser, args) -> None:
    """Refuses, before anything runs, a planner or runner whose package is not installed."""
    import importlib.util

    if "rrtstar" in args.planners and importlib.util.find_spec("ompl") is None:
        parser.error("argument --planners: rrtstar needs the ompl package (safeplan[bench])")
    if args.ray and importlib.util.find_spec("ray") is None:
        parser.error("argument --ray: needs the ray package (safeplan[ray])")


def main(argv: list[str]) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    _check_peers(parser, args)
    indices = list(args.only) if args.only else list(range(args.n))
    head = _header(args, argv, indices)
    print("\n".join(head), flush=True)
    started = time.perf_counter()
    if args.out is None:
        results = _run(args, indices)
        text = table.format_tables(table.summary(results, args.planners))
    else:
        with atomic.folder(args.out, owns=OUTPUTS) as out:
            results = _run(args, indices)
            summary = table.summary(results, args.planners)
            text = table.format_tables(summary)
            document = {
                "command": head[0].removeprefix("command: "),
                "seed": args.seed,
                "indices": indices,
                "planners": list(args.planners),
                "generator": scenes.parameters(),
                "summary": summary,
                "scenes": results,
            }
            atomic.write_json(out / "results.json", document)
            atomic.write_text(out / "scenes.csv", _csv(table.csv_rows(results, args.planners)))
            atomic.write_text(out / "summary.txt", "\n".join([*head, "", text]) + "\n")
    print(text)
    print(f"{len(indices)} scenes in {time.perf_counter() - started:.1f} s")
    if args.out is not None:
        print(f"wrote {args.out}")
    return 0
