"""SOM solver vs PyVRP at equal wall time on a fixed generated set.

Points: six team orienteering instances (``point_instance``, seed 0) from 50 to 200 points and
1 to 5 robots, uniform and clustered. Polygons: [S] §5.2 environments (seeds 0-3, 80 polygons,
3 robots, budget 800) with a depot at the centre; PyVRP gets each polygon as a mutually exclusive
group of sampled points at 1, 4 and 16 samples per polygon, and the headline uses the density at
which PyVRP collected the most reward in this run. For every instance the SOM solver
(``experiments.som_vs_pyvrp.solver_config``) runs first and PyVRP gets its wall time.

Both solvers' plans are scored by the problem's rule, ``Credit.WAYPOINTS`` ([S]'s): a region
counts when a waypoint (for PyVRP: a visited sample point) lies in it, whichever region the
point was sampled from; a leg crossing a region does not count, for either solver. The same
plans rescored by ``Credit.PATH`` (a leg crossing a region collects it, for both) are printed
as ``..._path_rescored`` for reference.

Prints per-instance lines, then ``som_reward_vs_pyvrp_points=X`` and, last,
``som_reward_vs_pyvrp_polygons=Y`` (mean SOM / PyVRP reward ratio over the instances).
``--parts polygons`` skips the points (its last line is still Y); ``--densities`` sets PyVRP's
samples per polygon; ``--tight-insertion N`` turns on the SOM's insertion with tightening
(``PostOptConfig.tight_insertion``).

    python -m experiments.bench.bench_som_vs_pyvrp [--quick] [--parts points,polygons]
        [--densities 1,4,16] [--tight-insertion N]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Callable

import numpy as np

from agents.som.plan import Plan
from agents.som.planner import SOMPlanner
from agents.som.problem import Credit, Problem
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


def solve(problem: Problem, seed: int, s: Settings) -> tuple[Plan, float]:
    """SOM solver's plan and wall time (s)."""
    t0 = time.perf_counter()
    result = SOMPlanner(solver_config(seed, 1.0, 0.001, s)).plan(problem)
    wall = time.perf_counter() - t0
    assert result.plan.is_feasible(problem)
    return result.plan, wall


def path_rescored(problem: Problem, plan: Plan) -> float:
    """Reward of ``plan`` by ``Credit.PATH`` (a path crossing a region collects it)."""
    rule = Problem(problem.robots, problem.nodes, problem.bounds, Credit.PATH)
    return Plan.evaluate(rule, list(plan.paths)).reward


def _csv(kind: type, allowed: set[str] | None = None) -> Callable[[str], tuple]:
    """An argparse type: comma-separated values of ``kind`` (ints >= 1, or ``allowed`` words)."""

    def parse(text: str) -> tuple:
        items = tuple(kind(t) for t in text.split(","))
        if allowed is not None and not set(items) <= allowed:
            raise argparse.ArgumentTypeError(f"allowed: {', '.join(sorted(allowed))}")
        if kind is int and min(items) < 1:
            raise argparse.ArgumentTypeError("must be >= 1")
        return items

    return parse


def _non_negative(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError("must be >= 0")
    return value


def points_part(s: Settings, quick: bool) -> float:
    """Per-instance lines of the point instances; returns the mean SOM / PyVRP ratio."""
    ratios = []
    for layout, n, robots in QUICK_POINTS if quick else POINTS:
        problem = point_instance(0, n, robots, layout)
        som, wall = solve(problem, 0, s)
        plan, iters = pyvrp_plan(problem, wall, seed=0)
        ratios.append(som.reward / plan.reward)
        print(
            f"points {layout:9s} n={n:3d} robots={robots} som={som.reward:g} "
            f"pyvrp={plan.reward:g} wall_time={wall:.2f}s pyvrp_iterations={iters} "
            f"ratio={ratios[-1]:.4f}"
        )
    return float(np.mean(ratios))


def polygons_part(s: Settings, quick: bool) -> float:
    """Per-instance lines of the polygon environments; returns the mean SOM / PyVRP ratio at
    PyVRP's best density."""
    densities = s.densities
    som_rewards, pyvrp_rewards = [], {d: [] for d in densities}
    som_path, pyvrp_path = [], {d: [] for d in densities}
    for seed in range(1 if quick else 4):
        problem = depot_environment(seed, s.polygon_nodes)
        som, wall = solve(problem, seed, s)
        som_rewards.append(som.reward)
        som_path.append(path_rescored(problem, som))
        for d in densities:
            plan, _ = pyvrp_plan(problem, wall, density=d, seed=seed)
            pyvrp_rewards[d].append(plan.reward)
            pyvrp_path[d].append(path_rescored(problem, plan))
        got = " ".join(
            f"pyvrp_d{d}={pyvrp_rewards[d][-1]:g} (path {pyvrp_path[d][-1]:g})" for d in densities
        )
        print(
            f"polygons seed={seed} som={som.reward:g} (path {som_path[-1]:g}) {got} "
            f"wall_time={wall:.2f}s"
        )
    per_density = {
        d: float(np.mean(np.array(som_rewards) / np.array(r))) for d, r in pyvrp_rewards.items()
    }
    for d, v in per_density.items():
        print(f"som_reward_vs_pyvrp_polygons_d{d}={v:.4f}")
    best = max(densities, key=lambda d: np.mean(pyvrp_rewards[d]))
    rescored = float(np.mean(np.array(som_path) / np.array(pyvrp_path[best])))
    print(f"pyvrp_best_density={best}")
    print(f"som_reward_vs_pyvrp_polygons_path_rescored={rescored:.4f}")
    return per_density[best]


def main(argv: list[str] | None = None) -> dict[str, float]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="two small instances of each kind")
    ap.add_argument(
        "--parts",
        type=_csv(str, {"points", "polygons"}),
        default=("points", "polygons"),
        help="comma-separated: points, polygons (default both)",
    )
    ap.add_argument("--densities", type=_csv(int), help="PyVRP samples per polygon, e.g. 1,4,16")
    ap.add_argument(
        "--tight-insertion",
        type=_non_negative,
        default=0,
        help="PostOptConfig.tight_insertion of the SOM solver (default 0: off)",
    )
    args = ap.parse_args(argv)
    s = QUICK if args.quick else FULL
    s = dataclasses.replace(s, tight_insertion=args.tight_insertion)
    if args.densities:
        s = dataclasses.replace(s, densities=args.densities)
    warm_up()
    out = {}
    if "points" in args.parts:
        out["points"] = points_part(s, args.quick)
    if "polygons" in args.parts:
        out["polygons"] = polygons_part(s, args.quick)
    for part, value in out.items():  # the headline figures last, polygons at the very end
        print(f"som_reward_vs_pyvrp_{part}={value:.4f}")
    return out


if __name__ == "__main__":
    main()
