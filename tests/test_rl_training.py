"""RL training end to end on tiny configs: every algorithm, save → load → act, determinism."""

from __future__ import annotations

import csv
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pytest
import torch as th

from agents.rl.common.checkpoints import list_checkpoints
from agents.rl.common.config import TrainingConfig, load_hyperparams
from agents.rl.common.policy import ActingPolicy
from agents.rl.common.trainer import train
from agents.rl.scheduler import RLPolicyScheduler
from experiments.harness import AgentSpec, RunSpec, run_episode

ENV_ID = "ManySensor/LadderScan-v0"
TINY_ENV = {"image_scale": 0.25, "resolution": 0.2, "episode_length": 10}
TINY: dict[str, dict[str, Any]] = {
    "ppo": {"n_steps": 10, "batch_size": 10, "n_epochs": 2},
    "a2c": {"n_steps": 5},
    "maskable_ppo": {"n_steps": 10, "batch_size": 10, "n_epochs": 2},
    "dqn": {
        "buffer_size": 500,
        "learning_starts": 40,
        "batch_size": 16,
        "train_freq": 5,
        "target_update_interval": 50,
    },
}


def tiny_config(algo: str, **overrides: Any) -> TrainingConfig:
    """``algo``'s LadderScan entry shrunk to 100 steps of 10-step episodes in one process,
    evaluated and checkpointed every 50 steps."""
    settings: dict[str, Any] = {
        "n_timesteps": 100,
        "n_envs": 1,
        "vec_env": "dummy",
        "env_kwargs": dict(TINY_ENV),
        "eval_freq": 50,
        "n_eval_episodes": 1,
        "checkpoint_freq": 50,
        "reference_agents": [],
        **TINY[algo],
        **overrides,
    }
    return load_hyperparams(algo, ENV_ID, overrides=settings)


def _table(path: Path, drop_time: bool = True) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    return [{k: v for k, v in r.items() if not (drop_time and k.startswith("time/"))} for r in rows]


def _parameters(model) -> dict[str, th.Tensor]:
    return {k: v.clone() for k, v in model.policy.state_dict().items()}


def _assert_same_parameters(a, b) -> None:
    pa, pb = _parameters(a), _parameters(b)
    assert pa.keys() == pb.keys()
    for key in pa:
        assert th.equal(pa[key], pb[key]), key


def _episode(agent_factory, seed: int = 3, **env_kwargs):
    spec = RunSpec(AgentSpec("rl", "rl"), ENV_ID, seed, {**TINY_ENV, **env_kwargs})
    return run_episode(spec, agent_factory)


@pytest.mark.parametrize("algo", ["ppo", "a2c", "maskable_ppo", "dqn"])
def test_algorithm_trains_saves_loads_and_acts_the_same(tmp_path: Path, algo: str) -> None:
    run_dir = tmp_path / algo
    model = train(tiny_config(algo), run_dir, progress=False)
    for name in (
        "model.zip",
        "config.yaml",
        "progress.csv",
        "episodes.csv",
        "evaluations.csv",
        "training_curve.png",
    ):
        assert (run_dir / name).exists(), name
    assert [int(r["timesteps"]) for r in _table(run_dir / "evaluations.csv")] == [50, 100]
    assert len(_table(run_dir / "episodes.csv")) == 10  # 100 steps of 10-step episodes
    assert list_checkpoints(run_dir)[-1].name == "step_0000000100"
    live = ActingPolicy(model, ActingPolicy.load(run_dir).spec, model.get_vec_normalize_env())
    from_live = _episode(lambda: RLPolicyScheduler(policy=live))
    from_disk = _episode(lambda: RLPolicyScheduler(model=run_dir))
    assert from_live.cameras == from_disk.cameras
    assert from_live.map_entropy == from_disk.map_entropy
    assert all(len(c) <= 1 for c in from_disk.cameras)


def test_ppo_with_k_max_2_in_subprocess_envs(tmp_path: Path) -> None:
    config = tiny_config("ppo", n_envs=2, vec_env="subproc", env_kwargs={**TINY_ENV, "k_max": 2})
    train(config, tmp_path / "run", progress=False)
    result = _episode(lambda: RLPolicyScheduler(model=tmp_path / "run"), k_max=2)
    assert max(len(c) for c in result.cameras) <= 2


def test_training_and_evaluation_are_deterministic(tmp_path: Path) -> None:
    config = tiny_config("ppo")
    first = train(config, tmp_path / "a", progress=False)
    second = train(config, tmp_path / "b", progress=False)
    _assert_same_parameters(first, second)
    for table in ("episodes.csv", "evaluations.csv", "progress.csv"):
        assert _table(tmp_path / "a" / table) == _table(tmp_path / "b" / table), table
    runs = [asdict(_episode(lambda: RLPolicyScheduler(model=tmp_path / "a"))) for _ in range(2)]
    for run in runs:
        run.pop("planning_time_per_step")  # wall-clock time, the only thing allowed to differ
    assert runs[0] == runs[1]
    other_seed = train(tiny_config("ppo", seed=1), tmp_path / "c", progress=False)
    assert not th.equal(
        _parameters(first)["action_net.weight"], _parameters(other_seed)["action_net.weight"]
    )


@pytest.mark.parametrize("name", ["ppo_LadderScan", "maskable_ppo_LadderScan"])
def test_shipped_model_acts_in_the_harness(name: str) -> None:
    from agents.rl.common.policy import read_run_config, resolve_model_folder

    config = read_run_config(resolve_model_folder(name))
    assert config.env_id == ENV_ID
    env_kwargs = {**config.env_kwargs, "episode_length": 5}
    result = run_episode(RunSpec(AgentSpec(name, "rl", {"model": name}), ENV_ID, 0, env_kwargs))
    assert len(result.cameras) == 5
    assert all(len(c) <= 1 for c in result.cameras)
    assert result.map_entropy[-1] < result.map_entropy[0]


def test_rl_scheduler_defaults_to_the_shipped_ppo_model() -> None:
    assert RLPolicyScheduler().policy.spec.name == "ppo"


def test_rl_scheduler_warns_on_other_env_settings() -> None:
    spec = RunSpec(
        AgentSpec("rl", "rl"),
        ENV_ID,
        0,
        {"episode_length": 2, "image_scale": 0.25, "resolution": 0.1},
    )
    with pytest.warns(UserWarning, match="'image_scale': \\(0.5, 0.25\\)"):
        run_episode(spec)
