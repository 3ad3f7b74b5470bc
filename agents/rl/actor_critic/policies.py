"""Actor-critic policy on the native ``CameraSelection`` (MultiBinary(K), ≤ k_max ones) action.

PPO and A2C use it as is: the policy network outputs K logits and the action distribution is
:class:`~agents.rl.actor_critic.distributions.CappedBernoulliDistribution`, so sampled and
deterministic actions never select more than k_max cameras and log-probabilities are exact
(no post-hoc clipping of bits that would make the executed action differ from the sampled one).
"""

from __future__ import annotations

from typing import Any

from gymnasium import spaces
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.type_aliases import Schedule

from agents.rl.actor_critic.distributions import CappedBernoulliDistribution
from agents.rl.common.features import CameraSetExtractor


class CameraSelectionPolicy(MultiInputActorCriticPolicy):
    """``MultiInputActorCriticPolicy`` with :class:`CameraSetExtractor` and capped Bernoulli bits.

    The action space must carry ``k_max`` (``envs.scheduling.spaces.CameraSelection`` does).
    Other arguments as in Stable-Baselines3's ``ActorCriticPolicy``.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.MultiBinary,
        lr_schedule: Schedule,
        **kwargs: Any,
    ) -> None:
        if not hasattr(action_space, "k_max") or not hasattr(action_space, "n"):
            raise TypeError(
                f"CameraSelectionPolicy needs a CameraSelection action space, got {action_space}"
            )
        kwargs.setdefault("features_extractor_class", CameraSetExtractor)
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)

    def _build(self, lr_schedule: Schedule) -> None:
        self.action_dist = CappedBernoulliDistribution(
            int(self.action_space.n), int(self.action_space.k_max)
        )
        super()._build(lr_schedule)
