"""``RLPolicyScheduler``: a trained RL model as a :class:`~agents.base.Scheduler`.

It lets the evaluation harness (:mod:`agents.episodes`, :mod:`experiments.harness`) run RL agents
with the same seeds and metrics as the other schedulers. Registered as ``"rl"`` in
:data:`agents.SCHEDULERS`;
``AgentSpec("ppo", "rl", {"model": "results/train_rl/ppo_LadderScan_seed0"})`` evaluates a run,
and ``--agents rl`` in ``experiments.compare_schedulers`` uses the shipped LadderScan PPO model
(on that experiment's environment settings: a model evaluated on settings other than those it
was trained on triggers a warning; ``experiments.eval_rl`` evaluates on the trained ones).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from envs.scheduling.model import SchedulingModel

DEFAULT_MODEL = "ppo_LadderScan"


class RLPolicyScheduler(Scheduler):
    """Acts with a saved RL model (observation → camera mask).

    Args:
        model: a run or model folder, or the name of a model in ``agents/rl/models``.
        deterministic: use the policy's most probable action (True, SB3's usual evaluation) or
            sample it; sampling draws from torch's generator (DQN's ε-greedy from the policy's
            own), seeded from the episode seed at :meth:`reset`, so it is reproducible too. The
            shipped LadderScan models do much better sampled than with their mode
            (``agents/rl/RESULTS.md``).
        policy: an already loaded :class:`~agents.rl.common.policy.ActingPolicy` (e.g. the
            model being trained); overrides ``model``.
    """

    name = "rl"

    def __init__(
        self,
        model: str | Path = DEFAULT_MODEL,
        deterministic: bool = True,
        policy: Any = None,
    ) -> None:
        super().__init__()
        if policy is None:
            from agents.rl.common.policy import ActingPolicy

            policy = ActingPolicy.load(model, deterministic=deterministic)
        self.policy = policy
        self._warned = False

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        differences = self.policy.mismatches(model.config)
        if differences and not self._warned:
            self._warned = True
            warnings.warn(
                f"RL model evaluated on other environment settings than it was trained on "
                f"(key: (trained, now)) {differences}; experiments.eval_rl uses the trained ones",
                stacklevel=2,
            )
        if not self.policy.deterministic:
            self.policy.seed(seed)

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        return self.policy.act(observation, self.n_cameras, self.k_max)
