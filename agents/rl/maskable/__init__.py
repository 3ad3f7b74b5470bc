"""MaskablePPO (sb3-contrib) behind the ``CameraSlots`` wrapper and its ``action_masks()``.

Each of the k_max slots names a camera or "none" (index K); repeated cameras count once, so an
action never selects more than k_max cameras. The masks rule out forbidden cameras (none by
default).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from sb3_contrib import MaskablePPO

from agents.rl.common.algorithm import ActionInterface, AlgorithmSpec
from agents.rl.common.features import CameraSetExtractor
from envs.scheduling.wrappers import CameraSlots


class SlotActions(ActionInterface):
    """``MultiDiscrete([K + 1] * k_max)`` slots → mask, as :class:`CameraSlots` maps them."""

    name = "slots"

    def wrap(self, env: gym.Env) -> gym.Env:
        return CameraSlots(env)

    def to_mask(self, action: Any, n_cameras: int, k_max: int) -> NDArray[np.int8]:
        slots = np.asarray(action, dtype=np.int64).reshape(k_max)
        mask = np.zeros(n_cameras, dtype=np.int8)
        mask[slots[slots < n_cameras]] = 1
        return mask

    def action_masks(self, n_cameras: int, k_max: int) -> NDArray[np.bool_]:
        return np.ones(k_max * (n_cameras + 1), dtype=bool)


ALGORITHMS = {
    "maskable_ppo": AlgorithmSpec(
        "maskable_ppo",
        MaskablePPO,
        "MultiInputPolicy",
        SlotActions(),
        {"features_extractor_class": CameraSetExtractor},
    )
}

__all__ = ["ALGORITHMS", "SlotActions"]
