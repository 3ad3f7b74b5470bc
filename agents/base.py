"""The scheduler interface every sensor-scheduling agent implements.

A scheduler sees the environment's observation and, if it wants, the environment's model
(:class:`~envs.scheduling.model.SchedulingModel`: map, camera poses, sensor model,
self-occlusion queries). Each step it returns a camera mask of shape (K,) with at most
``model.k_max`` ones.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.scheduling.model import SchedulingModel


class Scheduler(ABC):
    """Base class of the schedulers.

    Subclasses implement :meth:`act`; :meth:`reset` is called at the start of every episode
    with the episode's seed, and every random choice of the scheduler must come from
    ``self.rng`` so that the same seed gives the same decisions.
    """

    #: Short name used in tables and plots.
    name: str = "scheduler"

    def __init__(self) -> None:
        self.rng = np.random.default_rng(0)
        self.n_cameras = 0
        self.k_max = 1

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        """Start an episode: forget per-episode state and reseed."""
        self.rng = np.random.default_rng(seed)
        self.n_cameras = model.n_cameras
        self.k_max = model.k_max

    @abstractmethod
    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        """(K,) int8 camera mask for this step."""

    def declared_planning_time(self) -> float | None:
        """Planning time (s) to charge per step in compute-aware time, or None to measure it."""
        return None

    def _mask(self, cameras: Any) -> NDArray[np.int8]:
        mask = np.zeros(self.n_cameras, dtype=np.int8)
        mask[np.asarray(cameras, dtype=np.int64)] = 1
        return mask
