"""Reinforcement-learning baselines for the sensor-scheduling environment.

- :mod:`agents.rl.algorithms`: the trainable algorithms (PPO, A2C, MaskablePPO, DQN) and how each
  meets the env's action space; :mod:`agents.rl.common`: features extractor, configuration,
  environments, logs, checkpoints, training loop.
- :class:`RLPolicyScheduler`: a saved model as a scheduler of the evaluation harness.
- ``hyperparams/<algo>.yaml``: hyperparameters per algorithm and environment id;
  ``models/``: trained models shipped with the package (see ``RESULTS.md``).

Training and evaluation: ``python -m experiments.train_rl`` and ``python -m experiments.eval_rl``.
Heavy imports (torch, Stable-Baselines3) happen only when a model is built or loaded.
"""

from agents.rl.scheduler import RLPolicyScheduler

__all__ = ["RLPolicyScheduler"]
