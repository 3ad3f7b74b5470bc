"""Schedulers for many-camera robots, RL baselines, and the SOM team planner.

:data:`SCHEDULERS` maps the names used by the experiments to scheduler classes; build one with
:func:`make_scheduler` (keyword arguments are the class's settings).
"""

from __future__ import annotations

from typing import Any

from agents.base import Scheduler
from agents.kriegel import KriegelScheduler
from agents.lookahead import LookaheadScheduler
from agents.random import RandomScheduler
from agents.rl import RLPolicyScheduler
from agents.round_robin import RoundRobin
from agents.ucb_entropy import (
    InformationGainScheduler,
    InformationGainSettings,
    UCBEntropyScheduler,
)

SCHEDULERS: dict[str, type[Scheduler]] = {
    "ours": UCBEntropyScheduler,
    "round_robin": RoundRobin,
    "kriegel": KriegelScheduler,
    "random": RandomScheduler,
    "information_gain": InformationGainScheduler,
    "rl": RLPolicyScheduler,
    "lookahead": LookaheadScheduler,
}


def make_scheduler(name: str, **settings: Any) -> Scheduler:
    """A scheduler by registry name; ``settings`` go to its constructor."""
    if name not in SCHEDULERS:
        raise ValueError(f"unknown scheduler {name!r}; known: {sorted(SCHEDULERS)}")
    return SCHEDULERS[name](**settings)


__all__ = [
    "SCHEDULERS",
    "InformationGainScheduler",
    "InformationGainSettings",
    "KriegelScheduler",
    "RandomScheduler",
    "RoundRobin",
    "Scheduler",
    "UCBEntropyScheduler",
    "make_scheduler",
]
