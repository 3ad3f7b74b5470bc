"""SOM solver vs PyVRP (and exact MILP optima) at equal wall time.

(a) Team orienteering with point regions (``experiments.som_references.point_instance``:
uniform or clustered points, integer rewards 1-10, one depot); exact optima from the MILP for
the small instances. (b) [S] §5.2 polygon environments (80 polygons, 3 robots, budget 800) with
the robots starting and ending at a depot in the centre (PyVRP needs a depot), PyVRP given each
polygon as a mutually exclusive group of sampled candidate points at several densities.

The SOM solver is the planner with restarts and post-optimisation (``solver_config``); its wall
time is measured (after a warm-up of the compiled kernels) and PyVRP gets the same time
(``MaxRuntime``, excluding building its model). ``som_pure`` is [S]'s SOM (one run, no
post-optimisation) for reference. Every plan is re-evaluated on the true regions; budget
violations are counted (they must be 0).

    python -m experiments.som_vs_pyvrp [--quick] [--n-envs SEEDS] [--backend ray]
"""

from __future__ import annotations

import functools
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from agents.som.config import PostOptConfig, SOMConfig
from agents.som.generator import EnvConfig, random_environment
from agents.som.plan import Plan
from agents.som.planner import SOMPlanner
from agents.som.problem import PathMode, Problem, Robot
from envs.result_files import markdown_table, save_figure, write_text
from experiments.som_common import Row, RunOptions, Task, run_tasks
from experiments.som_references import milp_optimum, point_instance, pyvrp_plan


@dataclass(frozen=True)
class Settings:
    """What one run covers. ``milp_max``: point counts up to which the MILP runs; ``restarts``,
    ``perturbations`` and ``tight_insertion`` configure the SOM solver (``solver_config``)."""

    layouts: tuple[str, ...] = ("uniform", "clustered")
    n_points: tuple[int, ...] = (20, 50, 100, 200)
    robots: tuple[int, ...] = (1, 3, 5)
    seeds: int = 3
    milp_max: int = 20
    milp_time: float = 60.0
    polygon_nodes: int = 80
    polygon_envs: int = 10
    densities: tuple[int, ...] = (1, 4, 16)
    restarts: int = 4
    perturbations: int = 30
    tight_insertion: int = 0


FULL = Settings()
QUICK = Settings(
    n_points=(20, 50),
    robots=(1, 2),
    seeds=1,
    milp_time=20.0,
    polygon_nodes=30,
    polygon_envs=1,
    densities=(1, 4),
)


def solver_config(seed: int, sigma0: float, delta: float, s: Settings) -> SOMConfig:
    """The SOM as a solver: restarts (one process, so the wall time is CPU time as for PyVRP)
    and post-optimisation with an iterated local search."""
    post = PostOptConfig(perturbations=s.perturbations, tight_insertion=s.tight_insertion)
    return SOMConfig(
        sigma0=sigma0, delta=delta, seed=seed, restarts=s.restarts, workers=1, post_opt=post
    )


def depot_environment(seed: int, n_nodes: int) -> Problem:
    """[S] §5.2 environment with its 3 robots starting and ending at the world centre."""
    env = random_environment(seed, EnvConfig(n_nodes=n_nodes))
    centre = (500.0, 500.0)
    robot = Robot(1.0, 800.0, PathMode.FIXED_START_END, centre, centre)
    return env.with_robots([robot] * env.n_robots)


@functools.cache
def warm_up() -> None:
    """Load the compiled kernels once per process so that no timed run pays for them."""
    p = point_instance(0, 8, 1, "uniform")
    SOMPlanner(SOMConfig(delta=0.2, post_opt=PostOptConfig(perturbations=1))).plan(p)


def _row(task: Task, problem: Problem, method: str, plan: Plan, wall: float, **extra) -> Row:
    return {
        "key": task["key"],
        "part": task["part"],
        "layout": task.get("layout", "polygons"),
        "n": task["n"],
        "robots": problem.n_robots,
        "seed": task["seed"],
        "method": method,
        "reward": plan.reward,
        "total": problem.total_reward,
        "wall_time": wall,
        "violations": len(plan.violations(problem)),
        **extra,
    }


def _som_rows(task: Task, problem: Problem, s: Settings) -> tuple[list[Row], float]:
    warm_up()
    t0 = time.perf_counter()
    result = SOMPlanner(solver_config(task["seed"], task["sigma0"], task["delta"], s)).plan(problem)
    wall = time.perf_counter() - t0
    pure = SOMPlanner(SOMConfig(sigma0=task["sigma0"], delta=task["delta"], seed=task["seed"]))
    t1 = time.perf_counter()
    base = pure.plan(problem)
    rows = [
        _row(task, problem, "som", result.plan, wall, som_reward=result.som_reward),
        _row(task, problem, "som_pure", base.plan, time.perf_counter() - t1),
    ]
    return rows, wall


