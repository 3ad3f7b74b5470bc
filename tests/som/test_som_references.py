"""Routing references of the SOM benchmark: the MILP against brute force, the PyVRP adapter,
and the experiment / benchmark end to end."""

import dataclasses
import itertools
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import shapely

from agents.som.plan import Plan
from agents.som.problem import Node, PathMode, Problem, Robot
from experiments.som_common import RunOptions
from experiments.som_references import milp_optimum, point_instance, polygon_samples, pyvrp_plan
from experiments.som_vs_pyvrp import QUICK, Settings, run
from tests.som.strategies import check_invariants


def _subset_lengths(pts: np.ndarray, start, end) -> dict[frozenset, float]:
    """Shortest start -> subset (any order) -> end length of every subset: exact dynamic
    programming over (visited set, last point) (Held-Karp)."""
    n = len(pts)
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    from_start = np.hypot(*(pts - np.asarray(start)).T)
    to_end = np.hypot(*(pts - np.asarray(end)).T)
    dp = np.full((1 << n, n), math.inf)
    for j in range(n):
        dp[1 << j, j] = from_start[j]
    for mask in range(1, 1 << n):
        for j in range(n):
            if dp[mask, j] < math.inf:
                for k in range(n):
                    if not mask >> k & 1:
                        nxt = mask | 1 << k
                        dp[nxt, k] = min(dp[nxt, k], dp[mask, j] + d[j, k])
    best = {frozenset(): math.dist(start, end)}
    for mask in range(1, 1 << n):
        subset = frozenset(j for j in range(n) if mask >> j & 1)
        best[subset] = float(np.min(dp[mask] + to_end))
    return best


def brute_force_optimum(problem: Problem) -> float:
    """Best team reward of a point problem with fixed start/end robots (<= 2 robots)."""
    pts = np.array([n.polygon[0] for n in problem.nodes])
    w = problem.rewards
    tables = [_subset_lengths(pts, r.start, r.end) for r in problem.robots]
    fits = [
        [s for s, length in t.items() if length / r.speed <= r.budget]
        for t, r in zip(tables, problem.robots, strict=True)
    ]
    best = 0.0
    for combo in itertools.product(*fits):
        if sum(len(s) for s in combo) == len(frozenset().union(*combo)):  # disjoint
            best = max(best, float(sum(w[list(s)].sum() for s in combo)))
    return best


@pytest.mark.parametrize(
    ("seed", "n", "robots"), [(0, 6, 1), (1, 8, 1), (2, 7, 1), (3, 6, 2), (4, 5, 2)]
)
def test_milp_matches_brute_force(seed, n, robots):
    problem = point_instance(seed, n, robots, "uniform", budget_fraction=0.6)
    result = milp_optimum(problem, time_limit=30)
    assert result.optimal
    assert result.reward == brute_force_optimum(problem)
    assert result.plan.is_feasible(problem)
    check_invariants(problem, result.plan)


def test_milp_handles_a_distinct_start_and_end():
    robot = Robot(1.0, 30.0, PathMode.FIXED_START_END, (0.0, 0.0), (20.0, 0.0))
    nodes = tuple(
        Node.point(x, y, w) for x, y, w in [(10, 1, 3), (10, 8, 5), (5, -2, 1), (30, 0, 9)]
    )
    problem = Problem((robot,), nodes)
    assert milp_optimum(problem).reward == brute_force_optimum(problem) > 0


def test_pyvrp_adapter_returns_feasible_plans_no_better_than_the_optimum():
    pytest.importorskip("pyvrp")
    problem = point_instance(5, 7, 2, "clustered", budget_fraction=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plan, iterations = pyvrp_plan(problem, runtime=0.3, seed=1)
    assert iterations > 0 and plan.is_feasible(problem)
    check_invariants(problem, plan)
    assert 0 < plan.reward <= brute_force_optimum(problem)


def test_polygon_samples_lie_in_the_polygon_and_groups_are_exclusive():
    pytest.importorskip("pyvrp")
    square = Node(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]), 2.0)
    pts = polygon_samples(square, 7, seed=0)
    assert pts.shape == (7, 2)
    assert all(shapely.Polygon(square.polygon).distance(shapely.Point(p)) <= 1e-9 for p in pts)
    depot = (5.0, -20.0)
    robot = Robot(1.0, 200.0, PathMode.FIXED_START_END, depot, depot)
    problem = Problem((robot,), (square,))
    plan, _ = pyvrp_plan(problem, runtime=0.2, density=7)
    # One visit collects the polygon; a mutually exclusive group means no second visit.
    assert plan.reward == 2.0 and plan.paths[0].shape[0] == 3
    assert isinstance(plan, Plan)


TINY = dataclasses.replace(
    QUICK,
    layouts=("clustered",),
    n_points=(8,),
    milp_time=10,
    polygon_nodes=6,
    densities=(1, 3),
    restarts=2,
    perturbations=2,
)


def _run(settings: Settings, out: Path, quick: bool = False) -> dict:
    pytest.importorskip("pyvrp")
    opt = RunOptions(quick, "local", out, None, 1.0, 0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run(settings, opt)


def test_experiment_end_to_end_on_tiny_settings(tmp_path):
    out = _run(TINY, tmp_path)
    assert {p.name for p in tmp_path.iterdir()} >= {
        "rows_points.csv",
        "rows_polygons.csv",
        "summary.md",
        "ratios.png",
    }
    assert all(r["violations"] == 0 for r in out["points"] + out["polygons"])
    # 8 points: the MILP proves optimality, and nothing beats it.
    assert all(r["gap_som"] >= -1e-12 and r["gap_pyvrp"] >= -1e-12 for r in out["points"])
    assert "Mean SOM / PyVRP" in (tmp_path / "summary.md").read_text()
    again = _run(TINY, tmp_path)  # resumed from the CSV rows: the same tables
    assert json.dumps(again) == json.dumps(out)  # NaN-safe comparison


@pytest.mark.slow
def test_quick_experiment_and_benchmark(tmp_path, capsys):
    from experiments.bench import bench_som_vs_pyvrp
    from experiments.som_vs_pyvrp import main

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = main(["--quick", "--out", str(tmp_path)])
        assert all(r["violations"] == 0 for r in out["points"] + out["polygons"])
        bench_som_vs_pyvrp.main(["--quick"])
    last = capsys.readouterr().out.strip().splitlines()
    assert last[-2].startswith("som_reward_vs_pyvrp_points=")
    assert last[-1].startswith("som_reward_vs_pyvrp_polygons=")
    assert float(last[-1].split("=")[1]) > 0


def test_experiment_cli_rejects_bad_input(capsys):
    from experiments.som_vs_pyvrp import main

    with pytest.raises(SystemExit):
        main(["--n-envs", "0"])
    assert "--n-envs" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (["--parts", "lines"], "--parts"),
        (["--densities", "0,4"], "--densities"),
        (["--tight-insertion", "-1"], "--tight-insertion"),
    ],
)
def test_benchmark_cli_rejects_bad_input(args, flag, capsys):
    from experiments.bench import bench_som_vs_pyvrp

    with pytest.raises(SystemExit):
        bench_som_vs_pyvrp.main(args)
    assert flag in capsys.readouterr().err
