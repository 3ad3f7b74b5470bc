"""Random: ``k_max`` distinct cameras drawn uniformly each step."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Scheduler
from envs.scheduling.model import SchedulingModel


class RandomScheduler(Scheduler):
    """Uniformly random ``k_max`` distinct cameras per step (seeded)."""

    name = "random"

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        count = min(self.k_max, self.n_cameras)
        return self._mask(self.rng.choice(self.n_cameras, size=count, replace=False))
