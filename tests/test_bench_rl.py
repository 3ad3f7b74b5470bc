"""bench_rl's core on a tiny setting: both phases step the requested envs and count right."""

from __future__ import annotations

import numpy as np
import pytest

from agents.rl.common.config import load_hyperparams
from experiments.bench.bench_rl import _random_masks, main, measure

TINY = {
    "n_envs": 2,
    "vec_env": "dummy",
    "env_kwargs": {"image_scale": 0.25, "resolution": 0.2, "episode_length": 5, "k_max": 2},
    "n_steps": 6,
    "batch_size": 6,
    "n_epochs": 1,
}


def test_random_masks_select_exactly_k_max_cameras() -> None:
    masks = _random_masks(np.random.default_rng(0), 50, 7, 3)
    assert masks.shape == (50, 7) and masks.dtype == np.int8
    assert set(np.unique(masks)) <= {0, 1}
    np.testing.assert_array_equal(masks.sum(axis=1), 3)
    assert len({m.tobytes() for m in masks}) > 1  # random, not one fixed choice


def test_measure_counts_the_steps_of_both_phases() -> None:
    config = load_hyperparams("ppo", "ManySensor/LadderScan-v0", overrides=TINY)
    result = measure(config, steps=20)
    # whole rollouts of 6 vector steps x 2 envs, alternating: 2 rounds for 20 steps
    assert result.raw_steps == 24
    assert result.train_steps == 24
    assert result.raw_cameras_per_step == 2.0
    assert 0.0 <= result.train_cameras_per_step <= 2.0
    assert 0.0 < result.rollout_s < result.train_s
    assert len(result.round_ratios) == 2 and min(result.round_ratios) > 0
    assert result.ratio == pytest.approx(
        (result.train_steps / result.train_s) / (result.raw_steps / result.raw_s)
    )


def test_measure_rejects_an_algorithm_without_the_native_action() -> None:
    config = load_hyperparams(
        "maskable_ppo", "ManySensor/LadderScan-v0", overrides={**TINY, "env_kwargs": {}}
    )
    with pytest.raises(ValueError, match="algo must be one of"):
        measure(config, steps=2)


def test_main_prints_the_headline_last(capsys: pytest.CaptureFixture[str]) -> None:
    main(
        ["--steps", "12", "--vec-env", "dummy", "--envs", "1", "--set", "n_steps=6"]
        + ["--set", "batch_size=6", "--set", "n_epochs=1"]
        + ["--set", "env_kwargs={image_scale: 0.25, resolution: 0.2, episode_length: 5}"]
    )
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("rl_train_vs_env_throughput=")
    assert float(last.split("=")[1]) > 0


def test_unknown_override_is_an_error_naming_the_key() -> None:
    with pytest.raises(ValueError, match="n_stepz"):
        main(["--set", "n_stepz=3"])
