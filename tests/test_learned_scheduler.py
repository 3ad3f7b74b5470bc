"""The learned scheduler of issue 19: family mix and domain randomisation, calibrated features,
the per-camera scoring policy, and the shipped model acting within k_max."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401
from agents import make_scheduler
from agents.rl.actor_critic.scoring import CameraScoringPolicy
from agents.rl.camera_features import (
    FEATURE_KEY,
    CalibratedFeatures,
    CameraFeatureModel,
    camera_features,
)
from agents.rl.common.config import load_hyperparams
from envs.design import load_design
from envs.geometry import quaternion_to_matrix
from envs.rig import default_design_path
from envs.scheduling.randomisation import DomainRandomisation

TINY = {"resolution": 0.2, "image_scale": 0.1, "episode_length": 4}
MIX = {
    "family": ["room", "stairs", "corridor"],
    "split": "train",
    "randomisation": {"noise_scale": [0.5, 2.0], "rotation_jitter_deg": 3.0},
}


def test_camera_features_against_a_hand_computed_case() -> None:
    information = np.array([0.0, 10.0, 30.0, 10.0])
    returns = np.array([0.5, 0.2, 0.9, 1.0])
    features = camera_features(information, returns)
    expected = np.array(
        [
            [0.0, 0.0, 0.0, 1.0, 0.5],
            [1 / 3, 0.2, math.log10(11) / 6, 1 / 3, 0.2],
            [1.0, 0.6, math.log10(31) / 6, 0.0, 0.9],
            [1 / 3, 0.2, math.log10(11) / 6, 2 / 3, 1.0],
        ]
    )
    np.testing.assert_allclose(features, expected, rtol=1e-6)
    silent = camera_features(np.zeros(3), np.ones(3))
    np.testing.assert_array_equal(silent[:, :3], 0.0)
    assert camera_features(np.array([1e30]), np.ones(1))[0, 2] == 2.0  # clipped


def test_randomisation_validates_and_stays_within_its_ranges() -> None:
    with pytest.raises(ValueError, match="randomisation.jitter: unknown key"):
        DomainRandomisation.from_mapping({"jitter": 1.0})
    with pytest.raises(ValueError, match="noise_scale"):
        DomainRandomisation.from_mapping({"noise_scale": [2.0, 1.0]})
    with pytest.raises(ValueError, match="rotation_jitter_deg"):
        DomainRandomisation.from_mapping({"rotation_jitter_deg": 45})
    assert not DomainRandomisation.from_mapping(None).active
    design = load_design(default_design_path())
    settings = DomainRandomisation.from_mapping(MIX["randomisation"])
    first = settings.apply(design, np.random.default_rng(7))
    assert first == settings.apply(design, np.random.default_rng(7))  # a pure function of the rng
    factor = first.intrinsics.axial_noise / design.intrinsics.axial_noise
    assert 0.5 <= factor <= 2.0
    turns = []
    for before, after in zip(design.sensors, first.sensors, strict=True):
        assert after.position == before.position  # optical centres never move
        turned = quaternion_to_matrix(after.quaternion)
        relative = turned @ quaternion_to_matrix(before.quaternion).T
        turns.append(math.degrees(math.acos(np.clip((np.trace(relative) - 1) / 2, -1, 1))))
    assert max(turns) <= 3.0 + 1e-6 and min(turns) > 0


def test_family_mix_is_deterministic_per_seed_and_passes_check_env() -> None:
    env = gym.make("ManySensor/Procedural-v0", **MIX, **TINY)
    try:
        first, info = env.reset(seed=11)
        noise = env.unwrapped.model.intrinsics.axial_noise
        families = {info["family"]}
        for seed in range(6):
            families.add(env.reset(seed=seed)[1]["family"])
        again, info_again = env.reset(seed=11)
        assert info_again["scene"] == info["scene"] and info_again["family"] == info["family"]
        assert env.unwrapped.model.intrinsics.axial_noise == noise
        for key in first:
            np.testing.assert_array_equal(first[key], again[key])
        assert len(families) >= 2  # seeds 0-5 and 11 drew more than one family
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()
    with pytest.raises(ValueError, match="family must be one of"):
        gym.make("ManySensor/Procedural-v0", family=["room", "volcano"])
    with pytest.raises(ValueError, match="distinct"):
        gym.make("ManySensor/Procedural-v0", family=["room", "room"])


def test_wrapper_and_scheduler_compute_the_same_features() -> None:
    wrapped = CalibratedFeatures(gym.make("ManySensor/LadderScan-v0", **TINY))
    plain = gym.make("ManySensor/LadderScan-v0", **TINY)
    try:
        observation, _ = wrapped.reset(seed=3)
        raw, _ = plain.reset(seed=3)
        features = CameraFeatureModel()
        features.reset(plain.unwrapped.model, 3)
        assert wrapped.observation_space.contains(observation)
        for step in range(3):
            mine = features.observe(raw, plain.unwrapped.model)
            np.testing.assert_array_equal(mine[FEATURE_KEY], observation[FEATURE_KEY])
            mask = np.zeros(wrapped.unwrapped.n_cameras, dtype=np.int8)
            mask[(5 * step) % len(mask)] = 1
            features.commit(plain.unwrapped.model, mask)
            observation, *_ = wrapped.step(mask)
            raw, *_ = plain.step(mask)
        # The acquired camera's return model learnt from its frame: features moved.
        assert features.predictor.returns.returns.sum() > 0
    finally:
        wrapped.close()
        plain.close()


def test_scoring_policy_is_permutation_equivariant() -> None:
    env = CalibratedFeatures(gym.make("ManySensor/LadderScan-v0", **TINY))
    try:
        observation, _ = env.reset(seed=0)
        policy = CameraScoringPolicy(
            env.observation_space,
            env.action_space,
            lambda _: 3e-4,
            features_extractor_kwargs={"camera_dim": 8, "global_dim": 8},
        )
        # Perturb the near-zero last layer so that the learnt part matters too.
        th.nn.init.normal_(policy.mlp_extractor.score[-1].weight)
        batch = {k: th.as_tensor(v)[None] for k, v in observation.items()}
        order = th.as_tensor(np.random.default_rng(0).permutation(env.unwrapped.n_cameras))
        permuted = {
            k: v[:, order] if k in ("camera_poses", "camera_summaries", FEATURE_KEY) else v
            for k, v in batch.items()
        }
        with th.no_grad():
            logits = policy.get_distribution(batch).logits
            logits_permuted = policy.get_distribution(permuted).logits
            values = policy.predict_values(batch)
            values_permuted = policy.predict_values(permuted)
        th.testing.assert_close(logits_permuted, logits[:, order])
        th.testing.assert_close(values_permuted, values)
    finally:
        env.close()


def test_hybrid_config_validates_the_scene_arguments() -> None:
    config = load_hyperparams("ppo_hybrid", "ManySensor/Procedural-v0")
    assert config.env_kwargs["k_max"] == 1 and len(config.env_kwargs["family"]) == 7
    bad = {**config.env_kwargs, "randomisation": {"noise": 1}}
    with pytest.raises(ValueError, match="randomisation.noise: unknown key"):
        load_hyperparams("ppo_hybrid", "ManySensor/Procedural-v0", overrides={"env_kwargs": bad})
    bad = {**config.env_kwargs, "family": ["moon"]}
    with pytest.raises(ValueError, match="family must be one of"):
        load_hyperparams("ppo_hybrid", "ManySensor/Procedural-v0", overrides={"env_kwargs": bad})
    with pytest.raises(ValueError, match="grid_encoder"):
        load_hyperparams(
            "ppo_hybrid",
            "ManySensor/Procedural-v0",
            overrides={"policy_kwargs": {"features_extractor_kwargs": {"grid_encoder": "mlp"}}},
        )


@pytest.mark.parametrize("name", ["learned", "learned_sampled"])
def test_shipped_model_loads_and_acts_within_k_max(name: str) -> None:
    scheduler = make_scheduler(name)
    env = gym.make("ManySensor/StairClimb-v0", **TINY)
    try:
        observation, _ = env.reset(seed=1)
        model = env.unwrapped.model
        with pytest.warns(UserWarning, match="other environment settings"):
            scheduler.reset(model, seed=1)
        chosen = []
        for _ in range(TINY["episode_length"]):
            mask = scheduler.act(observation, model)
            assert mask.shape == (model.n_cameras,) and mask.sum() <= model.k_max
            chosen.append(mask.copy())
            observation, *_ = env.step(mask)
        scheduler.reset(model, seed=1)  # the same seed replays the same choices
        observation, _ = env.reset(seed=1)
        for expected in chosen:
            mask = scheduler.act(observation, model)
            np.testing.assert_array_equal(mask, expected)
            observation, *_ = env.step(mask)
        with pytest.raises(ValueError, match="camera_poses"):
            scheduler.act({**observation, "camera_poses": observation["camera_poses"][:3]}, model)
    finally:
        env.close()
    wide = gym.make("ManySensor/StairClimb-v0", k_max=2, **TINY)
    try:
        wide.reset(seed=0)
        with pytest.raises(ValueError, match="k_max = 1"):
            scheduler.reset(wide.unwrapped.model, seed=0)
    finally:
        wide.close()
