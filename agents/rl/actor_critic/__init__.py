"""PPO and A2C on the native ``CameraSelection`` action (capped Bernoulli policy)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3 import A2C, PPO

from agents.rl.actor_critic.distributions import CappedBernoulliDistribution
from agents.rl.actor_critic.policies import CameraSelectionPolicy
from agents.rl.common.algorithm import ActionInterface, AlgorithmSpec


class NativeActions(ActionInterface):
    """No wrapper: the policy outputs the (K,) mask itself."""

    name = "native"

    def wrap(self, env: gym.Env) -> gym.Env:
        return env

    def to_mask(self, action: Any, n_cameras: int, k_max: int) -> NDArray[np.int8]:
        mask = np.rint(np.asarray(action, dtype=np.float64)).astype(np.int8).reshape(n_cameras)
        if int(mask.sum()) > k_max:
            raise ValueError(f"policy selected {int(mask.sum())} cameras, k_max = {k_max}")
        return mask


ALGORITHMS = {
    name: AlgorithmSpec(name, cls, CameraSelectionPolicy, NativeActions())
    for name, cls in (("ppo", PPO), ("a2c", A2C))
}

__all__ = ["ALGORITHMS", "CameraSelectionPolicy", "CappedBernoulliDistribution", "NativeActions"]
