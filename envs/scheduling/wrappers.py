"""Action wrappers of the scheduling environment for agents that want other action spaces.

- :class:`DiscreteCamera`: ``Discrete(K)`` (one camera per step; needs ``k_max == 1``), e.g. DQN;
  with ``forbidden`` cameras ``Discrete(K − F)`` over the allowed ones, since DQN has no masks.
- :class:`TopKScores`: ``Box(K)`` scores, the ``k_max`` highest are acquired, e.g. PPO/A2C with a
  Gaussian policy.
- :class:`CameraSlots`: ``MultiDiscrete([K + 1] * k_max)``, each slot names a camera or "none"
  (value K); repeated cameras count once, so no action exceeds ``k_max``. Its
  ``action_masks()`` serves sb3-contrib's MaskablePPO.

:class:`CameraSlots` takes ``forbidden`` camera indices that its ``action_masks()`` rule out (and
that it rejects), e.g. to model broken cameras; :class:`DiscreteCamera` leaves them out of its
action space.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray


def _scheduling_env(env: gym.Env) -> Any:
    inner = env.unwrapped
    if not hasattr(inner, "validate_action") or not hasattr(inner, "k_max"):
        raise TypeError(f"expects a SensorSchedulingEnv, got {type(inner).__name__}")
    return inner


def _forbidden_set(forbidden: Sequence[int], n_cameras: int) -> frozenset[int]:
    bad = [k for k in forbidden if not 0 <= int(k) < n_cameras]
    if bad:
        raise ValueError(f"forbidden camera indices must be in [0, {n_cameras - 1}], got {bad}")
    return frozenset(int(k) for k in forbidden)


class DiscreteCamera(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Discrete(A)``: the action indexes the one camera to acquire among the A allowed ones.

    Without ``forbidden`` cameras, action k is camera k (A = K). With them, action a is camera
    ``cameras[a]``, the allowed cameras in increasing order, so every action in the space is
    valid: DQN and random sampling (Gymnasium's and SB3's checkers) know no masks.
    """

    def __init__(self, env: gym.Env, forbidden: Sequence[int] = ()) -> None:
        # Recording the arguments puts this wrapper in ``env.spec``, which Gymnasium's checker
        # and ``gym.make(env.spec)`` need to recreate the wrapped environment.
        gym.utils.RecordConstructorArgs.__init__(self, forbidden=tuple(forbidden))
        gym.ActionWrapper.__init__(self, env)
        inner = _scheduling_env(env)
        if inner.k_max != 1:
            raise ValueError(f"DiscreteCamera needs k_max = 1, the env has k_max = {inner.k_max}")
        self.n_cameras: int = inner.n_cameras
        self.forbidden = _forbidden_set(forbidden, self.n_cameras)
        self.cameras = np.array([k for k in range(self.n_cameras) if k not in self.forbidden])
        if not len(self.cameras):
            raise ValueError("forbidden leaves no camera to choose")
        self.action_space = spaces.Discrete(len(self.cameras))

    def action(self, action: Any) -> NDArray[np.int8]:
        a = int(np.asarray(action).item())
        if not 0 <= a < len(self.cameras):
            raise ValueError(f"action must be in [0, {len(self.cameras) - 1}], got {a}")
        mask = np.zeros(self.n_cameras, dtype=np.int8)
        mask[self.cameras[a]] = 1
        return mask

    def action_masks(self) -> NDArray[np.bool_]:
        """(A,) all True: the forbidden cameras are not in the action space."""
        return np.ones(len(self.cameras), dtype=bool)


class TopKScores(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Box(-1, 1, (K,))`` scores; the ``k_max`` highest-scoring cameras are acquired.

    Ties go to the lower camera index, so the mapping is deterministic.
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)  # see DiscreteCamera
        gym.ActionWrapper.__init__(self, env)
        inner = _scheduling_env(env)
        self.n_cameras: int = inner.n_cameras
        self.k_max: int = inner.k_max
        self.action_space = spaces.Box(-1.0, 1.0, (self.n_cameras,), dtype=np.float32)

    def action(self, action: Any) -> NDArray[np.int8]:
        scores = np.asarray(action, dtype=np.float64)
        if scores.shape != (self.n_cameras,) or not np.all(np.isfinite(scores)):
            raise ValueError(
                f"action must be {self.n_cameras} finite scores, got shape {scores.shape}"
            )
        chosen = np.argsort(-scores, kind="stable")[: self.k_max]
        mask = np.zeros(self.n_cameras, dtype=np.int8)
        mask[chosen] = 1
        return mask


class CameraSlots(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``MultiDiscrete([K + 1] * k_max)``: each slot picks a camera, or K for none."""

    def __init__(self, env: gym.Env, forbidden: Sequence[int] = ()) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, forbidden=tuple(forbidden))  # see above
        gym.ActionWrapper.__init__(self, env)
        inner = _scheduling_env(env)
        self.n_cameras: int = inner.n_cameras
        self.k_max: int = inner.k_max
        self.forbidden = _forbidden_set(forbidden, self.n_cameras)
        self.action_space = spaces.MultiDiscrete([self.n_cameras + 1] * self.k_max)

    def action(self, action: Any) -> NDArray[np.int8]:
        slots = np.asarray(action, dtype=np.int64).reshape(-1)
        if slots.shape != (self.k_max,) or np.any((slots < 0) | (slots > self.n_cameras)):
            raise ValueError(
                f"action must be {self.k_max} slot values in [0, {self.n_cameras}] "
                f"({self.n_cameras} = none), got {np.asarray(action).tolist()}"
            )
        chosen = {int(k) for k in slots if k < self.n_cameras}
        if chosen & self.forbidden:
            raise ValueError(f"cameras {sorted(chosen & self.forbidden)} are forbidden")
        mask = np.zeros(self.n_cameras, dtype=np.int8)
        mask[sorted(chosen)] = 1
        return mask

    def action_masks(self) -> NDArray[np.bool_]:
        """(k_max·(K + 1),) per slot: True for allowed cameras and for "none"."""
        slot = np.ones(self.n_cameras + 1, dtype=bool)
        slot[list(self.forbidden)] = False
        return np.tile(slot, self.k_max)
