"""Coverage-evaluation benchmark: the vectorised model against naive per-pair ray casting.

Run ``python -m experiments.bench.bench_coverage [--population N] [--seed S]``. One population of
random designs (uniform within the variable bounds of the symmetric problem on the shipped
robot's candidates, the 10 optimisation-task configurations, 2,000 sphere points) is evaluated
by :class:`placement.coverage.CoverageModel` (occlusion precomputed once, then a parallel FOV
kernel) and by :func:`placement.reference.naive_sphere_coverage` (a ray cast for every sensor-point
pair of every individual), in the same run. Both must agree exactly. The vectorised time is the
best of three after a warm-up; the one-off precomputation is reported separately.

The same comparison then runs on pybullet_data's mini_cheetah (~200 k collision triangles), its
description drafted at run time by ``envs.robots`` (candidate spacing 0.08 m, its one
``posture:reference`` configuration, ``--mini-population`` designs), printed as
``coverage_eval_speedup_vs_naive_mini_cheetah=X``. The last line is
``coverage_eval_speedup_vs_naive=X`` for the shipped robot's per-population evaluation.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pybullet_data
import yaml

from envs.robots.draft import draft_description, draft_yaml
from placement.config import PlacementConfig, load_config
from placement.pipeline import build, candidate_mounts
from placement.reference import naive_sphere_coverage


def mini_cheetah_config(folder: Path) -> PlacementConfig:
    """Placement config of a drafted mini_cheetah description written into ``folder``."""
    urdf = Path(pybullet_data.getDataPath()) / "mini_cheetah" / "mini_cheetah.urdf"
    path = folder / "mini_cheetah.yaml"
    data = yaml.safe_load(draft_yaml(draft_description(urdf, path)))
    path.write_text(yaml.safe_dump(data | {"candidate_spacing": 0.08}, sort_keys=False))
    return load_config(robot=path)


def measure(config: PlacementConfig, population: int, seed: int) -> float:
    """Print the comparison on ``config``'s robot; returns the speedup (naive / vectorised)."""
    started = time.perf_counter()
    pipeline = build(config)
    precompute = time.perf_counter() - started
    try:
        problem, model = pipeline.problem, pipeline.model
        rng = np.random.default_rng(seed)
        x = rng.uniform(problem.xl, problem.xu, (population, problem.n_var))
        active, theta = problem.decode(x)
        print(
            f"robot={pipeline.robot.urdf_path.name} "
            f"triangles={len(pipeline.robot.collision_faces)} "
            f"candidates={model.n_mounts} configurations={model.n_configurations} "
            f"sphere_points={model.n_points} population={population} "
            f"mean_active={active.sum(axis=1).mean():.1f}"
        )
        model.evaluate(active[:2], theta[:2])  # compile / warm caches
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            fast = model.evaluate(active, theta).sphere_per_config
            times.append(time.perf_counter() - t0)
        vectorised = min(times)
        t0 = time.perf_counter()
        naive = naive_sphere_coverage(
            pipeline.robot,
            candidate_mounts(pipeline.candidates),
            pipeline.tasks,
            pipeline.config,
            active,
            theta,
        )
        naive_time = time.perf_counter() - t0
    finally:
        pipeline.close()
    difference = float(np.abs(fast - naive).max())
    print(f"precompute (occlusion ray casts, once per run): {precompute:.2f} s")
    print(f"vectorised evaluation: {vectorised * 1e3:.1f} ms per population")
    print(f"naive evaluation: {naive_time:.1f} s per population")
    print(f"max |vectorised - naive| coverage: {difference:.3g}")
    print(f"speedup including the one-off precompute: {naive_time / (vectorised + precompute):.1f}")
    if difference != 0.0:
        print("WARNING: the vectorised and naive coverage differ")
    return naive_time / vectorised


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--population", type=int, default=300)
    parser.add_argument("--mini-population", type=int, default=30, help="mini_cheetah designs")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(f"load average at start: {os.getloadavg()}, cpus: {os.cpu_count()}")
    shipped = measure(load_config(), args.population, args.seed)
    with tempfile.TemporaryDirectory() as folder:
        mini = measure(mini_cheetah_config(Path(folder)), args.mini_population, args.seed)
    print(f"load average at end: {os.getloadavg()}")
    print(f"coverage_eval_speedup_vs_naive_mini_cheetah={mini:.1f}")
    print(f"coverage_eval_speedup_vs_naive={shipped:.1f}")


if __name__ == "__main__":
    main()
