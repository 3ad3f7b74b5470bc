"""Resuming a killed RL training run continues exactly as an uninterrupted run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from agents.rl.common.callbacks import TrainingCallback
from agents.rl.common.checkpoints import list_checkpoints
from agents.rl.common.trainer import train
from tests.test_rl_training import ENV_ID, TINY_ENV, _assert_same_parameters, _table, tiny_config


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_resume_after_a_kill_equals_continuing(tmp_path: Path, monkeypatch, algo: str) -> None:
    config = tiny_config(algo, n_timesteps=150)
    continuous = train(config, tmp_path / "continuous", progress=False)

    original = TrainingCallback._on_step

    def killed_at_80(self: TrainingCallback) -> bool:
        if self.num_timesteps >= 80:
            raise KeyboardInterrupt  # stands for SIGKILL: nothing after this point runs
        return original(self)

    monkeypatch.setattr(TrainingCallback, "_on_step", killed_at_80)
    run_dir = tmp_path / "killed"
    with pytest.raises(KeyboardInterrupt):
        train(config, run_dir, progress=False)
    monkeypatch.undo()
    assert list_checkpoints(run_dir)[-1].name == "step_0000000050"
    steps = [int(r["timesteps"]) for r in _table(run_dir / "progress.csv")]
    assert max(steps) > 50  # the killed run logged past its last checkpoint
    resumed = train(config, run_dir, resume=True, progress=False)
    assert resumed.num_timesteps == continuous.num_timesteps == 150
    _assert_same_parameters(resumed, continuous)
    for table in ("episodes.csv", "evaluations.csv", "progress.csv"):
        assert _table(run_dir / table) == _table(tmp_path / "continuous" / table), table


@pytest.mark.slow
def test_cli_sigkill_and_resume(tmp_path: Path) -> None:
    """Kill ``experiments.train_rl`` with SIGKILL after its first checkpoint, then --resume."""
    out = tmp_path / "run"
    args = [
        sys.executable,
        "-m",
        "experiments.train_rl",
        "--algo",
        "ppo",
        "--env",
        ENV_ID,
        "--out",
        str(out),
        "--no-progress",
        "--set",
        "n_timesteps=400",
        "--set",
        "n_envs=1",
        "--set",
        "vec_env=dummy",
        "--set",
        f"env_kwargs={TINY_ENV}",
        "--set",
        "n_steps=20",
        "--set",
        "batch_size=20",
        "--set",
        "checkpoint_freq=100",
        "--set",
        "eval_freq=100",
        "--set",
        "n_eval_episodes=1",
        "--set",
        "reference_agents=[]",
    ]
    process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while not list_checkpoints(out) and time.time() < deadline:
        time.sleep(0.2)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert list_checkpoints(out), "no checkpoint before the deadline"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments.train_rl",
            "--out",
            str(out),
            "--resume",
            "--no-progress",
        ],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    steps = np.array([int(r["timesteps"]) for r in _table(out / "progress.csv")])
    assert steps[-1] == 400 and np.all(np.diff(steps) >= 0)
    assert (out / "model.zip").exists()


def test_tensorboard_events_of_a_resumed_run_have_no_duplicates(
    tmp_path: Path, monkeypatch
) -> None:
    pytest.importorskip("tensorboard")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    original = TrainingCallback._on_step

    def killed_at_80(self: TrainingCallback) -> bool:
        if self.num_timesteps >= 80:
            raise KeyboardInterrupt
        return original(self)

    config = tiny_config("ppo", n_timesteps=150)
    monkeypatch.setattr(TrainingCallback, "_on_step", killed_at_80)
    with pytest.raises(KeyboardInterrupt):
        train(config, tmp_path, progress=False)
    monkeypatch.undo()
    # TensorBoard reads a folder's event files in name order, and a name is the second, host,
    # pid and a per-process writer counter: within one second and one process the counter's
    # 9 -> 10 sorts the resumed file first. A real resume is a later process, a later second.
    time.sleep(1.1)
    train(config, tmp_path, resume=True, progress=False)
    events = EventAccumulator(str(tmp_path / "tb"))
    events.Reload()
    steps = [e.step for e in events.Scalars("rollout/ep_rew_mean")]
    assert steps == list(range(10, 151, 10))  # the killed run's 60 and 70 were purged
    assert [e.step for e in events.Scalars("eval/entropy_reduction_per_step")] == [50, 100, 150]
