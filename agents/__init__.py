"""Schedulers for many-camera robots, RL baselines, and the SOM team planner.

:data:`SCHEDULERS` maps the names used by the experiments to scheduler classes; build one with
:func:`make_scheduler` (keyword arguments are the class's settings). Scheduler modules are
imported on first use, so ``import agents.som`` does not load the simulator or torch.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any

from envs.kernel_cache import refresh_kernel_cache

refresh_kernel_cache()  # the kernels' numba cache must match their sources

if TYPE_CHECKING:
    from agents.base import Scheduler

_SCHEDULER_CLASSES = {
    "ours": "agents.ucb_entropy:UCBEntropyScheduler",
    "round_robin": "agents.round_robin:RoundRobin",
    "kriegel": "agents.kriegel:KriegelScheduler",
    "random": "agents.random:RandomScheduler",
    "information_gain": "agents.ucb_entropy:InformationGainScheduler",
    "rl": "agents.rl:RLPolicyScheduler",
    "lookahead": "agents.lookahead:LookaheadScheduler",
    "calibrated": "agents.calibrated:CalibratedScheduler",
    "calibrated_lookahead": "agents.calibrated_lookahead:CalibratedLookaheadScheduler",
    "greedy_oracle": "agents.oracle:GreedyOracle",
    "learned": "agents.rl.learned:LearnedScheduler",
    "learned_sampled": "agents.rl.learned:LearnedSampledScheduler",
}
# Public names re-exported from the submodules, resolved lazily.
_EXPORTS = {
    "Scheduler": "agents.base:Scheduler",
    "InformationGainSettings": "agents.ucb_entropy:InformationGainSettings",
    "CalibratedSettings": "agents.calibrated:CalibratedSettings",
    **{path.split(":")[1]: path for path in _SCHEDULER_CLASSES.values()},
}


def _resolve(path: str) -> Any:
    module, attribute = path.split(":")
    return getattr(importlib.import_module(module), attribute)


class _SchedulerRegistry(Mapping[str, "type[Scheduler]"]):
    """Read-only name → scheduler class mapping that imports each class when first asked."""

    def __getitem__(self, name: str) -> type[Scheduler]:
        if name not in _SCHEDULER_CLASSES:
            raise KeyError(name)
        return _resolve(_SCHEDULER_CLASSES[name])

    def __iter__(self) -> Iterator[str]:
        return iter(_SCHEDULER_CLASSES)

    def __len__(self) -> int:
        return len(_SCHEDULER_CLASSES)


SCHEDULERS: Mapping[str, type[Scheduler]] = _SchedulerRegistry()


def make_scheduler(name: str, **settings: Any) -> Scheduler:
    """A scheduler by registry name; ``settings`` go to its constructor."""
    if name not in SCHEDULERS:
        raise ValueError(f"unknown scheduler {name!r}; known: {sorted(SCHEDULERS)}")
    return SCHEDULERS[name](**settings)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return _resolve(_EXPORTS[name])
    raise AttributeError(f"module 'agents' has no attribute {name!r}")


__all__ = ["SCHEDULERS", "make_scheduler", *sorted(_EXPORTS)]
