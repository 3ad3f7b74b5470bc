"""DQN behind the ``DiscreteCamera`` wrapper: one camera per step (k_max = 1)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3 import DQN

from agents.rl.common.algorithm import ActionInterface, AlgorithmSpec
from agents.rl.common.features import CameraSetExtractor
from envs.scheduling.wrappers import DiscreteCamera


class DiscreteActions(ActionInterface):
    """``Discrete(K)`` camera index → one-hot mask, as :class:`DiscreteCamera` maps it."""

    name = "discrete"
    required_k_max = 1

    def wrap(self, env: gym.Env) -> gym.Env:
        return DiscreteCamera(env)

    def to_mask(self, action: Any, n_cameras: int, k_max: int) -> NDArray[np.int8]:
        mask = np.zeros(n_cameras, dtype=np.int8)
        mask[int(np.asarray(action).item())] = 1
        return mask


ALGORITHMS = {
    "dqn": AlgorithmSpec(
        "dqn",
        DQN,
        "MultiInputPolicy",
        DiscreteActions(),
        {"features_extractor_class": CameraSetExtractor},
    )
}

__all__ = ["ALGORITHMS", "DiscreteActions"]
