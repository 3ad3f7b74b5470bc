"""Training configuration: typed settings read from rl-baselines3-zoo-style YAML files.

One YAML file per algorithm (``agents/rl/hyperparams/<algo>.yaml``), one top-level entry per
environment id. An entry mixes the training keys of :class:`TrainingConfig` (``n_timesteps``,
``n_envs``, ``env_kwargs``, ``normalize``, ``eval_freq``, ...), ``policy_kwargs`` and the
algorithm's own constructor arguments (``n_steps``, ``learning_rate``, ...). Every key is checked:
an unknown or mistyped one raises ``ValueError`` naming the key, the file and the entry.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from envs.scheduling.config import resolve_config
from envs.scheduling.procedural import SCENE_ARGUMENTS, check_families
from envs.scheduling.randomisation import DomainRandomisation

PROCEDURAL_ENTRY_POINT = "envs.scheduling.procedural:ProceduralSchedulingEnv"

HYPERPARAMS_DIR = Path(__file__).resolve().parent.parent / "hyperparams"
VEC_ENVS = ("subproc", "dummy")
#: Constructor arguments the trainer sets itself.
RESERVED_ALGO_ARGS = (
    "self",
    "policy",
    "env",
    "seed",
    "device",
    "tensorboard_log",
    "verbose",
    "policy_kwargs",
    "_init_setup_model",
)
NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward")
POLICY_KEYS = (
    "net_arch",
    "activation_fn",
    "ortho_init",
    "features_extractor_kwargs",
    "share_features_extractor",
    "normalize_images",
)
ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu")
EXTRACTOR_KEYS = ("camera_dim", "global_dim", "grid_encoder", "grid_channels", "grid_dim")
#: ppo_hybrid's CameraScoringExtractor has no grid encoder.
SCORING_EXTRACTOR_KEYS = ("camera_dim", "global_dim")
#: Algorithm arguments that must be integers >= 1 (0 or less divides by zero or loops forever
#: in the rollout/period arithmetic, or fails deep inside Stable-Baselines3).
POSITIVE_ALGO_ARGS = ("n_steps", "batch_size", "n_epochs", "buffer_size", "target_update_interval")
#: TrainingConfig fields that must be mappings (YAML ``{...}``).
MAPPING_FIELDS = ("env_kwargs", "normalize", "algo_kwargs", "policy_kwargs")


@dataclass
class TrainingConfig:
    """Everything a training run depends on (written to the run folder as ``config.yaml``).

    Args:
        algo: algorithm name (``agents.rl.ALGORITHMS``).
        env_id: Gymnasium id, e.g. ``"ManySensor/LadderScan-v0"``.
        seed: master seed; env i's episode e is reset with a seed derived from (seed, i, e).
        n_timesteps: environment steps in total (all envs together).
        n_envs: parallel environments.
        vec_env: ``"subproc"`` (SubprocVecEnv, forkserver start) or ``"dummy"`` (in-process).
        env_kwargs: environment config overrides (``envs.scheduling.config``).
        normalize: ``VecNormalize`` settings (keys ``norm_obs``, ``norm_reward``, ``clip_obs``,
            ``clip_reward``); rewards are entropy losses of 10²–10⁴ bits per step, so
            ``norm_reward`` is on by default. Empty mapping = no VecNormalize.
        eval_freq: evaluate every this many steps (rounded up to a rollout multiple; 0 = never).
        n_eval_episodes: deterministic evaluation episodes, seeds ``eval_seed + i``.
        eval_seed: first evaluation seed.
        checkpoint_freq: checkpoint every this many steps (rounded up to a multiple of both the
            rollout length and the episode length, so a checkpoint falls between episodes).
        keep_checkpoints: how many recent checkpoints to keep.
        torch_threads: ``torch.set_num_threads`` (1 keeps runs reproducible and the machine free).
        reference_agents: schedulers evaluated once on the evaluation seeds for the curve plot.
        algo_kwargs: the algorithm's constructor arguments.
        policy_kwargs: policy arguments (``net_arch``, ``activation_fn`` by name,
            ``features_extractor_kwargs`` of
            :class:`~agents.rl.common.features.CameraSetExtractor`).
    """

    algo: str
    env_id: str
    seed: int = 0
    n_timesteps: int = 100_000
    n_envs: int = 2
    vec_env: str = "subproc"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    normalize: dict[str, Any] = field(
        default_factory=lambda: {"norm_obs": False, "norm_reward": True}
    )
    eval_freq: int = 10_000
    n_eval_episodes: int = 3
    eval_seed: int = 10_000
    checkpoint_freq: int = 10_000
    keep_checkpoints: int = 2
    torch_threads: int = 1
    reference_agents: list[str] = field(default_factory=lambda: ["round_robin", "random"])
    algo_kwargs: dict[str, Any] = field(default_factory=dict)
    policy_kwargs: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "config") -> TrainingConfig:
        """Inverse of :meth:`to_dict`, validated."""
        names = {f.name for f in dataclasses.fields(cls)}
        _reject_unknown(data, names, source)
        missing = [k for k in ("algo", "env_id") if k not in data]
        if missing:
            raise ValueError(f"{source}: missing required keys {missing}")
        config = cls(**dict(data))
        validate(config, source)
        return config


def _reject_unknown(
    data: Mapping[str, Any], allowed: set[str] | tuple[str, ...], where: str
) -> None:
    for key in data:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), list(allowed), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"{where}: unknown key {key!r}{hint}; valid keys: {sorted(allowed)}")


def algorithm_arguments(algo: str) -> dict[str, inspect.Parameter]:
    """Constructor arguments of an algorithm that a YAML entry may set."""
    from agents.rl.algorithms import ALGORITHMS

    parameters = inspect.signature(ALGORITHMS[algo].algorithm.__init__).parameters
    return {k: p for k, p in parameters.items() if k not in RESERVED_ALGO_ARGS}


def _check_type(key: str, value: Any, default: Any, where: str) -> None:
    if isinstance(default, bool) or isinstance(value, bool):
        ok = isinstance(value, bool) == isinstance(default, bool)
    elif isinstance(default, int):
        ok = isinstance(value, int) or (key == "train_freq" and isinstance(value, list))
    elif isinstance(default, float):
        ok = isinstance(value, int | float) or _is_linear_schedule(value)
    else:
        ok = True
    if not ok:
        raise ValueError(f"{where}: key {key!r} must be like {default!r}, got {value!r}")


def _is_linear_schedule(value: Any) -> bool:
    """True for ``"lin_<float>"`` (a linear schedule from <float> to 0), e.g. ``"lin_3e-4"``."""
    if not isinstance(value, str) or not value.startswith("lin_"):
        return False
    try:
        float(value[4:])
    except ValueError:
        return False
    return True


def _check_counts(config: TrainingConfig, where: str) -> None:
    """Rollout sizes must be integers >= 1; ``train_freq`` an integer or ``[n, "step"]``."""
    for key in POSITIVE_ALGO_ARGS:
        if key in config.algo_kwargs:
            value = config.algo_kwargs[key]
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(
                    f"{where}: {config.algo} key {key!r} must be an integer >= 1, got {value!r}"
                )
    if "train_freq" in config.algo_kwargs:
        value = config.algo_kwargs["train_freq"]
        # "episode" units would break the checkpoint alignment of trainer.periods().
        count = value[0] if isinstance(value, list) and len(value) == 2 else value
        unit = value[1] if isinstance(value, list) and len(value) == 2 else "step"
        if isinstance(count, bool) or not isinstance(count, int) or count < 1 or unit != "step":
            raise ValueError(
                f"{where}: {config.algo} key 'train_freq' must be an integer >= 1 or "
                f"[n, 'step'], got {value!r}"
            )


def _check_env(config: TrainingConfig, where: str) -> None:
    """``env_id`` must be registered and ``env_kwargs`` legal for it and for the algorithm
    (an invalid env otherwise fails inside a SubprocVecEnv worker as ConnectionResetError)."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ManySensor environments)
    from agents.rl.algorithms import ALGORITHMS

    known = sorted(k for k in gym.registry if k.startswith("ManySensor/"))
    if config.env_id not in known:
        raise ValueError(f"{where}: key 'env_id' must be one of {known}, got {config.env_id!r}")
    kwargs = dict(config.env_kwargs)
    try:
        if gym.spec(config.env_id).entry_point == PROCEDURAL_ENTRY_POINT:
            _check_scene_arguments(kwargs)
            kwargs = env_config(kwargs)
        resolved = resolve_config(kwargs)
    except ValueError as exc:
        raise ValueError(f"{where}: env_kwargs: {exc}") from exc
    required = ALGORITHMS[config.algo].actions.required_k_max
    if required is not None and resolved["k_max"] != required:
        raise ValueError(
            f"{where}: {config.algo} needs env_kwargs 'k_max' = {required}, "
            f"got {resolved['k_max']!r}"
        )


