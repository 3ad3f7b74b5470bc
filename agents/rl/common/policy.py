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
from agents.rl.common.config import env_config as config_overrides
from envs.scheduling.config import resolve_config

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.yaml"
NORMALISER_FILE = "vecnormalize.pkl"
MODELS_DIR = Path(__file__).resolve().parent.parent / "models"


class ModelFolderError(FileNotFoundError, ValueError):
    """A run/model folder that does not exist or lacks a file (also a ``ValueError``, so bad
    command-line input is reported like every other bad setting)."""


def read_run_config(folder: Path) -> TrainingConfig:
    """The exact :class:`TrainingConfig` stored in a run (or model) folder."""
    path = Path(folder) / CONFIG_FILE
    if not path.is_file():
        raise ModelFolderError(f"run/model folder {str(folder)!r} has no {CONFIG_FILE} ({path})")
    document = yaml.safe_load(path.read_text())
    if not isinstance(document, dict) or "config" not in document:
        raise ValueError(f"{path}: missing the 'config' entry written by the trainer")
    return TrainingConfig.from_dict(document["config"], source=str(path))


def check_model_algorithm(path: Path, spec: AlgorithmSpec) -> None:
    """``ValueError`` unless the SB3 zip ``path`` holds a policy of ``spec``'s algorithm.

    Loading a zip with another algorithm's class fails deep inside SB3 (``TypeError`` about
    ``use_sde``, or "Policy must subclass ...") or, worse, half-succeeds; the saved policy
    class tells them apart before loading.
    """
    from stable_baselines3.common.save_util import load_from_zip_file

    data, _, _ = load_from_zip_file(path, load_data=True, device="cpu")
    saved = (data or {}).get("policy_class")
    expected = spec.policy
    if isinstance(expected, str):
        expected = spec.algorithm.policy_aliases.get(expected, expected)
    if isinstance(saved, type) and isinstance(expected, type) and not issubclass(saved, expected):
        raise ValueError(
            f"{path} holds a {saved.__name__} policy, not one of algo {spec.name!r} "
            f"({expected.__name__}): the folder's {CONFIG_FILE} names the wrong 'algo'"
        )


def resolve_model_folder(model: str | Path) -> Path:
    """A model folder: a path, or the name of a model shipped in ``agents/rl/models``."""
    candidates = [Path(model), MODELS_DIR / str(model)]
    for folder in candidates:
        if (folder / MODEL_FILE).exists():
            return folder
    shipped = sorted(p.name for p in MODELS_DIR.iterdir() if (p / MODEL_FILE).exists())
    raise ModelFolderError(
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
        # Own generator for DQN's ε-greedy exploration: DQN.predict draws it from NumPy's
        # global generator, which the episode seed does not control (see :meth:`seed`).
        self._rng = np.random.default_rng(0)

    def seed(self, seed: int | None) -> None:
        """Seed sampled actions: torch's global generator (policy distributions) and the
        ε-greedy generator of DQN, so a sampled episode depends on its seed only."""
        import torch as th

        th.manual_seed(0 if seed is None else seed)
        self._rng = np.random.default_rng(0 if seed is None else seed)

    def mismatches(self, env_config: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
        """Settings where ``env_config`` differs from training: key → (trained, given).

        T may differ (observations are normalised by it); the scene is set by the env id."""
        if self.env_kwargs is None:
            return {}
        trained = resolve_config(config_overrides(self.env_kwargs))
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
        check_model_algorithm(folder / MODEL_FILE, spec)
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
        epsilon = getattr(self.model, "exploration_rate", None)
        if not self.deterministic and epsilon is not None:
            # DQN.predict's ε-greedy, with the seeded generator instead of np.random's.
            if self._rng.random() < epsilon:
                action = self._rng.integers(self.model.action_space.n)
            else:
                action, _ = self.model.predict(observation, deterministic=True)
            return self.spec.actions.to_mask(action, n_cameras, k_max)
        action, _ = self.model.predict(observation, deterministic=self.deterministic, **kwargs)
        return self.spec.actions.to_mask(action, n_cameras, k_max)
