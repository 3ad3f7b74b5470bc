"""The greedy oracle: its realised losses are the environment's rewards, and nothing beats it."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import envs  # noqa: F401  (registers the environments)
from agents import make_scheduler
from agents.oracle import GreedyOracle

# Noise off: the oracle's frames are then exactly the frames the environment acquires.
EXACT = {"resolution": 0.1, "image_scale": 0.25, "noise": False, "episode_length": 6}
OTHERS = ("round_robin", "random", "kriegel", "ours")


def _camera(action: np.ndarray) -> int | None:
    chosen = np.flatnonzero(action)
    return int(chosen[0]) if len(chosen) else None


@pytest.mark.parametrize("other", OTHERS)
def test_oracle_is_never_below_another_scheduler_on_the_same_step(other: str) -> None:
    env = gym.make("ManySensor/SurpriseValve-v0", **EXACT)
    oracle, scheduler = GreedyOracle(), make_scheduler(other)
    try:
        observation, _ = env.reset(seed=1)
        model = env.unwrapped.model
        oracle.reset(model, seed=1)
        scheduler.reset(model, seed=1)
        done = False
        while not done:
            action = scheduler.act(observation, model)
            entropy = model.grid.entropy
            oracle.act(observation, model)
            assert model.grid.entropy == entropy  # the oracle only looks
            observation, reward, done, _, _ = env.step(action)
            camera = _camera(action)
            if camera is not None:  # the oracle's loss for that camera is the realised reward
                assert oracle.last_losses[camera] == pytest.approx(reward, rel=1e-9, abs=1e-6)
            assert max(oracle.last_losses.max(), 0.0) >= reward - 1e-6
    finally:
        env.close()


def test_oracle_driving_the_env_realises_what_it_claims() -> None:
    env = gym.make("ManySensor/Procedural-v0", family="reveal", split="test", **EXACT)
    oracle = GreedyOracle()
    try:
        observation, _ = env.reset(seed=0)
        oracle.reset(env.unwrapped.model, seed=0)
        done = False
        while not done:
            action = oracle.act(observation, env.unwrapped.model)
            observation, reward, done, _, _ = env.step(action)
            assert reward == pytest.approx(oracle.last_total, rel=1e-9, abs=1e-6)
            assert reward == pytest.approx(max(oracle.last_losses.max(), 0.0), rel=1e-9, abs=1e-6)
    finally:
        env.close()


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 1000), st.integers(0, 4))
def test_every_trial_loss_matches_a_fresh_copy_of_the_map(seed: int, warmup: int) -> None:
    """The box restore between trials leaves the copy as a fresh deep copy would be."""
    env = gym.make("ManySensor/SurpriseValve-v0", **EXACT)
    oracle = GreedyOracle()
    try:
        observation, _ = env.reset(seed=seed)
        model = env.unwrapped.model
        oracle.reset(model, seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(warmup):
            observation, *_ = env.step(env.unwrapped.action_space.sample())
            rng.random()
        oracle.act(observation, model)
        for k in range(model.n_cameras):
            fresh = copy.deepcopy(model.grid)
            change = fresh.insert_depth_frame(model.acquire(k, None)).entropy_change
            assert oracle.last_losses[k] == pytest.approx(-change, rel=1e-9, abs=1e-6)
    finally:
        env.close()


def test_greedy_picks_with_k_max_two_and_determinism_with_noise() -> None:
    env = gym.make("ManySensor/SurpriseValve-v0", **{**EXACT, "k_max": 2})
    oracle = GreedyOracle()
    try:
        observation, _ = env.reset(seed=2)
        oracle.reset(env.unwrapped.model, seed=2)
        for _ in range(3):
            action = oracle.act(observation, env.unwrapped.model)
            assert action.sum() <= 2
            observation, reward, *_ = env.step(action)
            assert oracle.last_total >= oracle.last_losses.max() - 1e-9
            assert reward == pytest.approx(oracle.last_total, rel=1e-6, abs=1e-6)
    finally:
        env.close()
    noisy = {**EXACT, "noise": True}
    runs = []
    for _ in range(2):
        env = gym.make("ManySensor/SurpriseValve-v0", **noisy)
        observation, _ = env.reset(seed=5)
        oracle.reset(env.unwrapped.model, seed=5)
        actions = []
        for _ in range(3):
            actions.append(oracle.act(observation, env.unwrapped.model))
            observation, *_ = env.step(actions[-1])
        env.close()
        runs.append(np.stack(actions))
    np.testing.assert_array_equal(runs[0], runs[1])
