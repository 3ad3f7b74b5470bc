"""Where experiment tasks run: in this process (``local``) or fanned out over a Ray cluster
(``ray``, the ``--backend`` option of the sweeps).

Ray is an optional dependency (``pip install -e '.[ray]'``). Without a running Ray instance,
:func:`ray_map` joins the cluster named by ``RAY_ADDRESS`` or starts a local one on this
machine. Each task's result must depend only on its arguments (every experiment seeds its own
randomness), so both backends give the same results, Ray's in whatever order they finish. A Ray
task runs its compiled kernels on as many threads as it holds CPUs (one by default), so a node
running one task per core does not run one thread pool per core in each of them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

__all__ = ["BACKENDS", "map_tasks", "ray_map"]

BACKENDS = ("local", "ray")

T = TypeVar("T")
R = TypeVar("R")


def map_tasks(fn: Callable[[T], R], items: Iterable[T], backend: str) -> Iterator[tuple[T, R]]:
    """``(item, fn(item))`` for every item on ``backend`` (one of :data:`BACKENDS`): in order
    locally, as the tasks finish on Ray.

    Raises:
        ValueError: an unknown backend (at the call, before any task runs).
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "ray":
        return ray_map(fn, items)
    return ((item, fn(item)) for item in items)


def ray_map(fn: Callable[[T], R], items: Iterable[T]) -> Iterator[tuple[T, R]]:
    """``(item, fn(item))`` for every item, each ``fn`` call a Ray task, as the tasks finish.

    Raises:
        SystemExit: Ray is not installed (the message says how to install it or to use the
            local backend).
    """
    try:
        import ray
    except ImportError as exc:
        raise SystemExit(
            "--backend ray needs the optional dependency ray (pip install -e '.[ray]'); "
            "use --backend local (the default) otherwise"
        ) from exc
    if not ray.is_initialized():
        ray.init()
    remote = ray.remote(_on_task_threads(fn))
    pending = {remote.remote(item): item for item in items}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        item = pending.pop(done[0])
        yield item, ray.get(done[0])


def _on_task_threads(fn: Callable[[T], R]) -> Callable[[T], R]:
    """``fn`` with numba's threads limited to the CPUs that Ray assigned to the task."""

    def run(item: T) -> R:
        import numba
        import ray

        cpus = ray.get_runtime_context().get_assigned_resources().get("CPU", 1.0)
        numba.set_num_threads(max(1, min(int(cpus), numba.config.NUMBA_NUM_THREADS)))
        return fn(item)

    return run
