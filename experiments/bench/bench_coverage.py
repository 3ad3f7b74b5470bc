"""Coverage-evaluation benchmark: the vectorised model against naive per-pair ray casting.

Run ``python -m experiments.bench.bench_coverage [--population N] [--seed S]``. One population of
random designs (uniform within the variable bounds of the symmetric problem on the shipped
robot's candidates, the 10 optimisation-task configurations, 2,000 sphere points) is evaluated
by :class:`placement.coverage.CoverageModel` (occlusion precomputed once, then a parallel FOV
kernel) and by :func:`placement.reference.naive_sphere_coverage` (a ray cast for every sensor-point
pair of every individual), in the same run. Both must agree exactly. The vectorised time is the
best of three after a warm-up; the one-off precomputation is reported separately. The last line
is ``coverage_eval_speedup_vs_naive=X`` for the per-population evaluation.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from placement.config import load_config
from placement.pipeline import build, candidate_mounts
from placement.reference import naive_sphere_coverage


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--population", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(f"load average at start: {os.getloadavg()}, cpus: {os.cpu_count()}")
    started = time.perf_counter()
    pipeline = build(load_config())
    precompute = time.perf_counter() - started
    try:
        problem, model = pipeline.problem, pipeline.model
        rng = np.random.default_rng(args.seed)
        x = rng.uniform(problem.xl, problem.xu, (args.population, problem.n_var))
        active, theta = problem.decode(x)
        print(
            f"candidates={model.n_mounts} configurations={model.n_configurations} "
            f"sphere_points={model.n_points} population={args.population} "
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
    print(f"load average at end: {os.getloadavg()}")
    print(f"coverage_eval_speedup_vs_naive={naive_time / vectorised:.1f}")


if __name__ == "__main__":
    main()
