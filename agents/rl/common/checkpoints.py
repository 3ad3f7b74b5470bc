"""Checkpoints that let a killed run resume exactly where its last checkpoint left it.

A checkpoint is a folder ``checkpoints/step_<timesteps>/`` written under a temporary name and
renamed into place (so it is complete or absent) holding ``model.zip`` (parameters, optimiser,
counters), ``vecnormalize.pkl`` (running statistics), ``replay_buffer.pkl`` (off-policy only) and
``state.pkl``: the random generators (torch, NumPy, ``random``, the action space) and each env's
episode index. Checkpoints are only taken between rollouts *and* between episodes, so nothing
in flight is lost.
"""

from __future__ import annotations

import os
import pickle
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from agents.rl.common.policy import MODEL_FILE, NORMALISER_FILE

STATE_FILE = "state.pkl"
REPLAY_FILE = "replay_buffer.pkl"
PREFIX = "step_"


def rng_state(model: BaseAlgorithm) -> dict[str, Any]:
    """The state of every random generator training draws from."""
    return {
        "torch": th.get_rng_state(),
        "numpy": np.random.get_state(),  # noqa: NPY002  (SB3 shuffles minibatches with it)
        "random": random.getstate(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def restore_rng(model: BaseAlgorithm, state: dict[str, Any]) -> None:
    th.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    random.setstate(state["random"])
    model.action_space.np_random.bit_generator.state = state["action_space"]


def find_normaliser(venv: VecEnv) -> VecNormalize | None:
    return venv if isinstance(venv, VecNormalize) else None


def save_checkpoint(
    model: BaseAlgorithm,
    venv: VecEnv,
    run_dir: Path,
    extra: dict[str, Any],
    off_policy: bool,
    keep: int,
) -> Path:
    """Write ``checkpoints/step_<model.num_timesteps>/`` atomically; keep the ``keep`` newest."""
    root = run_dir / "checkpoints"
    final = root / f"{PREFIX}{model.num_timesteps:010d}"
    tmp = root / f".{final.name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / MODEL_FILE)
    normaliser = find_normaliser(venv)
    if normaliser is not None:
        normaliser.save(tmp / NORMALISER_FILE)
    if off_policy:
        model.save_replay_buffer(tmp / REPLAY_FILE)
    state = {
        "timesteps": model.num_timesteps,
        "rng": rng_state(model),
        "episodes": list(venv.get_attr("episode_index")),
        **extra,
    }
    with (tmp / STATE_FILE).open("wb") as handle:
        pickle.dump(state, handle)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    for old in list_checkpoints(run_dir)[:-keep]:
        shutil.rmtree(old, ignore_errors=True)
    return final


def list_checkpoints(run_dir: Path) -> list[Path]:
    """Complete checkpoints of a run, oldest first."""
    root = run_dir / "checkpoints"
    if not root.exists():
        return []
    return sorted(p for p in root.glob(f"{PREFIX}*") if (p / STATE_FILE).exists())


def read_state(checkpoint: Path) -> dict[str, Any]:
    with (checkpoint / STATE_FILE).open("rb") as handle:
        return pickle.load(handle)
