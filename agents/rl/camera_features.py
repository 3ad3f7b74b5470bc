"""Per-camera, scene-agnostic observation features from the calibrated scheduler's predictor.

A learned scheduler that must work on scenes it has never seen cannot rely on camera indices
(camera k looks at different things in different scenes). This module adds, per camera, what
the calibrated scheduler (:mod:`agents.calibrated`) predicts about the next frame, so that a
policy can be a function of each camera's own features (a hybrid of the informed scheduler and
RL). Key ``camera_features`` (K, 5), float32, each column dimensionless:

0. ``information_relative``: predicted information gain I_k (bits, :meth:`CalibratedScheduler.
   information`) over the largest of this step, max_j I_j (0 when no camera predicts any);
1. ``information_share``: I_k / Σ_j I_j;
2. ``information_log``: log10(1 + I_k) / 6, the gain's magnitude (10⁶ bits → 1), clipped to [0, 2];
3. ``information_rank``: rank of I_k among the K cameras over K − 1 (0 = most informative);
4. ``return_probability``: mean over pixel blocks of the return model's probability that the
   camera's pixels return a point (:mod:`agents.return_model`, learned from the camera's own
   frames as the map reveals them).

Uses and steps since the last use are already in the environment's ``camera_summaries``.

The predictor learns from the cameras that were actually acquired: :meth:`CameraFeatureModel.
commit` must see each step's camera mask before the environment inserts the frames (the return
model fingerprints the acquired rays before and after the insertion). :class:`CalibratedFeatures`
does this in training (a ``gym.Wrapper``); :class:`~agents.rl.learned.LearnedScheduler` does the
same in ``act()``, with the same seed, so both compute the same features on the same map.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from agents.calibrated import CalibratedScheduler
from envs.scheduling.model import SchedulingModel

FEATURE_KEY = "camera_features"
FEATURES = (
    "information_relative",
    "information_share",
    "information_log",
    "information_rank",
    "return_probability",
)
LOG_SCALE = 6.0  # log10 bits: a predicted gain of 10⁶ bits has information_log = 1
LOG_CLIP = 2.0


def camera_features(
    information: NDArray[np.float64], returns: NDArray[np.float64]
) -> NDArray[np.float32]:
    """(K, 5) features (module docstring) from predicted gains (K,) in bits and return
    probabilities (K,) in [0, 1]."""
    information = np.maximum(np.asarray(information, dtype=np.float64), 0.0)
    k = len(information)
    top, total = information.max(initial=0.0), information.sum()
    relative = information / top if top > 0 else np.zeros(k)
    share = information / total if total > 0 else np.zeros(k)
    magnitude = np.minimum(np.log10(1.0 + information) / LOG_SCALE, LOG_CLIP)
    order = np.argsort(-information, kind="stable")
    rank = np.empty(k)
    rank[order] = np.arange(k)
    rank = rank / max(k - 1, 1)
    return np.column_stack([relative, share, magnitude, rank, returns]).astype(np.float32)


class CalibratedPredictor(CalibratedScheduler):
    """The calibrated scheduler's prediction and return model, with the choice left to others.

    :meth:`predict` scores every camera (after learning from the last committed step);
    :meth:`commit` records the cameras that are about to be acquired.
    """

    name = "calibrated_predictor"

    def predict(self, model: SchedulingModel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Predicted gain (K,) in bits and mean return probability (K,) of every camera now."""
        self._learn_from_last_step(model)
        self._step += 1
        cameras = np.arange(self.n_cameras)
        self._information, self._rays = self.information(model, cameras)
        blocks = np.arange(self.returns.n_blocks)
        returns = self.returns.rate(cameras[:, None], blocks[None, :]).mean(axis=1)
        return self._information, returns

    def commit(self, model: SchedulingModel, mask: NDArray[np.integer]) -> None:
        """Remember the cameras of ``mask`` (K,) before their frames are inserted."""
        chosen = np.flatnonzero(np.asarray(mask))
        self._uses[chosen] += 1
        if len(chosen):
            self._remember(model, chosen, chosen, self._information, self._rays)

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        raise TypeError("CalibratedPredictor only predicts: use predict() and commit()")


class CameraFeatureModel:
    """Computes ``camera_features`` for one episode (module docstring)."""

    def __init__(self) -> None:
        self.predictor = CalibratedPredictor()

    def reset(self, model: SchedulingModel, seed: int | None) -> None:
        self.predictor.reset(model, seed)

    def observe(self, observation: dict[str, Any], model: SchedulingModel) -> dict[str, Any]:
        """``observation`` with ``camera_features`` (K, 5) added (a new dict)."""
        information, returns = self.predictor.predict(model)
        return {**observation, FEATURE_KEY: camera_features(information, returns)}

    def commit(self, model: SchedulingModel, mask: NDArray[np.integer]) -> None:
        self.predictor.commit(model, mask)


def feature_space(n_cameras: int) -> spaces.Box:
    high = np.ones((n_cameras, len(FEATURES)), dtype=np.float32)
    high[:, FEATURES.index("information_log")] = LOG_CLIP
    return spaces.Box(np.zeros_like(high), high, dtype=np.float32)


class CalibratedFeatures(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Adds ``camera_features`` to a scheduling environment's observation (native actions).

    The predictor is seeded with the reset seed (a reset without one takes the next number of
    the wrapper's own generator, so the environment's stream is untouched).
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)
        inner = env.unwrapped
        if not hasattr(inner, "validate_action") or not hasattr(inner, "model"):
            raise TypeError(f"expects a SensorSchedulingEnv, got {type(inner).__name__}")
        self.observation_space = spaces.Dict(
            {**env.observation_space.spaces, FEATURE_KEY: feature_space(inner.n_cameras)}
        )
        self.features = CameraFeatureModel()
        self._seeds = np.random.default_rng(0)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        observation, info = self.env.reset(seed=seed, options=options)
        model = self.env.unwrapped.model  # the procedural env builds a new one per scene
        self.features.reset(model, seed if seed is not None else int(self._seeds.integers(2**31)))
        return self.features.observe(observation, model), info

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        inner = self.env.unwrapped
        mask = np.zeros(inner.n_cameras, dtype=np.int8)
        mask[inner.validate_action(action)] = 1
        self.features.commit(inner.model, mask)
        observation, reward, terminated, truncated, info = self.env.step(action)
        return self.features.observe(observation, inner.model), reward, terminated, truncated, info
