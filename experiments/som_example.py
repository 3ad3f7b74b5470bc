"""Quick-start example: plan for 3 robots on a random [S] §5.2 environment and draw it.

    python -m experiments.som_example [--seed 0] [--out results/som_example]

Writes plan.png ([S] Fig. 4 style), problem.json and plan.json.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.som.generator import random_environment
from agents.som.io import save_plan, save_problem
from agents.som.plan import Plan
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.plotting import save_plan_figure


def plan_and_draw(seed: int = 0, out: str | Path = "results/som_example") -> Plan:
    """Plan for the default 3-robot environment of ``seed`` and save figure and JSON to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    problem = random_environment(seed)
    result = SOMPlanner(SOMConfig(seed=seed)).plan(problem)
    save_problem(problem, out / "problem.json")
    save_plan(result.plan, out / "plan.json")
    save_plan_figure(problem, result.plan, str(out / "plan.png"))
    print(
        f"reward {result.plan.reward:g} of {problem.total_reward:g}, costs "
        + ", ".join(f"{c:.0f}" for c in result.plan.costs)
        + f" (budgets 800), {result.epochs} epochs, {result.wall_time:.2f} s -> {out}/plan.png"
    )
    return result.plan


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("results/som_example"))
    a = ap.parse_args(argv)
    plan_and_draw(a.seed, a.out)


if __name__ == "__main__":
    main()
