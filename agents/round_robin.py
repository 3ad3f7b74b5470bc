"""Round-robin: cameras in a fixed circular order, ``k_max`` per step."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from envs.scheduling.model import SchedulingModel


class RoundRobin(Scheduler):
    """Acquires cameras ``0, 1, …, K-1, 0, …`` in turn, ``k_max`` per step.

    Every camera is visited once per ``ceil(K / k_max)`` steps.
    """

    name = "round_robin"

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        self._next = 0

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        count = min(self.k_max, self.n_cameras)
        cameras = (self._next + np.arange(count)) % self.n_cameras
        self._next = int((self._next + count) % self.n_cameras)
        return self._mask(cameras)
