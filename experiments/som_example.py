"""Quick-start example: plan for 3 robots on a random [S] §5.2 environment and draw it.

    python -m experiments.som_example [--seed 0] [--out results/som_example]

Writes plan.png ([S] Fig. 4 style), problem.json and plan.json; with ``--compare`` also
methods.png, the same environment planned by the SOM and by each baseline.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from agents.som.baselines import plan_centroid, plan_greedy, plan_sequential, plan_uniform  # noqa: E402
from agents.som.generator import random_environment  # noqa: E402
from agents.som.io import save_plan, save_problem  # noqa: E402
from agents.som.plan import Plan  # noqa: E402
from agents.som.planner import SOMConfig, SOMPlanner  # noqa: E402
from agents.som.plotting import draw_plan, save_plan_figure  # noqa: E402
from envs.result_files import save_figure  # noqa: E402


def plan_and_draw(seed: int = 0, out: str | Path = "results/som_example") -> Plan:
    """Plan for the default 3-robot environment of ``seed`` and save figure and JSON to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    problem = random_environment(seed)
    result = SOMPlanner(SOMConfig(seed=seed)).plan(problem)
    save_problem(problem, out / "problem.json")
    save_plan(result.plan, out / "plan.json")
    save_plan_figure(problem, result.plan, out / "plan.png")
    print(
        f"reward {result.plan.reward:g} of {problem.total_reward:g}, costs "
        + ", ".join(f"{c:.0f}" for c in result.plan.costs)
        + f" (budgets 800), {result.epochs} epochs, {result.wall_time:.2f} s -> {out}/plan.png"
    )
    return result.plan


def compare_methods(seed: int = 0, out: str | Path = "results/som_example") -> dict[str, float]:
    """Draw the SOM plan next to the sequential, uniform-reward, centroid and greedy plans."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    problem = random_environment(seed)
    cfg = SOMConfig(seed=seed)
    plans = {
        "SOM (joint)": SOMPlanner(cfg).plan(problem).plan,
        "sequential": plan_sequential(problem, cfg),
        "uniform rewards": plan_uniform(problem, cfg),
        "centroids": plan_centroid(problem, cfg),
        "greedy": plan_greedy(problem),
    }
    fig, axes = plt.subplots(1, len(plans), figsize=(5 * len(plans), 5))
    for ax, (name, plan) in zip(axes, plans.items(), strict=True):
        draw_plan(problem, plan, ax, f"{name}: {plan.reward:g} / {problem.total_reward:g}")
    fig.tight_layout()
    save_figure(fig, out / "methods.png", dpi=90)
    plt.close(fig)
    return {name: plan.reward for name, plan in plans.items()}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("results/som_example"))
    ap.add_argument("--compare", action="store_true", help="also draw every baseline's plan")
    a = ap.parse_args(argv)
    plan_and_draw(a.seed, a.out)
    if a.compare:
        print(compare_methods(a.seed, a.out))


if __name__ == "__main__":
    main()
