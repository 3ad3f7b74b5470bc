"""Independent planner runs fanned out over worker processes, results in submission order."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def best_of(
    fn: Callable[..., T], calls: Sequence[tuple[Any, ...]], workers: int | None = None
) -> list[T]:
    """``[fn(*args) for args in calls]``, on up to ``workers`` processes (``None``: the available
    cores). The order of the results is that of ``calls`` whatever the scheduling, so a choice
    among them is deterministic. ``fn`` and the arguments must be picklable."""
    n = min(len(calls), workers or available_cores())
    if n <= 1:
        return [fn(*args) for args in calls]
    # fork keeps the compiled kernels of this process; spawn (other platforms) recompiles or
    # loads them from numba's cache in each worker.
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
        futures = [pool.submit(fn, *args) for args in calls]
        return [f.result() for f in futures]
