"""``learned`` / ``learned_sampled``: the shipped hybrid PPO scheduler (procedural training).

The model (``agents/rl/models/ppo_hybrid_procedural``, trained by ``experiments.train_rl --algo
ppo_hybrid --env ManySensor/Procedural-v0``; config and figures in ``agents/rl/RESULTS.md``)
scores every camera from its own features, among them the calibrated scheduler's predictions
(:mod:`agents.rl.camera_features`, :mod:`agents.rl.actor_critic.scoring`). :meth:`act`
computes those features exactly as the training wrapper did: predict, act, then commit the
chosen cameras before the environment inserts their frames.

``learned`` takes the policy's most probable action each step; ``learned_sampled`` samples it
(torch seeded from the episode seed, so both are reproducible).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.rl.camera_features import CameraFeatureModel
from agents.rl.scheduler import RLPolicyScheduler
from envs.scheduling.model import SchedulingModel

DEFAULT_MODEL = "ppo_hybrid_procedural"


class LearnedScheduler(RLPolicyScheduler):
    """An ``ppo_hybrid`` model as a scheduler (module docstring).

    Args:
        model, deterministic, policy: as for :class:`~agents.rl.scheduler.RLPolicyScheduler`.
    """

    name = "learned"

    def __init__(
        self, model: str | Path = DEFAULT_MODEL, deterministic: bool = True, policy: Any = None
    ) -> None:
        super().__init__(model, deterministic, policy)
        self.features = CameraFeatureModel()
        space = self.policy.model.observation_space
        self._trained_cameras = space["camera_poses"].shape[0]
        self._trained_k_max = int(self.policy.model.action_space.k_max)

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        if model.n_cameras != self._trained_cameras:
            raise ValueError(
                f"the learned model was trained for {self._trained_cameras} cameras; this "
                f"design has {model.n_cameras}"
            )
        if model.k_max != self._trained_k_max:
            raise ValueError(
                f"the learned model was trained with k_max = {self._trained_k_max}; this "
                f"environment has k_max = {model.k_max} (train one for it)"
            )
        super().reset(model, seed)
        self.features.reset(model, seed)

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        shape = np.shape(observation.get("camera_poses"))
        if shape != (self.n_cameras, 9):
            raise ValueError(
                f"observation 'camera_poses' must have shape ({self.n_cameras}, 9), got {shape}"
            )
        augmented = self.features.observe(observation, model)
        mask = self.policy.act(augmented, self.n_cameras, self.k_max)
        self.features.commit(model, mask)
        return mask


class LearnedSampledScheduler(LearnedScheduler):
    """:class:`LearnedScheduler` sampling its policy (``deterministic=False``)."""

    name = "learned_sampled"

    def __init__(
        self, model: str | Path = DEFAULT_MODEL, deterministic: bool = False, policy: Any = None
    ) -> None:
        super().__init__(model, deterministic, policy)
