"""[S] Fig. 6b: SOM with reward duplication vs SOM that assumes uniform rewards, maximum reward
2-32 (budget 600, mean polygon size 40, plans scored with the true rewards).

    python -m experiments.som_rewards [--quick] [--n-envs 100] [--backend ray]
"""

from __future__ import annotations

from agents.som.baselines import plan_uniform
from agents.som.generator import EnvConfig
from experiments.som_common import Sweep, run_comparison
from experiments.som_joint_vs_sequential import joint


def reward_env(max_reward: float) -> EnvConfig:
    return EnvConfig.with_mean_radius(40.0, budget=600.0, max_reward=int(max_reward))


SWEEPS = [Sweep("max_reward", "maximum reward", (2, 4, 8, 16, 32), (2, 8, 32), reward_env)]


def main(argv: list[str] | None = None) -> dict[str, list[dict]]:
    return run_comparison(
        "som_rewards",
        "Reward-aware vs uniform-reward SOM ([S] Fig. 6b)",
        __doc__,
        SWEEPS,
        {"rewards": joint, "uniform": plan_uniform},
        argv,
    )


if __name__ == "__main__":
    main()
