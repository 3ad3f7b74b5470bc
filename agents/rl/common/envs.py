"""Training environments: wrappers, seeding per episode, vectorisation and normalisation.

Env i of a run with master seed s resets its episode e with the seed
``SeedSequence([s + i, e])``, so a run is reproducible for a fixed seed and a resumed run
replays exactly the episodes a continuous run would have seen (the episode counters are stored
in checkpoints).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from agents.rl.common.algorithm import ActionInterface

#: numba and forked workers need care (see ``envs/__init__.py``); forkserver avoids fork.
START_METHOD = "forkserver"


def episode_seed(base_seed: int, episode: int) -> int:
    """Seed of episode ``episode`` of an env with base seed ``base_seed`` (master seed + rank)."""
    return int(np.random.SeedSequence([base_seed, episode]).generate_state(1)[0])


class SeededEpisodes(gym.Wrapper):
    """Resets episode e with :func:`episode_seed` ``(base_seed, e)``.

    A seed passed to ``reset`` (Stable-Baselines3 passes master seed + rank after building or
    loading a model) replaces the base seed and keeps the episode counter, so loading a model
    does not restart the episode sequence. ``episode_index`` is the index of the episode in
    progress; ``rewind(e)`` makes the next reset start episode e (used when resuming).
    """

    def __init__(self, env: gym.Env, base_seed: int) -> None:
        super().__init__(env)
        self.base_seed = base_seed
        self.next_episode = 0

    @property
    def episode_index(self) -> int:
        return self.next_episode - 1

    def rewind(self, episode: int) -> None:
        self.next_episode = int(episode)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        if seed is not None:
            self.base_seed = int(seed)
        episode = episode_seed(self.base_seed, self.next_episode)
        self.next_episode += 1
        return self.env.reset(seed=episode, options=options)


def make_env(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    actions: ActionInterface,
    seed: int,
    rank: int,
) -> gym.Env:
    """One training env: scheduling env → action wrapper → Monitor → SeededEpisodes."""
    import envs  # noqa: F401  (registers the environments in worker processes)

    env = actions.wrap(gym.make(env_id, **dict(env_kwargs)))
    return SeededEpisodes(Monitor(env), base_seed=seed + rank)


def make_vec_env(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    actions: ActionInterface,
    seed: int,
    n_envs: int,
    vec_env: str = "subproc",
) -> VecEnv:
    """``n_envs`` training envs in a SubprocVecEnv (forkserver) or DummyVecEnv."""
    factories = [
        functools.partial(make_env, env_id, dict(env_kwargs), actions, seed, rank)
        for rank in range(n_envs)
    ]
    if vec_env == "subproc" and n_envs > 1:
        return SubprocVecEnv(factories, start_method=START_METHOD)
    return DummyVecEnv(factories)


def normalise(venv: VecEnv, settings: Mapping[str, Any], gamma: float) -> VecEnv:
    """Wrap in ``VecNormalize`` with ``settings`` (none → unchanged)."""
    if not settings or not (settings.get("norm_obs") or settings.get("norm_reward")):
        return venv
    return VecNormalize(venv, gamma=gamma, **{"norm_obs": False, "norm_reward": False, **settings})
