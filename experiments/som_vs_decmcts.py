"""[S] Fig. 11: SOM (continuous regions) vs Dec-MCTS on a roadmap with vertices sampled in the
regions, for several roadmap sizes. One random [S] §5.2 environment, 3 robots with fixed starts
near the centre and free ends, budget 800; a new roadmap per trial.

    python -m experiments.som_vs_decmcts [--quick] [--n-envs TRIALS] [--backend ray]
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from agents.som.decmcts import DecMCTS, DecMCTSConfig
from agents.som.generator import random_environment
from agents.som.io import problem_from_dict
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.prm import build_roadmap
from agents.som.problem import PathMode, Problem, Robot
from envs.result_files import markdown_table, write_text
from experiments.som_common import (
    Row,
    RunOptions,
    Task,
    boxplot,
    paired_test,
    run_tasks,
)

NAME = "som_vs_decmcts"
ENV_SEED = 0
STARTS = ((450.0, 500.0), (500.0, 550.0), (550.0, 500.0))


def problem() -> Problem:
    robots = tuple(Robot(1.0, 800.0, PathMode.FIXED_START, start=s) for s in STARTS)
    return random_environment(ENV_SEED).with_robots(robots)


def run_task(task: Task) -> list[Row]:
    """One trial; the task's ``problem`` (problem-file data) if it has one, else :func:`problem`."""
    prob = problem_from_dict(task["problem"]) if "problem" in task else problem()
    total = prob.total_reward
    if task["method"] == "som":
        cfg = SOMConfig(sigma0=task["sigma0"], delta=task["delta"], seed=task["trial"])
        res = SOMPlanner(cfg).plan(prob)
        plan, wall = res.plan, res.wall_time
    else:
        t0 = time.perf_counter()
        roadmap = build_roadmap(prob, task["prm"], seed=task["trial"])
        cfg = dataclasses.replace(DecMCTSConfig(**task["mcts"]), seed=task["trial"])
        plan = DecMCTS(prob, roadmap, cfg).solve()
        wall = time.perf_counter() - t0
    return [
        {
            "key": task["key"],
            "trial": task["trial"],
            "method": task["method"],
            "prm": task["prm"],
            "reward": plan.reward,
            "total": total,
            "ratio": plan.reward / total,
            "wall_s": wall,
        }
    ]


def make_tasks(n_trials: int, sizes: tuple[int, ...], base: Task) -> list[Task]:
    """SOM trials and Dec-MCTS trials per roadmap size, each with the shared ``base`` fields."""
    tasks = [
        {"key": f"som_t{t}", "method": "som", "prm": 0, "trial": t, **base} for t in range(n_trials)
    ]
    return tasks + [
        {"key": f"mcts_v{v}_t{t}", "method": "decmcts", "prm": v, "trial": t, **base}
        for v in sizes
        for t in range(n_trials)
    ]


def summarise(rows: list[Row], sizes: tuple[int, ...], png: Path) -> list[Row]:
    """Per roadmap size: mean reward ratios, SOM wins and the one-sided paired t-test (paired
    by trial), and the box plot of both methods (SOM repeated for reference) written to ``png``."""

    def ratios(method: str, prm: int | None = None) -> np.ndarray:
        sel = [r for r in rows if r["method"] == method and (prm is None or int(r["prm"]) == prm)]
        return np.array([float(r["ratio"]) for r in sorted(sel, key=lambda r: int(r["trial"]))])

    som = ratios("som")
    summary = []
    for v in sizes:
        mc = ratios("decmcts", v)
        walls = [
            float(r["wall_s"]) for r in rows if r["method"] == "decmcts" and int(r["prm"]) == v
        ]
        summary.append(
            {
                "prm_vertices": v,
                "mean_som": float(som.mean()),
                "mean_decmcts": float(mc.mean()),
                "som_wins": int(np.sum(som > mc)),
                "p_one_sided": paired_test(som, mc),
                "mean_decmcts_wall_s": float(np.mean(walls)),
            }
        )
    plot_rows = [dict(r, prm=v) for r in rows if r["method"] == "som" for v in sizes]
    plot_rows += [r for r in rows if r["method"] == "decmcts"]
    boxplot(
        plot_rows,
        "prm",
        ("som", "decmcts"),
        png,
        "roadmap vertices (Dec-MCTS); SOM repeated for reference",
    )
    return summary


def main(argv: list[str] | None = None) -> list[Row]:
    opt = RunOptions.parse(NAME, __doc__, argv, n_envs="number of trials (roadmaps)")
    n_trials = opt.n_envs or (3 if opt.quick else 10)
    sizes = (50, 200) if opt.quick else (50, 100, 200, 400, 800)
    mcts = {"rounds": 10, "iterations": 60} if opt.quick else {"rounds": 60, "iterations": 200}
    base = {"sigma0": opt.sigma0, "delta": opt.delta, "mcts": mcts}
    tasks = make_tasks(n_trials, sizes, base)
    rows = run_tasks(opt.out / "rows.csv", tasks, run_task, opt.backend)
    summary = summarise(rows, sizes, opt.out / "som_vs_decmcts.png")
    som_wall = np.mean([float(r["wall_s"]) for r in rows if r["method"] == "som"])
    text = (
        f"# SOM vs Dec-MCTS ([S] Fig. 11)\n\nEnvironment seed {ENV_SEED}, 3 robots with fixed "
        f"starts {STARTS}, free ends, budget 800; {n_trials} trials (SOM seeds; Dec-MCTS: new "
        f"roadmap and seed per trial), SOM {opt.settings} (mean wall time {som_wall:.2f} s), "
        f"Dec-MCTS {mcts}. p = one-sided paired t-test for SOM > Dec-MCTS (paired by trial)."
        f"\n\n![som vs decmcts](som_vs_decmcts.png)\n\n" + markdown_table(summary)
    )
    write_text(opt.out / "summary.md", text)
    print(text)
    return summary


if __name__ == "__main__":
    main()
