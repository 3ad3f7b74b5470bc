"""A trained model together with the transformations it was trained with.

:class:`ActingPolicy` turns one raw environment observation into the native camera mask: it
applies the run's ``VecNormalize`` observation statistics (if observations were normalised),
passes ``action_masks()`` to masked algorithms and maps the policy's action through the run's
action interface (e.g. ``CameraSlots`` slots → mask). Saved runs are folders holding
``model.zip``, ``config.yaml`` and, when observations were normalised, ``vecnormalize.pkl``.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from agents.rl.common.algorithm import AlgorithmSpec
from agents.rl.common.config import TrainingConfig
from envs.scheduling.config import resolve_config

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.yaml"
NORMALISER_FILE = "vecnormalize.pkl"
MODELS_DIR = Path(__file__).resolve().parent.parent / "models"


def read_run_config(folder: Path) -> TrainingConfig:
    """The exact :class:`TrainingConfig` stored in a run (or model) folder."""
    document = yaml.safe_load((folder / CONFIG_FILE).read_text())
    return TrainingConfig.from_dict(document["config"], source=str(folder / CONFIG_FILE))


def resolve_model_folder(model: str | Path) -> Path:
    """A model folder: a path, or the name of a model shipped in ``agents/rl/models``."""
    candidates = [Path(model), MODELS_DIR / str(model)]
    for folder in candidates:
        if (folder / MODEL_FILE).exists():
            return folder
    shipped = sorted(p.name for p in MODELS_DIR.iterdir() if (p / MODEL_FILE).exists())
    raise FileNotFoundError(
        f"no {MODEL_FILE} in {model!r} nor in {MODELS_DIR / str(model)}; shipped models: {shipped}"
    )


class ActingPolicy:
    """Acts like the agent did in training, from raw observations (one env, no batch).

    Args:
        model: the SB3 algorithm.
        spec: its :class:`AlgorithmSpec` (for the action interface).
        normaliser: the run's ``VecNormalize`` (statistics only) or None.
        deterministic: act with the policy's mode (True) or sample from it.
        env_kwargs: the environment overrides the model was trained with (None = unknown).
    """

    def __init__(
        self,
        model: BaseAlgorithm,
        spec: AlgorithmSpec,
        normaliser: VecNormalize | None = None,
        deterministic: bool = True,
        env_kwargs: dict[str, Any] | None = None,
    ) -> None:
        self.model = model
        self.spec = spec
        self.normaliser = normaliser if normaliser is not None and normaliser.norm_obs else None
        self.deterministic = deterministic
        self.env_kwargs = env_kwargs

    def mismatches(self, env_config: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
        """Settings where ``env_config`` differs from training: key → (trained, given).

        T may differ (observations are normalised by it); the scene is set by the env id."""
        if self.env_kwargs is None:
            return {}
        trained = resolve_config(self.env_kwargs)
        return {
            key: (trained[key], env_config.get(key))
            for key in trained
            if key not in ("episode_length", "scene") and trained[key] != env_config.get(key)
        }

    @classmethod
    def load(cls, model: str | Path, deterministic: bool = True) -> ActingPolicy:
        """Load a saved run/model folder (see :func:`resolve_model_folder`)."""
        from agents.rl.algorithms import ALGORITHMS

        folder = resolve_model_folder(model)
        config = read_run_config(folder)
        spec = ALGORITHMS[config.algo]
        algorithm = spec.algorithm.load(folder / MODEL_FILE, device="cpu")
        normaliser = None
        if (folder / NORMALISER_FILE).exists():
            with (folder / NORMALISER_FILE).open("rb") as handle:
                normaliser = pickle.load(handle)
        return cls(algorithm, spec, normaliser, deterministic, dict(config.env_kwargs))

    def act(self, observation: dict[str, Any], n_cameras: int, k_max: int) -> NDArray[np.int8]:
        """(K,) int8 camera mask for one raw observation."""
        if self.normaliser is not None:
            observation = self.normaliser.normalize_obs(observation)
        kwargs: dict[str, Any] = {}
        masks = self.spec.actions.action_masks(n_cameras, k_max)
        if masks is not None:
            kwargs["action_masks"] = masks
        action, _ = self.model.predict(observation, deterministic=self.deterministic, **kwargs)
        return self.spec.actions.to_mask(action, n_cameras, k_max)
