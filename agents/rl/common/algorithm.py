"""How an RL algorithm meets the scheduling environment: its class, policy and action interface.

The environment's native action is a ``CameraSelection`` mask (K,) with at most k_max ones. An
:class:`ActionInterface` says which wrapper of ``envs.scheduling.wrappers`` (if any) the agent is
trained behind, how a policy output becomes the native mask (so a saved model acts in the
evaluation harness exactly as it acted in training) and which ``action_masks()`` it needs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy


class ActionInterface(ABC):
    """Policy action ↔ native camera mask for one family of algorithms."""

    #: Name stored in a run's config.
    name: str = "interface"
    #: The only k_max the wrapper supports (None = any); checked when a config is validated.
    required_k_max: int | None = None

    @abstractmethod
    def wrap(self, env: gym.Env) -> gym.Env:
        """The environment as the agent sees it during training."""

    @abstractmethod
    def to_mask(self, action: Any, n_cameras: int, k_max: int) -> NDArray[np.int8]:
        """(K,) int8 native mask for one policy action (the wrapper's mapping)."""

    def action_masks(self, n_cameras: int, k_max: int) -> NDArray[np.bool_] | None:
        """Mask of allowed policy actions for masked algorithms, else None."""
        return None


@dataclass(frozen=True)
class AlgorithmSpec:
    """An algorithm by name: SB3 class, policy, action interface, default policy kwargs, and
    the registry name of the scheduler that acts with a loaded policy (its constructor takes
    ``policy=``; ``"learned"`` computes the calibrated features the policy was trained on)."""

    name: str
    algorithm: type[BaseAlgorithm]
    policy: str | type[BasePolicy]
    actions: ActionInterface
    policy_defaults: dict[str, Any] = field(default_factory=dict)
    scheduler: str = "rl"

    @property
    def off_policy(self) -> bool:
        """True for replay-buffer algorithms (DQN), whose checkpoints include the buffer."""
        return issubclass(self.algorithm, OffPolicyAlgorithm)