def point_task(task: Task, settings: Settings) -> list[Row]:
    problem = point_instance(task["seed"], task["n"], task["robots"], task["layout"])
    rows, wall = _som_rows(task, problem, settings)
    t0 = time.perf_counter()
    plan, _ = pyvrp_plan(problem, wall, seed=task["seed"])
    rows.append(_row(task, problem, "pyvrp", plan, time.perf_counter() - t0))
    if task["n"] <= settings.milp_max:
        t0 = time.perf_counter()
        ref = milp_optimum(problem, settings.milp_time)
        rows.append(
            _row(
                task,
                problem,
                "milp",
                ref.plan,
                time.perf_counter() - t0,
                optimal=ref.optimal,
                bound=ref.bound,
            )
        )
    return rows


def polygon_task(task: Task, settings: Settings) -> list[Row]:
    problem = depot_environment(task["seed"], task["n"])
    rows, wall = _som_rows(task, problem, settings)
    for d in settings.densities:
        t0 = time.perf_counter()
        plan, _ = pyvrp_plan(problem, wall, density=d, seed=task["seed"])
        rows.append(_row(task, problem, f"pyvrp_d{d}", plan, time.perf_counter() - t0, density=d))
    return rows


def _tasks(s: Settings, opt: RunOptions) -> tuple[list[Task], list[Task]]:
    common = {"sigma0": opt.sigma0, "delta": opt.delta, "settings": asdict(s)}
    seeds = opt.n_envs or s.seeds
    points = [
        {
            "key": f"{lay}_n{n}_r{r}_s{seed}",
            "part": "points",
            "layout": lay,
            "n": n,
            "robots": r,
            "seed": seed,
            **common,
        }
        for lay in s.layouts
        for n in s.n_points
        for r in s.robots
        for seed in range(seeds)
    ]
    polys = [
        {
            "key": f"poly_n{s.polygon_nodes}_s{seed}",
            "part": "polygons",
            "n": s.polygon_nodes,
            "seed": seed,
            **common,
        }
        for seed in range(opt.n_envs or s.polygon_envs)
    ]
    return points, polys


def _by_key(rows: list[Row]) -> dict[str, dict[str, Row]]:
    out: dict[str, dict[str, Row]] = {}
    for r in rows:
        out.setdefault(r["key"], {})[r["method"]] = r
    return out


def ratio_rows(rows: list[Row], reference: str) -> list[dict[str, Any]]:
    """Per instance: SOM reward / reference reward (1 when both are 0)."""
    out = []
    for m in _by_key(rows).values():
        if "som" not in m or reference not in m:
            continue
        a, b = float(m["som"]["reward"]), float(m[reference]["reward"])
        out.append(
            {
                **m["som"],
                "reference": reference,
                "ratio": a / b if b > 0 else (1.0 if a == 0 else float("inf")),
            }
        )
    return out


def summarise_points(rows: list[Row]) -> list[dict[str, Any]]:
    table = []
    inst = _by_key(rows)
    groups = sorted({(r["layout"], int(r["n"]), int(r["robots"])) for r in rows})
    for lay, n, rob in groups:
        sel = [
            m
            for m in inst.values()
            if m["som"]["layout"] == lay
            and int(m["som"]["n"]) == n
            and int(m["som"]["robots"]) == rob
        ]
        ratios = [r["ratio"] for r in ratio_rows([x for m in sel for x in m.values()], "pyvrp")]
        gaps: dict[str, list[float]] = {meth: [] for meth in ("som", "som_pure", "pyvrp")}
        bound_gaps: list[float] = []
        exact = [m for m in sel if "milp" in m and str(m["milp"].get("optimal")) == "True"]
        for m in exact:
            opt = float(m["milp"]["reward"])
            for meth in gaps:
                gaps[meth].append(1 - float(m[meth]["reward"]) / opt if opt > 0 else 0.0)
        for m in sel:  # the MILP's upper bound caps the gap when it ran out of time
            if "milp" in m and float(m["milp"]["bound"]) > 0:
                bound_gaps.append(1 - float(m["som"]["reward"]) / float(m["milp"]["bound"]))
        table.append(
            {
                "layout": lay,
                "points": n,
                "robots": rob,
                "instances": len(sel),
                "som/pyvrp": float(np.mean(ratios)) if ratios else float("nan"),
                "pure_som/pyvrp": _mean_ratio(sel, "som_pure", "pyvrp"),
                "gap_som": _mean(gaps["som"]),
                "gap_pure_som": _mean(gaps["som_pure"]),
                "gap_pyvrp": _mean(gaps["pyvrp"]),
                "milp_optimal": f"{len(exact)}/{sum('milp' in m for m in sel)}",
                "som_gap_to_bound": _mean(bound_gaps),
                "wall_time_s": float(np.mean([float(m["som"]["wall_time"]) for m in sel])),
                "violations": int(sum(int(x["violations"]) for m in sel for x in m.values())),
            }
        )
    return table


