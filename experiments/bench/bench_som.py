"""SOM planner wall time to convergence: compiled kernels vs the shapely geometry back end.

One random [S] §5.2 environment (80 polygons, 3 robots, budget 800, closed loops), sigma0 = 1,
delta = 0.001, run until the planner reports convergence. Both runs use the same planner and seed;
only the geometry back end differs, so they follow the same trajectory. The compiled kernels are
warmed up (numba JIT / cache load) before timing.

    python -m experiments.bench.bench_som [--seed 0] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics

from agents.som.generator import EnvConfig, random_environment
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.results import SOMResult


def run(geometry: str, seed: int) -> SOMResult:
    problem = random_environment(seed, EnvConfig())
    return SOMPlanner(SOMConfig(sigma0=1.0, delta=0.001, geometry=geometry, seed=seed)).plan(
        problem
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3, help="timed repeats per back end (median)")
    args = ap.parse_args(argv)
    SOMPlanner(SOMConfig(delta=0.2)).plan(random_environment(1, EnvConfig(n_nodes=5)))  # warm-up
    times = {}
    for geometry in ("numba", "shapely"):
        results = [run(geometry, args.seed) for _ in range(args.repeats)]
        r = results[0]
        times[geometry] = statistics.median(x.wall_time for x in results)
        print(
            f"{geometry:8s} wall_time_to_convergence={times[geometry]:.4f}s epochs={r.epochs} "
            f"stop={r.stop_reason} best_epoch={r.best_epoch} reward={r.plan.reward:g}/"
            f"{random_environment(args.seed).total_reward:g} costs="
            + ",".join(f"{c:.1f}" for c in r.plan.costs)
        )
    print(f"som_wall_time_s={times['numba']:.4f}")
    print(f"som_speedup_vs_shapely={times['shapely'] / times['numba']:.1f}")


if __name__ == "__main__":
    main()
