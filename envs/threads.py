"""One process-wide thread pool for work that runs without the GIL (Embree queries, nogil numba).

``embreex`` releases the GIL while Embree traces a batch, and the numba kernels around it are
compiled with ``nogil=True``, so a large ray batch split into contiguous chunks traces on all
cores from plain Python threads. The pool is created on first use and forgotten in a forked
child (threads do not survive ``fork``), so vectorised environments built on ``fork`` get a
fresh pool of their own.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["available_cores", "chunk_bounds", "run_chunks"]

T = TypeVar("T")
_pool: ThreadPoolExecutor | None = None
_pool_size = 0
_pool_lock = threading.Lock()


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _forget_pool() -> None:
    global _pool, _pool_size, _pool_lock
    _pool, _pool_size, _pool_lock = None, 0, threading.Lock()


os.register_at_fork(after_in_child=_forget_pool)


def chunk_bounds(n: int, threads: int, min_chunk: int) -> list[tuple[int, int]]:
    """Split ``range(n)`` into at most ``threads`` contiguous ``(start, stop)`` pieces.

    Each piece holds at least ``min_chunk`` items (except when ``n`` itself is smaller), so
    small batches stay in one piece and pay no thread hand-off.
    """
    pieces = max(1, min(threads, n // max(min_chunk, 1)))
    return [(p * n // pieces, (p + 1) * n // pieces) for p in range(pieces)]


def run_chunks(work: Callable[[int, int], T], bounds: list[tuple[int, int]]) -> list[T]:
    """``[work(start, stop) for (start, stop) in bounds]``, the pieces after the first in the
    pool and the first in the calling thread; exceptions propagate to the caller."""
    global _pool, _pool_size
    if len(bounds) == 1:
        return [work(*bounds[0])]
    with _pool_lock:
        if _pool is None or _pool_size < len(bounds) - 1:
            if _pool is not None:
                _pool.shutdown(wait=False)
            _pool_size = max(len(bounds) - 1, available_cores())
            _pool = ThreadPoolExecutor(_pool_size, thread_name_prefix="envs-rays")
        pool = _pool
    futures = [pool.submit(work, *b) for b in bounds[1:]]
    first = work(*bounds[0])
    return [first, *(f.result() for f in futures)]
