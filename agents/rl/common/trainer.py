"""Train one RL agent on a scheduling env: fresh or resumed from the last checkpoint.

A run folder holds ``config.yaml`` (the exact :class:`TrainingConfig`, the effective evaluation
and checkpoint periods, library versions), ``progress.csv`` (SB3 logger), ``episodes.csv``
(training episodes: return in bits, IG/S), ``evaluations.csv`` (deterministic evaluation on
fixed seeds), ``reference.json`` (reference schedulers on the same seeds), ``tb/`` (TensorBoard),
``checkpoints/``, and at the end ``model.zip`` (+ ``vecnormalize.pkl``) and
``training_curve.png``.
"""

from __future__ import annotations

import json
import math
import platform
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.utils import get_linear_fn
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from agents.rl.algorithms import ALGORITHMS
from agents.rl.common.callbacks import TrainingCallback, mean_metrics
from agents.rl.common.checkpoints import list_checkpoints, read_state, restore_rng
from agents.rl.common.config import TrainingConfig, algorithm_arguments, env_config
from agents.rl.common.envs import make_vec_env, normalise
from agents.rl.common.logs import make_logger, truncate_table
from agents.rl.common.plots import plot_training
from agents.rl.common.policy import CONFIG_FILE, MODEL_FILE, NORMALISER_FILE, ActingPolicy
from envs.atomic_files import atomic_path
from envs.result_files import write_text
from envs.scheduling.config import resolve_config

ACTIVATION_FUNCTIONS = {
    "tanh": th.nn.Tanh,
    "relu": th.nn.ReLU,
    "elu": th.nn.ELU,
    "leaky_relu": th.nn.LeakyReLU,
}


def _algo_value(config: TrainingConfig, key: str) -> Any:
    arguments = algorithm_arguments(config.algo)
    return config.algo_kwargs.get(key, arguments[key].default)


def algo_kwargs(config: TrainingConfig) -> dict[str, Any]:
    """Constructor arguments with YAML spellings converted (``lin_<x>`` schedules, lists)."""
    kwargs: dict[str, Any] = {}
    for key, value in config.algo_kwargs.items():
        if isinstance(value, str) and value.startswith("lin_"):
            value = get_linear_fn(float(value[4:]), 0.0, 1.0)
        elif key == "train_freq" and isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    return kwargs


def policy_kwargs(config: TrainingConfig) -> dict[str, Any]:
    kwargs = {**ALGORITHMS[config.algo].policy_defaults, **config.policy_kwargs}
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = ACTIVATION_FUNCTIONS[kwargs["activation_fn"]]
    return kwargs


def periods(config: TrainingConfig) -> dict[str, int]:
    """Steps per rollout, evaluation and checkpoint periods rounded to legal multiples."""
    if ALGORITHMS[config.algo].off_policy:
        train_freq = _algo_value(config, "train_freq")
        if isinstance(train_freq, list | tuple):
            if len(train_freq) != 2 or train_freq[1] != "step":
                raise ValueError(
                    f"train_freq must be an integer or [n, 'step'], got {train_freq!r}"
                )
            train_freq = train_freq[0]
        rollout = int(train_freq) * config.n_envs
    else:
        rollout = int(_algo_value(config, "n_steps")) * config.n_envs
    episode = resolve_config(env_config(config.env_kwargs))["episode_length"] * config.n_envs
    block = math.lcm(rollout, episode)
    return {
        "rollout": rollout,
        "eval_every": math.ceil(config.eval_freq / rollout) * rollout if config.eval_freq else 0,
        "checkpoint_every": max(1, math.ceil(config.checkpoint_freq / block)) * block,
    }


def build_model(config: TrainingConfig, venv: VecEnv) -> BaseAlgorithm:
    spec = ALGORITHMS[config.algo]
    return spec.algorithm(
        spec.policy,
        venv,
        seed=config.seed,
        device="cpu",
        verbose=0,
        policy_kwargs=policy_kwargs(config),
        **algo_kwargs(config),
    )


def _versions() -> dict[str, str]:
    import gymnasium
    import sb3_contrib
    import stable_baselines3

    return {
        "python": platform.python_version(),
        "torch": str(th.__version__),
        "stable_baselines3": stable_baselines3.__version__,
        "sb3_contrib": sb3_contrib.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
    }


def _atomic_model_save(model: BaseAlgorithm, venv: VecEnv, folder: Path) -> None:
    """Write ``vecnormalize.pkl`` (if observations are normalised), then ``model.zip``.

    ``model.zip`` marks a finished model folder (:func:`resolve_model_folder`), so it is
    written last: a run killed in between has no model yet (``--resume`` writes both) rather
    than a model that would act on unnormalised observations.
    """
    if isinstance(venv, VecNormalize) and venv.norm_obs:
        with atomic_path(folder / NORMALISER_FILE) as tmp:
            venv.save(tmp)
    with atomic_path(folder / MODEL_FILE, suffix=".zip") as tmp:
        model.save(tmp)


