"""What a SOM run returns: the best plan with its per-epoch history, and what the per-epoch
callback of :meth:`agents.som.SOMPlanner.plan` receives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from agents.som.plan import Plan

__all__ = ["Callback", "EpochInfo", "SOMResult"]


@dataclass(frozen=True)
class EpochInfo:
    """What the per-epoch callback receives (rewards in problem units, time in seconds)."""

    epoch: int
    sigma: float
    reward: float
    best_reward: float
    elapsed: float


@dataclass(frozen=True)
class SOMResult:
    """Best feasible plan and the run's history (one entry per epoch, index 0 = epoch 1).

    ``best_epoch``: last epoch that improved the best reward (0: the initial network);
    ``converged_epoch``: first epoch at which the convergence test held (``None``: never);
    ``som_reward``: the SOM's reward before post-optimisation; ``seed``: the seed of the run that
    gave the plan (of the best restart); ``wall_time`` covers all restarts.
    """

    plan: Plan
    best_history: tuple[float, ...]
    reward_history: tuple[float, ...]
    epochs: int
    best_epoch: int
    converged_epoch: int | None
    stop_reason: str
    wall_time: float
    som_reward: float
    seed: int


Callback = Callable[[EpochInfo], bool | None]
