"""SOM solver vs PyVRP at equal wall time on a fixed generated set.

Points: six team orienteering instances (``point_instance``, seed 0) from 50 to 200 points and
1 to 5 robots, uniform and clustered. Polygons: [S] §5.2 environments (seeds 0-3, 80 polygons,
3 robots, budget 800) with a depot at the centre; PyVRP gets each polygon as a mutually exclusive
group of sampled points at 1, 4 and 16 samples per polygon, and the headline uses the density at
which PyVRP collected the most reward in this run. For every instance the SOM solver
(``experiments.som_vs_pyvrp.solver_config``) runs first and PyVRP gets its wall time.

Prints per-instance lines, then ``som_reward_vs_pyvrp_points=X`` and, last,
``som_reward_vs_pyvrp_polygons=Y`` (mean SOM / PyVRP reward ratio over the instances).

    python -m experiments.bench.bench_som_vs_pyvrp [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from agents.som.planner import SOMPlanner
from agents.som.problem import Problem
from experiments.som_references import point_instance, pyvrp_plan
from experiments.som_vs_pyvrp import (
    FULL,
    QUICK,
    Settings,
    depot_environment,
    solver_config,
    warm_up,
)

POINTS = (
    ("uniform", 50, 1),
    ("clustered", 50, 2),
    ("uniform", 100, 3),
    ("clustered", 100, 1),
    ("uniform", 200, 5),
    ("clustered", 200, 3),
)
QUICK_POINTS = (("uniform", 30, 1), ("clustered", 30, 2))


def solve(problem: Problem, seed: int, s: Settings) -> tuple[float, float]:
    """SOM reward and wall time (s)."""
    t0 = time.perf_counter()
    result = SOMPlanner(solver_config(seed, 1.0, 0.001, s)).plan(problem)
    wall = time.perf_counter() - t0
    assert result.plan.is_feasible(problem)
    return result.plan.reward, wall


def main(argv: list[str] | None = None) -> dict[str, float]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="two small instances of each kind")
    args = ap.parse_args(argv)
    s = QUICK if args.quick else FULL
    warm_up()
    ratios = []
    for layout, n, robots in QUICK_POINTS if args.quick else POINTS:
        problem = point_instance(0, n, robots, layout)
        som, wall = solve(problem, 0, s)
        plan, iters = pyvrp_plan(problem, wall, seed=0)
        ratios.append(som / plan.reward)
        print(
            f"points {layout:9s} n={n:3d} robots={robots} som={som:g} pyvrp={plan.reward:g} "
            f"wall_time={wall:.2f}s pyvrp_iterations={iters} ratio={ratios[-1]:.4f}"
        )
    x = float(np.mean(ratios))
    densities = s.densities
    som_rewards, pyvrp_rewards = [], {d: [] for d in densities}
    for seed in range(1 if args.quick else 4):
        problem = depot_environment(seed, s.polygon_nodes)
        som, wall = solve(problem, seed, s)
        som_rewards.append(som)
        for d in densities:
            plan, _ = pyvrp_plan(problem, wall, density=d, seed=seed)
            pyvrp_rewards[d].append(plan.reward)
        got = " ".join(f"pyvrp_d{d}={pyvrp_rewards[d][-1]:g}" for d in densities)
        print(f"polygons seed={seed} som={som:g} {got} wall_time={wall:.2f}s")
    per_density = {
        d: float(np.mean(np.array(som_rewards) / np.array(r))) for d, r in pyvrp_rewards.items()
    }
    for d, v in per_density.items():
        print(f"som_reward_vs_pyvrp_polygons_d{d}={v:.4f}")
    best = max(densities, key=lambda d: np.mean(pyvrp_rewards[d]))
    y = per_density[best]
    print(f"pyvrp_best_density={best}")
    print(f"som_reward_vs_pyvrp_points={x:.4f}")
    print(f"som_reward_vs_pyvrp_polygons={y:.4f}")
    return {"points": x, "polygons": y}


if __name__ == "__main__":
    main()
