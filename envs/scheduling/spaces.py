"""The scheduling environment's action space: at most ``k_max`` of ``n`` cameras."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray


class CameraSelection(spaces.MultiBinary):
    """``MultiBinary(n)`` restricted to vectors with at most ``k_max`` ones.

    ``sample()`` draws the number of cameras uniformly from ``0 … k_max`` and then that many
    distinct cameras uniformly, so random agents and environment checkers only produce legal
    actions; ``contains`` rejects vectors with more than ``k_max`` ones.
    """

    def __init__(self, n: int, k_max: int, seed: int | np.random.Generator | None = None) -> None:
        if not 1 <= k_max <= n:
            raise ValueError(f"k_max must be in [1, {n}], got {k_max}")
        super().__init__(n, seed=seed)
        self.k_max = k_max

    def sample(self, mask: Any = None, probability: Any = None) -> NDArray[np.int8]:
        if mask is not None or probability is not None:
            raise NotImplementedError("CameraSelection.sample takes no mask or probability")
        count = int(self.np_random.integers(0, self.k_max + 1))
        chosen = self.np_random.choice(self.n, size=count, replace=False)
        action = np.zeros(self.n, dtype=np.int8)
        action[chosen] = 1
        return action

    def contains(self, x: Any) -> bool:
        return super().contains(x) and int(np.sum(x)) <= self.k_max

    def __repr__(self) -> str:
        return f"CameraSelection({self.n}, k_max={self.k_max})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, CameraSelection) and self.n == other.n and self.k_max == other.k_max
        )
