"""``--backend ray`` runs the same tasks as the local backend and gives the same results."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from experiments import som_convergence
from experiments.backends import ray_map
from experiments.harness import AgentSpec, RunSpec, run_all
from experiments.som_common import read_rows, run_tasks

ray = pytest.importorskip("ray")

FAST = {"episode_length": 3, "image_scale": 0.4, "resolution": 0.1}
TIMINGS = {"planning_time_per_step", "planning_times", "elapsed_s"}


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    """A two-CPU Ray instance on this machine for the tests of this module."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _without_timings(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in TIMINGS}


def test_ray_map_returns_every_item_with_its_result(local_ray: None) -> None:
    pairs = list(ray_map(lambda x: x * x, [-3, 1, -2]))
    assert sorted(pairs) == [(-3, 9), (-2, 4), (1, 1)]


def test_a_ray_task_runs_numba_on_the_cpus_it_holds(local_ray: None) -> None:
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one core: numba's default is already one thread")
    assert list(ray_map(lambda _: numba.get_num_threads(), [0])) == [(0, 1)]


def test_scheduling_sweep_on_ray_equals_the_local_one(tmp_path: Path, local_ray: None) -> None:
    specs = [
        RunSpec(AgentSpec(name, name), "ManySensor/LadderScan-v0", seed, FAST)
        for name in ("round_robin", "random")
        for seed in (0, 1)
    ]
    local = run_all(specs, tmp_path / "local", progress=False)
    remote = run_all(specs, tmp_path / "ray", backend="ray", progress=False)
    assert [r.agent for r in remote] == [s.agent.label for s in specs]  # in spec order
    assert [_without_timings(vars(r)) for r in remote] == [_without_timings(vars(r)) for r in local]
    stored = sorted(p.name for p in (tmp_path / "ray" / "runs").iterdir())
    assert stored == sorted(f"{s.key}.json" for s in specs)


def test_som_tasks_on_ray_equal_the_local_ones(tmp_path: Path, local_ray: None) -> None:
    tasks = [
        {"key": f"t{t}", "trial": t, "sigma0": 1.0, "delta": 0.001, "max_epochs": 15}
        for t in range(3)
    ]
    local = run_tasks(tmp_path / "local.csv", tasks, som_convergence.run_task)
    remote = run_tasks(tmp_path / "ray.csv", tasks, som_convergence.run_task, backend="ray")

    def by_row(rows: list[dict]) -> list[dict]:
        return sorted((_without_timings(r) for r in rows), key=lambda r: (r["key"], r["epoch"]))

    assert len(local) == 3 * 15 and by_row(remote) == by_row(local)
    assert by_row(read_rows(tmp_path / "ray.csv")) == by_row(local)  # stored as they finished


def test_unknown_backend_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="backend must be one of"):
        run_tasks(tmp_path / "r.csv", [{"key": "a"}], lambda t: [t], backend="dask")
