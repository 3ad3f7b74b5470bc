"""Bad RL inputs fail early with a ValueError naming the field (and the allowed values)."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from agents.rl.common.config import TrainingConfig, load_hyperparams
from agents.rl.common.policy import MODELS_DIR, ActingPolicy, read_run_config

ENV_ID = "ManySensor/LadderScan-v0"


def test_unknown_algo_is_a_value_error_listing_the_algorithms() -> None:
    with pytest.raises(ValueError, match=r"unknown algo 'ppo2'.*'maskable_ppo'"):
        load_hyperparams("ppo2", ENV_ID)


def test_unregistered_env_id_in_a_hyperparams_file_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "h.yaml"
    path.write_text(yaml.safe_dump({"ManySensor/Nope-v0": {"n_steps": 10}}))
    with pytest.raises(ValueError, match=r"'env_id' must be one of .*LadderScan-v0"):
        load_hyperparams("ppo", "ManySensor/Nope-v0", path)


@pytest.mark.parametrize(
    ("algo", "overrides", "named"),
    [
        ("ppo", {"n_steps": 0}, "'n_steps' must be an integer >= 1"),
        ("ppo", {"n_steps": -3}, "'n_steps' must be an integer >= 1"),
        ("ppo", {"batch_size": 0}, "'batch_size' must be an integer >= 1"),
        ("ppo", {"learning_rate": "lin_abc"}, "'learning_rate' must be like"),
        ("dqn", {"train_freq": [4, "episode"]}, "'train_freq' must be an integer >= 1 or"),
        ("dqn", {"train_freq": 0}, "'train_freq' must be an integer >= 1 or"),
        ("dqn", {"env_kwargs": {"k_max": 2}}, "needs env_kwargs 'k_max' = 1"),
        ("ppo", {"normalize": True}, "'normalize' must be a mapping"),
        ("ppo", {"env_kwargs": 3}, "'env_kwargs' must be a mapping"),
        (
            "ppo",
            {"policy_kwargs": {"features_extractor_kwargs": {"camera_dim": 0}}},
            "'camera_dim' must be an integer >= 1",
        ),
        (
            "maskable_ppo",
            {"policy_kwargs": {"features_extractor_kwargs": {"grid_encoder": "cnn"}}},
            "'grid_encoder' must be one of",
        ),
    ],
)
def test_bad_hyperparameter_names_itself(algo: str, overrides: dict[str, Any], named: str) -> None:
    with pytest.raises(ValueError, match=named):
        load_hyperparams(algo, ENV_ID, overrides=overrides)


def test_stored_config_missing_a_required_key() -> None:
    with pytest.raises(ValueError, match=r"missing required keys \['env_id'\]"):
        TrainingConfig.from_dict({"algo": "ppo"})


def test_missing_model_folder_is_a_value_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no model.zip"):
        ActingPolicy.load(tmp_path / "nowhere")
    with pytest.raises(ValueError, match=r"has no config\.yaml"):
        read_run_config(tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError):  # still a FileNotFoundError for existing callers
        read_run_config(tmp_path / "nowhere")


@pytest.mark.parametrize(
    ("model", "config_of"),
    [("ppo_LadderScan", "maskable_ppo_LadderScan"), ("maskable_ppo_LadderScan", "ppo_LadderScan")],
)
def test_model_of_another_algorithm_is_named(tmp_path: Path, model: str, config_of: str) -> None:
    folder = tmp_path / "mixed"
    shutil.copytree(MODELS_DIR / model, folder)
    shutil.copy(MODELS_DIR / config_of / "config.yaml", folder / "config.yaml")
    with pytest.raises(ValueError, match=r"config\.yaml names the wrong 'algo'"):
        ActingPolicy.load(folder)


def test_train_rl_design_and_scene_join_the_entrys_env_kwargs(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import experiments.train_rl as train_rl
    from envs.rig import default_design_path
    from envs.scenes import scene_path

    trained: list[TrainingConfig] = []
    monkeypatch.setattr(train_rl, "train", lambda config, *args, **kwargs: trained.append(config))
    yaml_kwargs = load_hyperparams("ppo", ENV_ID).env_kwargs
    design, scene = default_design_path(), scene_path("ladder_scan")
    argv = ["--algo", "ppo", "--env", ENV_ID, "--out", str(tmp_path / "run")]
    train_rl.main([*argv, "--design", str(design), "--scene", str(scene)])
    (config,) = trained
    assert config.env_kwargs == {**yaml_kwargs, "design": str(design), "scene": str(scene)}
    with pytest.raises(SystemExit):
        train_rl.main(["--resume", "--out", str(tmp_path / "run"), "--design", str(design)])
