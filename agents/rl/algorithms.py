"""Registry of the RL algorithms trainable on the scheduling environment.

- ``ppo``, ``a2c``: native ``CameraSelection`` action, capped-Bernoulli policy
  (:mod:`agents.rl.actor_critic`).
- ``maskable_ppo``: sb3-contrib MaskablePPO behind ``CameraSlots`` with ``action_masks()``
  (:mod:`agents.rl.maskable`).
- ``dqn``: DQN behind ``DiscreteCamera`` (k_max = 1) (:mod:`agents.rl.dqn`).
"""

from __future__ import annotations

from agents.rl import actor_critic, dqn, maskable
from agents.rl.common.algorithm import AlgorithmSpec

ALGORITHMS: dict[str, AlgorithmSpec] = {
    **actor_critic.ALGORITHMS,
    **maskable.ALGORITHMS,
    **dqn.ALGORITHMS,
}
