"""Benchmark: PPO training throughput against raw vectorised stepping of the same envs.

In one process, on one vectorised env built by the trainer's own factory
(``agents.rl.common.envs.make_vec_env`` + ``normalise``, SubprocVecEnv with the forkserver start
by default) from the algorithm's hyperparameter entry (the fast config of ``hyperparams/ppo.yaml``:
``image_scale: 0.5, resolution: 0.1``):

1. warm-up: one episode per env of random actions (compiles the kernels and fills the ray
   caster's pose cache, as in every training episode after the first);
2. raw stepping: ``--steps`` env steps (all envs together) of random valid actions, each
   selecting exactly ``k_max`` cameras (the most expensive legal action);
3. training: ``model.learn`` of the trainer's ``build_model`` for the same number of env steps,
   timed with the share spent collecting rollouts vs in gradient updates.

Phases 2 and 3 alternate one rollout at a time (both run ``--steps`` rounded up to whole
rollouts), so load from other jobs on the machine hits both alike.

Prints env-steps/s of both, the policy's mean cameras per step in training (a step acquiring
none is cheaper), and last ``rl_train_vs_env_throughput=X`` (training ÷ raw env-steps/s).

    python -m experiments.bench.bench_rl [--envs 2] [--steps 800] [--env ManySensor/LadderScan-v0]
        [--vec-env subproc|dummy] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from agents.rl.actor_critic import ALGORITHMS as NATIVE_ALGORITHMS
from agents.rl.algorithms import ALGORITHMS
from agents.rl.common.config import VEC_ENVS, TrainingConfig, load_hyperparams, parse_override
from agents.rl.common.envs import make_vec_env, normalise
from agents.rl.common.trainer import _algo_value, build_model, periods
from envs.scheduling.config import resolve_config


@dataclass(frozen=True)
class Throughput:
    """Wall times (s) and env-step counts (all envs together) of one benchmark run."""

    raw_steps: int
    raw_s: float
    train_steps: int
    train_s: float
    rollout_s: float
    raw_cameras_per_step: float
    train_cameras_per_step: float
    #: training ÷ raw env-steps/s of each round (one rollout each), in order.
    round_ratios: tuple[float, ...] = ()

    @property
    def raw_rate(self) -> float:
        return self.raw_steps / self.raw_s

    @property
    def train_rate(self) -> float:
        return self.train_steps / self.train_s

    @property
    def ratio(self) -> float:
        return self.train_rate / self.raw_rate


class _RolloutTimer(BaseCallback):
    """Wall time inside ``collect_rollouts`` and the cameras selected per env step."""

    def __init__(self) -> None:
        super().__init__()
        self.rollout_s = 0.0
        self.cameras = 0
        self.steps = 0
        self._start = 0.0

    def _on_rollout_start(self) -> None:
        self._start = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.rollout_s += time.perf_counter() - self._start

    def _on_step(self) -> bool:
        actions = np.asarray(self.locals["clipped_actions"])
        self.cameras += int(np.rint(actions).sum())
        self.steps += actions.shape[0]
        return True


def _random_masks(rng: np.random.Generator, n_envs: int, n_cameras: int, k_max: int) -> np.ndarray:
    """(n_envs, n_cameras) int8 masks with exactly ``k_max`` ones per row."""
    masks = np.zeros((n_envs, n_cameras), dtype=np.int8)
    for row in masks:
        row[rng.choice(n_cameras, size=k_max, replace=False)] = 1
    return masks


def _step_randomly(
    venv: VecEnv, steps: int, rng: np.random.Generator, k_max: int
) -> tuple[int, Any, np.ndarray]:
    """Step ``venv`` for at least ``steps`` env steps (whole vector steps).

    Returns the step count and the last observations and done flags (after auto-reset).
    """
    n_cameras = int(venv.action_space.shape[0])
    done = 0
    obs, dones = None, np.zeros(venv.num_envs, dtype=bool)
    while done < steps:
        obs, _, dones, _ = venv.step(_random_masks(rng, venv.num_envs, n_cameras, k_max))
        done += venv.num_envs
    return done, obs, dones


def measure(config: TrainingConfig, steps: int) -> Throughput:
    """Warm up, then time raw random stepping and training of ``config``, ``steps`` each.

    The two phases alternate one rollout (``n_steps`` × ``n_envs`` env steps) at a time, so a
    change of the shared machine's load hits both alike; training continues each round from
    the observations the raw stepping left (as if it had acted those steps itself). Raises
    ``ValueError`` for an algorithm whose policy does not act on the native mask.
    """
    if config.algo not in NATIVE_ALGORITHMS:
        raise ValueError(f"algo must be one of {sorted(NATIVE_ALGORITHMS)}, got {config.algo!r}")
    th.set_num_threads(config.torch_threads)
    resolved = resolve_config(config.env_kwargs)
    k_max = resolved["k_max"]
    rollout = periods(config)["rollout"]
    spec = ALGORITHMS[config.algo]
    venv = make_vec_env(
        config.env_id, config.env_kwargs, spec.actions, config.seed, config.n_envs, config.vec_env
    )
    venv = normalise(venv, config.normalize, float(_algo_value(config, "gamma")))
    rng = np.random.default_rng(config.seed)
    raw_steps, raw_s, train_s = 0, 0.0, 0.0
    round_ratios = []
    timer = _RolloutTimer()
    try:
        venv.seed(config.seed)
        venv.reset()
        _step_randomly(venv, resolved["episode_length"] * config.n_envs, rng, k_max)
        model = build_model(config, venv)
        for round_ in range(max(1, math.ceil(steps / rollout))):
            start = time.perf_counter()
            count, obs, dones = _step_randomly(venv, rollout, rng, k_max)
            raw_round = time.perf_counter() - start
            raw_s += raw_round
            raw_steps += count
            if round_ > 0:  # the first learn() resets the envs itself
                model._last_obs = obs
                model._last_episode_starts = dones
                if isinstance(venv, VecNormalize):
                    model._last_original_obs = venv.get_original_obs()
            start = time.perf_counter()
            before = model.num_timesteps
            model.learn(total_timesteps=rollout, callback=timer, reset_num_timesteps=round_ == 0)
            train_round = time.perf_counter() - start
            train_s += train_round
            round_ratios.append((model.num_timesteps - before) / train_round / (count / raw_round))
    finally:
        venv.close()
    return Throughput(
        raw_steps=raw_steps,
        raw_s=raw_s,
        train_steps=int(model.num_timesteps),
        train_s=train_s,
        rollout_s=timer.rollout_s,
        raw_cameras_per_step=float(k_max),
        train_cameras_per_step=timer.cameras / max(timer.steps, 1),
        round_ratios=tuple(round_ratios),
    )


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=sorted(NATIVE_ALGORITHMS), default="ppo")
    parser.add_argument("--env", default="ManySensor/LadderScan-v0")
    parser.add_argument("--envs", type=_positive, default=None, help="overrides n_envs")
    parser.add_argument("--steps", type=_positive, default=800, help="env steps per phase")
    parser.add_argument("--vec-env", choices=VEC_ENVS, default=None, help="overrides vec_env")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    overrides = dict(parse_override(item) for item in args.set)
    if args.envs is not None:
        overrides["n_envs"] = args.envs
    if args.vec_env is not None:
        overrides["vec_env"] = args.vec_env
    config = load_hyperparams(args.algo, args.env, overrides=overrides)
    print(
        f"{config.algo} on {config.env_id}: {config.n_envs} envs ({config.vec_env}), "
        f"env_kwargs {config.env_kwargs}, {args.steps} env steps per phase, "
        f"torch threads {config.torch_threads}"
    )
    result = measure(config, args.steps)
    update_s = result.train_s - result.rollout_s
    print(
        f"raw stepping: {result.raw_steps} steps in {result.raw_s:.1f} s = "
        f"{result.raw_rate:.1f} env-steps/s ({result.raw_cameras_per_step:.2f} cameras/step)"
    )
    print(
        f"training:     {result.train_steps} steps in {result.train_s:.1f} s = "
        f"{result.train_rate:.1f} env-steps/s ({result.train_cameras_per_step:.2f} cameras/step)"
    )
    print(
        f"training time: rollouts {result.rollout_s:.1f} s "
        f"({100 * result.rollout_s / result.train_s:.0f} %, "
        f"{result.train_steps / result.rollout_s:.1f} env-steps/s inside rollouts), "
        f"gradient updates and the rest {update_s:.1f} s "
        f"({100 * update_s / result.train_s:.0f} %)"
    )
    print("ratio per round: " + ", ".join(f"{r:.2f}" for r in result.round_ratios))
    print(f"rl_train_vs_env_throughput={result.ratio:.3f}")


if __name__ == "__main__":
    main()