def _evaluator(config: TrainingConfig) -> Any:
    from agents import SCHEDULERS
    from agents.episodes import AgentSpec, RunSpec, run_episode

    seeds = range(config.eval_seed, config.eval_seed + config.n_eval_episodes)
    spec = ALGORITHMS[config.algo]
    scheduler = SCHEDULERS[spec.scheduler]

    def evaluate(model: BaseAlgorithm) -> dict[str, float]:
        policy = ActingPolicy(model, spec, model.get_vec_normalize_env(), deterministic=True)
        runs = [
            RunSpec(AgentSpec(config.algo, spec.scheduler), config.env_id, s, config.env_kwargs)
            for s in seeds
        ]
        return mean_metrics([run_episode(r, lambda: scheduler(policy=policy)) for r in runs])

    return evaluate


def _reference(config: TrainingConfig, run_dir: Path) -> None:
    """Evaluate the reference schedulers once on the evaluation seeds (``reference.json``)."""
    from agents.episodes import AgentSpec, RunSpec, run_episode

    path = run_dir / "reference.json"
    if path.exists() or not config.reference_agents or not config.eval_freq:
        return
    seeds = range(config.eval_seed, config.eval_seed + config.n_eval_episodes)
    rows = {
        name: mean_metrics(
            [
                run_episode(RunSpec(AgentSpec(name, name), config.env_id, s, config.env_kwargs))
                for s in seeds
            ]
        )
        for name in config.reference_agents
    }
    write_text(path, json.dumps(rows, indent=2))


def _restore(
    config: TrainingConfig, run_dir: Path, checkpoint: Path, venv: VecEnv
) -> tuple[BaseAlgorithm, VecEnv]:
    spec = ALGORITHMS[config.algo]
    state = read_state(checkpoint)
    if (checkpoint / NORMALISER_FILE).exists():
        venv = VecNormalize.load(
            str(checkpoint / NORMALISER_FILE), venv.venv if isinstance(venv, VecNormalize) else venv
        )
    model = spec.algorithm.load(checkpoint / MODEL_FILE, env=venv, device="cpu")
    if spec.off_policy:
        model.load_replay_buffer(checkpoint / "replay_buffer.pkl")
    for rank, episode in enumerate(state["episodes"]):
        venv.env_method("rewind", episode, indices=[rank])
    normaliser = venv if isinstance(venv, VecNormalize) else None
    if normaliser is not None:
        normaliser.training = False  # the checkpointed statistics already include this reset
    model._last_obs = venv.reset()
    if normaliser is not None:
        normaliser.training = True
        model._last_original_obs = normaliser.get_original_obs()
    model._last_episode_starts = np.ones(venv.num_envs, dtype=bool)
    restore_rng(model, state["rng"])
    for table in ("episodes.csv", "evaluations.csv"):
        truncate_table(run_dir / table, state["timesteps"])
    return model, venv


def train(
    config: TrainingConfig,
    run_dir: Path,
    resume: bool = False,
    progress: bool = True,
    verbose: bool = False,
) -> BaseAlgorithm:
    """Train (or with ``resume``, continue from the newest checkpoint) and save the model.

    Resuming uses the ``config.yaml`` stored in ``run_dir``; ``config`` must equal it.
    """
    th.set_num_threads(config.torch_threads)
    run_dir.mkdir(parents=True, exist_ok=True)
    schedule = periods(config)
    checkpoints = list_checkpoints(run_dir) if resume else []
    if resume and (run_dir / CONFIG_FILE).exists():
        stored = yaml.safe_load((run_dir / CONFIG_FILE).read_text())["config"]
        if stored != config.to_dict():
            raise ValueError(
                f"{run_dir / CONFIG_FILE} differs from the requested config; "
                "resume with the stored one"
            )
    elif not resume and list_checkpoints(run_dir):
        raise FileExistsError(
            f"{run_dir} already holds a run; pass --resume or choose another --out"
        )
    write_text(
        run_dir / CONFIG_FILE,
        yaml.safe_dump(
            {"config": config.to_dict(), "effective": schedule, "versions": _versions()},
            sort_keys=False,
        ),
    )
    spec = ALGORITHMS[config.algo]
    venv = make_vec_env(
        config.env_id, config.env_kwargs, spec.actions, config.seed, config.n_envs, config.vec_env
    )
    venv = normalise(venv, config.normalize, float(_algo_value(config, "gamma")))
    try:
        if checkpoints:
            model, venv = _restore(config, run_dir, checkpoints[-1], venv)
            start = model.num_timesteps
        else:
            for stale in ("progress.csv", "episodes.csv", "evaluations.csv", "reference.json"):
                (run_dir / stale).unlink(missing_ok=True)
            shutil.rmtree(run_dir / "tb", ignore_errors=True)
            model, start = build_model(config, venv), 0
        _reference(config, run_dir)
        model.set_logger(make_logger(run_dir, start if checkpoints else None, verbose))
        callback = TrainingCallback(
            run_dir,
            config.n_timesteps,
            schedule["eval_every"],
            schedule["checkpoint_every"],
            _evaluator(config) if config.eval_freq else None,
            spec.off_policy,
            config.keep_checkpoints,
            progress,
        )
        if start < config.n_timesteps:
            model.learn(
                total_timesteps=config.n_timesteps - start,
                callback=callback,
                reset_num_timesteps=not checkpoints,
                log_interval=1,
            )
        _atomic_model_save(model, venv, run_dir)
        model.logger.close()
    finally:
        venv.close()
    plot_training(run_dir, run_dir / "training_curve.png")
    return model
