"""Sampled RL evaluation depends on the episode seed only, not on global random state."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from agents.rl.common.trainer import train
from agents.rl.scheduler import RLPolicyScheduler
from tests.test_rl_training import _episode, tiny_config


def test_sampled_dqn_ignores_numpy_global_state(tmp_path: Path) -> None:
    run = tmp_path / "dqn"
    train(tiny_config("dqn", n_timesteps=50, eval_freq=0), run, progress=False)
    scheduler = RLPolicyScheduler(run, deterministic=False)
    scheduler.policy.model.exploration_rate = 0.5  # ε-greedy visible within a 10-step episode
    results = []
    for noise in (0, 1, 2):
        np.random.seed(noise)  # noqa: NPY002  (stands for other users of the global generator)
        results.append(_episode(lambda: scheduler, seed=3).ig_per_step)
    assert results[0] == results[1] == results[2]
