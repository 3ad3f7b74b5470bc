"""A run killed while saving its final model never leaves a model without its normaliser."""

from __future__ import annotations

from pathlib import Path

import pytest
from stable_baselines3.common.vec_env import VecNormalize

from agents.rl.common.policy import MODEL_FILE, NORMALISER_FILE, ActingPolicy
from agents.rl.common.trainer import train
from tests.test_rl_training import tiny_config


def test_kill_while_saving_the_final_model(tmp_path: Path, monkeypatch) -> None:
    config = tiny_config(
        "ppo", n_timesteps=20, eval_freq=0, normalize={"norm_obs": True, "norm_reward": True}
    )
    original = VecNormalize.save

    def killed(self: VecNormalize, path: str) -> None:
        if Path(path).parent == run_dir:  # the final save, not a checkpoint's
            raise KeyboardInterrupt  # stands for SIGKILL
        original(self, path)

    run_dir = tmp_path / "run"
    monkeypatch.setattr(VecNormalize, "save", killed)
    with pytest.raises(KeyboardInterrupt):
        train(config, run_dir, progress=False)
    monkeypatch.undo()
    assert not (run_dir / MODEL_FILE).exists()  # not a model that skips normalisation
    with pytest.raises(FileNotFoundError):
        ActingPolicy.load(run_dir)
    train(config, run_dir, resume=True, progress=False)
    assert (run_dir / MODEL_FILE).exists() and (run_dir / NORMALISER_FILE).exists()
    assert ActingPolicy.load(run_dir).normaliser is not None
