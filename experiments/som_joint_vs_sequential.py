"""[S] Fig. 6a: joint multi-robot SOM vs sequential single-robot SOM for 2-6 robots whose budgets
sum to 2400, on the random environments of [S] §5.2.

    python -m experiments.som_joint_vs_sequential [--quick] [--n-envs 100] [--backend ray]
"""

from __future__ import annotations

from agents.som.baselines import plan_sequential
from agents.som.generator import EnvConfig
from agents.som.plan import Plan
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.problem import Problem
from experiments.som_common import Sweep, run_comparison

TOTAL_BUDGET = 2400.0


def team_env(robots: float) -> EnvConfig:
    return EnvConfig(n_robots=int(robots), budget=TOTAL_BUDGET / robots)


def joint(problem: Problem, cfg: SOMConfig) -> Plan:
    return SOMPlanner(cfg).plan(problem).plan


SWEEPS = [
    Sweep("robots", "number of robots (budgets sum to 2400)", (2, 3, 4, 5, 6), (2, 4, 6), team_env)
]


def main(argv: list[str] | None = None) -> dict[str, list[dict]]:
    return run_comparison(
        "som_joint_vs_sequential",
        "Joint vs sequential SOM ([S] Fig. 6a)",
        __doc__,
        SWEEPS,
        {"joint": joint, "sequential": plan_sequential},
        argv,
    )


if __name__ == "__main__":
    main()
