"""PPO and A2C on the native ``CameraSelection`` action (capped Bernoulli policy).

``ppo_hybrid``: PPO with the per-camera :class:`~agents.rl.actor_critic.scoring.
CameraScoringPolicy` on observations with the calibrated predictor's features
(:class:`~agents.rl.camera_features.CalibratedFeatures`), for training on many scenes.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3 import A2C, PPO

from agents.rl.actor_critic.distributions import CappedBernoulliDistribution
from agents.rl.actor_critic.policies import CameraSelectionPolicy
from agents.rl.actor_critic.scoring import CameraScoringPolicy
from agents.rl.camera_features import CalibratedFeatures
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


class FeatureActions(NativeActions):
    """Native actions on an env whose observation carries the calibrated features."""

    name = "native_features"

    def wrap(self, env: gym.Env) -> gym.Env:
        return CalibratedFeatures(env)


ALGORITHMS = {
    name: AlgorithmSpec(name, cls, CameraSelectionPolicy, NativeActions())
    for name, cls in (("ppo", PPO), ("a2c", A2C))
}
ALGORITHMS["ppo_hybrid"] = AlgorithmSpec(
    "ppo_hybrid", PPO, CameraScoringPolicy, FeatureActions(), scheduler="learned"
)

__all__ = [
    "ALGORITHMS",
    "CameraScoringPolicy",
    "CameraSelectionPolicy",
    "CappedBernoulliDistribution",
    "FeatureActions",
    "NativeActions",
]