def summarise_polygons(rows: list[Row], densities: tuple[int, ...]) -> list[dict[str, Any]]:
    inst = list(_by_key(rows).values())
    table = []
    for d in densities:
        ref = f"pyvrp_d{d}"
        sel = [m for m in inst if ref in m]
        table.append(
            {
                "samples_per_polygon": d,
                "instances": len(sel),
                "som/pyvrp": _mean_ratio(sel, "som", ref),
                "pure_som/pyvrp": _mean_ratio(sel, "som_pure", ref),
                "pyvrp_reward": _mean([float(m[ref]["reward"]) for m in sel]),
                "som_reward": _mean([float(m["som"]["reward"]) for m in sel]),
                "wall_time_s": _mean([float(m["som"]["wall_time"]) for m in sel]),
                "violations": int(sum(int(m[k]["violations"]) for m in sel for k in ("som", ref))),
            }
        )
    return table


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else float("nan")


def _mean_ratio(instances: list[dict[str, Row]], a: str, b: str) -> float:
    vals = [
        float(m[a]["reward"]) / float(m[b]["reward"])
        for m in instances
        if a in m and b in m and float(m[b]["reward"]) > 0
    ]
    return _mean(vals)


def _plot(point_table: list[dict], poly_table: list[dict], path: Path) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for lay, marker in (("uniform", "o"), ("clustered", "s")):
        sel = [r for r in point_table if r["layout"] == lay]
        for rob in sorted({r["robots"] for r in sel}):
            pts = [(r["points"], r["som/pyvrp"]) for r in sel if r["robots"] == rob]
            ax1.plot(*zip(*pts, strict=True), marker=marker, label=f"{lay}, {rob} robots")
    ax1.axhline(1.0, color="k", lw=0.8)
    ax1.set_xlabel("points")
    ax1.set_ylabel("SOM reward / PyVRP reward")
    ax1.set_title("(a) points, equal wall time")
    ax1.legend(fontsize=7)
    ax2.bar(
        [str(r["samples_per_polygon"]) for r in poly_table], [r["som/pyvrp"] for r in poly_table]
    )
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_xlabel("PyVRP candidate points per polygon")
    ax2.set_ylabel("SOM reward / PyVRP reward")
    ax2.set_title("(b) [S] §5.2 polygons, equal wall time")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def run(settings: Settings, opt: RunOptions) -> dict[str, list[dict[str, Any]]]:
    """Run (or resume) both parts, write rows_*.csv, summary.md and ratios.png under opt.out."""
    points, polys = _tasks(settings, opt)
    p_rows = run_tasks(
        opt.out / "rows_points.csv",
        points,
        functools.partial(point_task, settings=settings),
        opt.backend,
    )
    g_rows = run_tasks(
        opt.out / "rows_polygons.csv",
        polys,
        functools.partial(polygon_task, settings=settings),
        opt.backend,
    )
    pt, gt = summarise_points(p_rows), summarise_polygons(g_rows, settings.densities)
    _plot(pt, gt, opt.out / "ratios.png")
    head_p = _mean([r["ratio"] for r in ratio_rows(p_rows, "pyvrp")])
    text = (
        "# SOM solver vs PyVRP at equal wall time\n\n"
        f"SOM: {settings.restarts} restarts (one process), post-optimisation with "
        f"{settings.perturbations} perturbations, {opt.settings}. PyVRP gets the SOM's wall "
        "time. gap = 1 - reward / MILP optimum (instances the MILP proved optimal within its "
        f"{settings.milp_time:g} s); som_gap_to_bound = 1 - SOM reward / the MILP's upper "
        "bound (a bound on the SOM's gap where the MILP ran out of time).\n\n"
        f"![ratios](ratios.png)\n\n## (a) Points\n\nMean SOM / PyVRP over all instances: "
        f"**{head_p:.4f}**\n\n"
        + markdown_table(pt)
        + "\n## (b) [S] §5.2 polygons (depot at the centre)\n\n"
        + markdown_table(gt)
    )
    write_text(opt.out / "summary.md", text)
    print(markdown_table(pt))
    print(markdown_table(gt))
    return {"points": pt, "polygons": gt}


def main(argv: list[str] | None = None) -> dict[str, list[dict[str, Any]]]:
    opt = RunOptions.parse("som_vs_pyvrp", __doc__, argv, n_envs="seeds per setting")
    return run(QUICK if opt.quick else FULL, opt)


if __name__ == "__main__":
    main()
