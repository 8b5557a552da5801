"""Runs the benchmark: one function per scene (``run_scene``), on a local process pool or a
Ray cluster. The function builds its scene from ``(seed, index)``, so a worker needs nothing
but those numbers, and its answer is plain data (JSON types), the same whichever runner ran
it (OMPL's RRT* aside: it is given a wall time).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

from ..errors import SafeplanError
from . import measure, planners, scenes


def _order(names: Sequence[str]) -> list[str]:
    """The safe planner first: RRT* is given its time."""
    return sorted(names, key=lambda n: n != "safe")


def _measured(bench, run: planners.Run) -> dict:
    out = {"status": run.status, "seconds": run.seconds, "expansions": run.expansions}
    if run.path is not None and len(run.path):
        dense = measure.dense_measure(bench, run.path, reported=run.reported_danger)
        out["dense"] = dense.as_dict()
        out["waypoints"] = len(run.path)
    return out


def run_scene(
    seed: int, index: int, names: Sequence[str], rrt_factor: float = planners.RRT_FACTOR
) -> dict:
    """Scene ``index`` of ``seed``: its description and, per planner, status, time and the
    dense measures of its path; RRT* is given ``rrt_factor`` times the safe planner's time. A
    robot that cannot be built skips the scene (``skipped``)."""
    robot = scenes.robot_of(index)
    try:
        scenes.robot(robot)
    except (SafeplanError, ImportError, OSError) as e:
        return {"index": index, "robot": robot, "skipped": f"{robot} not available: {e}"}
    bench = scenes.generate(seed, index)
    runs, budget = {}, None
    for name in _order(names):
        try:
            run = planners.PLANNERS[name](bench, budget)
        except SafeplanError as e:
            run = planners.Run(f"error: {e}", 0.0, None)
        if name == "safe":
            budget = rrt_factor * run.seconds
        runs[name] = _measured(bench, run)
    return {
        "index": index,
        "robot": robot,
        "scene": bench.describe(),
        "runs": {n: runs[n] for n in names},
    }


def default_workers() -> int:
    """The local pool's size by default: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def run_local(
    seed: int,
    indices: Sequence[int],
    names: Sequence[str],
    workers: int,
    done: Callable = lambda: None,
    rrt_factor: float = planners.RRT_FACTOR,
) -> list[dict]:
    """Every scene on a pool of ``workers`` fresh processes (spawned: nothing inherited but
    the arguments); results in the order of ``indices``. ``done()`` is called per scene."""
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        futures = [pool.submit(run_scene, seed, k, tuple(names), rrt_factor) for k in indices]
        results = []
        for f in futures:
            results.append(f.result())
            done()
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results


def run_ray(
    seed: int,
    indices: Sequence[int],
    names: Sequence[str],
    address: str,
    done: Callable = lambda: None,
    rrt_factor: float = planners.RRT_FACTOR,
) -> list[dict]:
    """Every scene as a Ray task. ``address``: a cluster's (``ray://HOST:PORT``, ``auto``) or
    ``local`` (a Ray started here); a Ray already initialised in this process is used as it
    is. Each node needs safeplan installed (a local Ray's workers inherit ``PYTHONPATH``)."""
    import ray

    started = not ray.is_initialized()
    if started:
        env = {"PYTHONPATH": os.environ["PYTHONPATH"]} if "PYTHONPATH" in os.environ else {}
        ray.init(
            address=None if address == "local" else address,
            runtime_env={"env_vars": env} if env else None,
            include_dashboard=False,
            log_to_driver=False,
        )
    refs: list = []
    try:
        task = ray.remote(run_scene)
        refs = [task.remote(seed, k, tuple(names), rrt_factor) for k in indices]
        results = []
        for ref in refs:
            results.append(ray.get(ref))
            done()
    except BaseException:
        for ref in refs:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
    return results