def env_config(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The environment config overrides of ``env_kwargs``: without the procedural
    environment's scene arguments (:data:`envs.scheduling.procedural.SCENE_ARGUMENTS`)."""
    return {k: v for k, v in env_kwargs.items() if k not in SCENE_ARGUMENTS}


def _check_scene_arguments(kwargs: Mapping[str, Any]) -> None:
    """The procedural environment's own arguments, validated as its constructor would."""
    from envs.scenes.procedural.generator import scene_seed

    check_families(kwargs.get("family", "corridor"), kwargs.get("difficulty", 0.5))
    split = kwargs.get("split", "train")
    scene_seed(split, kwargs["scene_seed"] if kwargs.get("scene_seed") is not None else 0)
    DomainRandomisation.from_mapping(kwargs.get("randomisation"))


def _check_extractor(extractor: Mapping[str, Any], where: str) -> None:
    """Layer sizes integers >= 1 and a known grid encoder (else torch fails while building)."""
    from agents.rl.common.features import GRID_ENCODERS

    for key in ("camera_dim", "global_dim", "grid_channels", "grid_dim"):
        value = extractor.get(key, 1)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(
                f"{where}: features_extractor_kwargs {key!r} must be an integer >= 1, got {value!r}"
            )
    encoder = extractor.get("grid_encoder", GRID_ENCODERS[0])
    if encoder not in GRID_ENCODERS:
        raise ValueError(
            f"{where}: features_extractor_kwargs 'grid_encoder' must be one of "
            f"{GRID_ENCODERS}, got {encoder!r}"
        )


def validate(config: TrainingConfig, where: str) -> None:
    """Check every setting; ``ValueError`` naming the offending key."""
    from agents.rl.algorithms import ALGORITHMS

    if config.algo not in ALGORITHMS:
        raise ValueError(f"{where}: unknown algo {config.algo!r}; known: {sorted(ALGORITHMS)}")
    for key in MAPPING_FIELDS:
        if not isinstance(getattr(config, key), Mapping):
            raise ValueError(
                f"{where}: key {key!r} must be a mapping ({{key: value}}), "
                f"got {getattr(config, key)!r}"
            )
    for key in ("n_timesteps", "n_envs", "keep_checkpoints", "torch_threads", "n_eval_episodes"):
        if not isinstance(getattr(config, key), int) or getattr(config, key) < 1:
            raise ValueError(
                f"{where}: key {key!r} must be an integer >= 1, got {getattr(config, key)!r}"
            )
    for key in ("eval_freq", "checkpoint_freq", "seed", "eval_seed"):
        if not isinstance(getattr(config, key), int) or getattr(config, key) < 0:
            raise ValueError(
                f"{where}: key {key!r} must be an integer >= 0, got {getattr(config, key)!r}"
            )
    if config.vec_env not in VEC_ENVS:
        raise ValueError(
            f"{where}: key 'vec_env' must be one of {VEC_ENVS}, got {config.vec_env!r}"
        )
    _check_env(config, where)
    _reject_unknown(config.normalize, NORMALIZE_KEYS, f"{where}: normalize")
    arguments = algorithm_arguments(config.algo)
    _reject_unknown(config.algo_kwargs, set(arguments), f"{where}: {config.algo} hyperparameter")
    for key, value in config.algo_kwargs.items():
        _check_type(key, value, arguments[key].default, f"{where}: {config.algo}")
    _check_counts(config, where)
    _reject_unknown(config.policy_kwargs, POLICY_KEYS, f"{where}: policy_kwargs")
    activation = config.policy_kwargs.get("activation_fn", "tanh")
    if activation not in ACTIVATIONS:
        raise ValueError(f"{where}: policy_kwargs 'activation_fn' must be one of {ACTIVATIONS}")
    extractor = config.policy_kwargs.get("features_extractor_kwargs", {})
    if not isinstance(extractor, Mapping):
        raise ValueError(f"{where}: policy_kwargs 'features_extractor_kwargs' must be a mapping")
    keys = SCORING_EXTRACTOR_KEYS if config.algo == "ppo_hybrid" else EXTRACTOR_KEYS
    _reject_unknown(extractor, keys, f"{where}: features_extractor_kwargs")
    _check_extractor(extractor, where)
    from agents import SCHEDULERS

    unknown = [a for a in config.reference_agents if a not in SCHEDULERS]
    if unknown:
        raise ValueError(f"{where}: reference_agents {unknown} are not registered schedulers")


def load_hyperparams(
    algo: str,
    env_id: str,
    path: str | Path | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> TrainingConfig:
    """The ``env_id`` entry of ``path`` (default ``hyperparams/<algo>.yaml``) with ``overrides``.

    Training keys go to :class:`TrainingConfig`, ``policy_kwargs`` to the policy, every other
    key must be a constructor argument of the algorithm.
    """
    from agents.rl.algorithms import ALGORITHMS

    if algo not in ALGORITHMS:  # before reading hyperparams/<algo>.yaml, which would not exist
        raise ValueError(f"unknown algo {algo!r}; known: {sorted(ALGORITHMS)}")
    path = Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yaml"
    document = yaml.safe_load(path.read_text()) or {}
    if env_id not in document:
        raise ValueError(f"{path}: no entry for {env_id!r}; entries: {sorted(document)}")
    entry = {**(document[env_id] or {}), **dict(overrides or {})}
    where = f"{path} [{env_id}]"
    training = {f.name for f in dataclasses.fields(TrainingConfig)} - {
        "algo",
        "env_id",
        "algo_kwargs",
    }
    settings: dict[str, Any] = {"algo": algo, "env_id": env_id, "algo_kwargs": {}}
    for key, value in entry.items():
        if key in training:
            settings[key] = value
        else:
            settings["algo_kwargs"][key] = value
    config = TrainingConfig(**settings)
    validate(config, where)
    return config


def parse_override(text: str) -> tuple[str, Any]:
    """``"key=value"`` with a YAML value, e.g. ``n_steps=64`` or ``env_kwargs={k_max: 2}``."""
    if "=" not in text:
        raise ValueError(f"override {text!r} must look like key=value")
    key, value = text.split("=", 1)
    return key.strip(), yaml.safe_load(value)
