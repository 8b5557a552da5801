"""Runs independent jobs in parallel: local processes (the default) or Ray when asked and
installed. One small interface, ``map_jobs(fn, jobs, workers, backend)``, results in job order,
so the randomized safety benchmark can share it (``fn`` and jobs must pickle: a module-level
function and plain tuples).
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

from ..errors import InputError, invalid

__all__ = ["BACKENDS", "map_jobs"]

BACKENDS = ("serial", "process", "ray")


def map_jobs(fn, jobs: list, workers: int | None = None, backend: str = "process") -> list:
    """``[fn(job) for job in jobs]``, in parallel by ``backend``."""
    if backend not in BACKENDS:
        raise invalid(InputError, "backend", backend, f"expected one of {list(BACKENDS)}")
    workers = max(1, workers or os.cpu_count() or 1)
    if backend == "serial" or workers == 1 or len(jobs) <= 1:
        return [fn(j) for j in jobs]
    if backend == "ray":
        try:
            import ray
        except ImportError:
            raise invalid(InputError, "backend", "ray", "Ray is not installed") from None
        if not ray.is_initialized():
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        remote = ray.remote(fn)
        return ray.get([remote.remote(j) for j in jobs])
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(fn, jobs, chunksize=max(1, len(jobs) // (4 * workers))))
