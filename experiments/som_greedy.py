"""Long-horizon SOM vs the myopic greedy planner over the robots' budget, on the random
environments of [S] §5.2 (3 robots, closed loops).

    python -m experiments.som_greedy [--quick] [--n-envs 100] [--backend ray]
"""

from __future__ import annotations

from agents.som.baselines import plan_greedy
from agents.som.generator import EnvConfig
from agents.som.plan import Plan
from agents.som.planner import SOMConfig
from agents.som.problem import Problem
from experiments.som_common import Sweep, run_comparison
from experiments.som_joint_vs_sequential import joint


def budget_env(budget: float) -> EnvConfig:
    return EnvConfig(budget=budget)


def greedy(problem: Problem, cfg: SOMConfig) -> Plan:
    """The greedy planner is deterministic and has no SOM parameters; ``cfg`` is unused."""
    return plan_greedy(problem)


SWEEPS = [Sweep("budget", "budget per robot", (400, 800, 1200), (400, 1200), budget_env)]


def main(argv: list[str] | None = None) -> dict[str, list[dict]]:
    return run_comparison(
        "som_greedy", "SOM vs greedy", __doc__, SWEEPS, {"som": joint, "greedy": greedy}, argv
    )


if __name__ == "__main__":
    main()
