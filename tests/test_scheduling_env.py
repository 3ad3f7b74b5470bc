"""The sensor-scheduling environment: API checks, determinism, reward, physics sanity, errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from envs.scheduling import SensorSchedulingEnv
from envs.scheduling.wrappers import CameraSlots, DiscreteCamera, TopKScores

ENV_IDS = [f"ManySensor/{name}-v0" for name in envs.SCHEDULING_SCENES]
# Fewer pixels and coarser voxels keep multi-step tests fast; physics and API are the same.
FAST = {"image_scale": 0.4, "resolution": 0.1}


def _rollout(env: gym.Env, actions: list[np.ndarray], seed: int) -> tuple[list, list, list]:
    obs, info = env.reset(seed=seed)
    observations, rewards, infos = [obs], [], [info]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return observations, rewards, infos


def _one_hot(k: int, n: int = 20) -> np.ndarray:
    a = np.zeros(n, dtype=np.int8)
    a[k] = 1
    return a


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_env_checkers_pass(env_id: str) -> None:
    env = gym.make(env_id)
    try:
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    finally:
        env.close()


def test_async_vector_env_steps() -> None:
    vec = gym.make_vec("ManySensor/LadderScan-v0", num_envs=2, vectorization_mode="async", **FAST)
    try:
        obs, _ = vec.reset(seed=3)
        assert obs["camera_summaries"].shape == (2, 20, 4)
        actions = np.zeros((2, 20), dtype=np.int8)
        actions[:, [0, 4]] = np.eye(2, dtype=np.int8)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        assert rewards.shape == (2,) and np.all(rewards >= 0)
    finally:
        vec.close()


def test_same_seed_same_episode_and_seeds_differ_with_noise() -> None:
    env = gym.make("ManySensor/SurpriseValve-v0", episode_length=12, **FAST)
    actions = [_one_hot(t % 20) for t in range(12)]
    try:
        obs_a, rew_a, info_a = _rollout(env, actions, seed=5)
        obs_b, rew_b, info_b = _rollout(env, actions, seed=5)
        obs_c, rew_c, _ = _rollout(env, actions, seed=6)
    finally:
        env.close()
    assert rew_a == rew_b
    for a, b in zip(obs_a, obs_b, strict=True):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    assert info_a == info_b
    assert rew_a != rew_c
    assert "episode_summary" in info_a[-1]


def test_reward_equals_recomputed_entropy_loss() -> None:
    env = gym.make("ManySensor/StairClimb-v0", map_size=6.0, k_max=2, **FAST)
    try:
        env.reset(seed=0)
        grid = env.unwrapped.model.grid
        before, _ = grid.recompute_metrics()
        for t in range(8):
            action = np.zeros(20, dtype=np.int8)
            action[[t, 19 - t]] = 1
            _, reward, _, _, info = env.step(action)
            after, surface = grid.recompute_metrics()
            assert reward == pytest.approx(before - after, abs=1e-3)
            assert info["map_entropy"] == pytest.approx(after, abs=1e-3)
            assert info["surface_count"] == surface
            before = after
    finally:
        env.close()


def test_all_cameras_every_step_beat_round_robin() -> None:
    steps = 15
    totals = {}
    for name, k_max in (("all", 20), ("round_robin", 1)):
        env = gym.make("ManySensor/LadderScan-v0", k_max=k_max, episode_length=steps, **FAST)
        try:
            if name == "all":
                actions = [np.ones(20, dtype=np.int8)] * steps
            else:
                actions = [_one_hot(t % 20) for t in range(steps)]
            _, rewards, _ = _rollout(env, actions, seed=1)
        finally:
            env.close()
        totals[name] = sum(rewards)
    assert totals["all"] > totals["round_robin"] > 0


def test_invalid_actions_name_the_problem() -> None:
    env = gym.make("ManySensor/LadderScan-v0", k_max=2)
    try:
        env.reset(seed=0)
        with pytest.raises(ValueError, match=r"shape \(20,\)"):
            env.step(np.zeros(19, dtype=np.int8))
        with pytest.raises(ValueError, match="0 or 1"):
            env.step(np.full(20, 2, dtype=np.int8))
        with pytest.raises(ValueError, match="selects 3 cameras but k_max = 2"):
            env.step(np.r_[np.ones(3), np.zeros(17)].astype(np.int8))
        entropy = env.unwrapped.model.grid.entropy
        _, reward, _, _, info = env.step(np.zeros(20, dtype=np.int8))
        assert reward == 0.0 and info["cameras"] == () and info["sim_time"] > 0
        assert env.unwrapped.model.grid.entropy == entropy
    finally:
        env.close()


def test_bad_config_names_the_key() -> None:
    with pytest.raises(ValueError, match="k_max"):
        SensorSchedulingEnv(scene="ladder_scan", k_max=0)
    with pytest.raises(ValueError, match="time_mode"):
        SensorSchedulingEnv(scene="ladder_scan", time_mode="realtime")
    with pytest.raises(ValueError, match="unknown config key 'kmax'"):
        SensorSchedulingEnv(scene="ladder_scan", kmax=1)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("step_time", math.inf),
        ("resolution", math.nan),
        ("planning_time", math.inf),
        ("k_max", True),
        ("episode_length", True),
        ("summary_rays", 4),
        ("summary_rays", (4, True)),
        ("entropy_grid_cells", "884"),
        ("entropy_grid_extent", 2.0),
    ],
)
def test_bad_config_values_are_refused_before_anything_runs(key: str, value: object) -> None:
    with pytest.raises(ValueError, match=f"config '{key}' must be"):
        SensorSchedulingEnv(scene="ladder_scan", **{key: value})


def test_compute_time_mode_uses_declared_planning_time() -> None:
    env = SensorSchedulingEnv(scene="ladder_scan", time_mode="compute", k_max=2, **FAST)
    try:
        env.reset(seed=0)
        env.model.declare_planning_time(0.2)
        action = np.zeros(20, dtype=np.int8)
        action[[0, 5]] = 1
        _, _, _, _, info = env.step(action)
        assert info["planning_time"] == 0.2
        assert info["step_time"] == pytest.approx(0.2 + 2 * 0.45)
        assert info["sim_time"] == pytest.approx(info["step_time"])
        # Fewer cameras than k_max: only the acquisitions made take time.
        env.model.declare_planning_time(0.1)
        _, _, _, _, info = env.step(_one_hot(3))
        assert info["step_time"] == pytest.approx(0.1 + 1 * 0.45)
        assert info["sim_time"] == pytest.approx(0.2 + 2 * 0.45 + 0.1 + 0.45)
    finally:
        env.close()


def test_wrappers_map_actions_and_masks() -> None:
    discrete = DiscreteCamera(gym.make("ManySensor/LadderScan-v0", **FAST), forbidden=[3])
    try:
        # The forbidden camera is not in the space: actions index the 19 allowed cameras.
        assert discrete.action_space == gym.spaces.Discrete(19)
        np.testing.assert_array_equal(discrete.action(2), _one_hot(2))
        np.testing.assert_array_equal(discrete.action(3), _one_hot(4))
        chosen = {int(np.flatnonzero(discrete.action(a))[0]) for a in range(19)}
        assert chosen == set(range(20)) - {3}
        assert discrete.action_masks().all() and discrete.action_masks().shape == (19,)
        with pytest.raises(ValueError, match=r"action must be in \[0, 18\]"):
            discrete.action(19)
        discrete.reset(seed=0)
        _, _, _, _, info = discrete.step(7)
        assert info["cameras"] == (8,)
    finally:
        discrete.close()
    plain = DiscreteCamera(gym.make("ManySensor/LadderScan-v0", **FAST))
    assert plain.action_space == gym.spaces.Discrete(20)
    np.testing.assert_array_equal(plain.action(7), _one_hot(7))
    plain.close()
    base = gym.make("ManySensor/LadderScan-v0", k_max=3, **FAST)
    with pytest.raises(ValueError, match="k_max = 1"):
        DiscreteCamera(base)
    top = TopKScores(base)
    scores = np.linspace(-1, 1, 20)
    assert set(np.flatnonzero(top.action(scores))) == {17, 18, 19}
    slots = CameraSlots(base)
    assert slots.action_space == gym.spaces.MultiDiscrete([21, 21, 21])
    np.testing.assert_array_equal(np.flatnonzero(slots.action([4, 4, 20])), [4])
    assert slots.action_masks().shape == (63,)
    base.close()


@pytest.mark.parametrize(
    ("wrap", "k_max"),
    [(DiscreteCamera, 1), (lambda e: DiscreteCamera(e, forbidden=[2]), 1), (TopKScores, 3)]
    + [(CameraSlots, 3)],
)
def test_wrapped_envs_pass_the_env_checkers(wrap, k_max: int) -> None:
    # gymnasium's checker recreates the env from env.spec, which needs the wrappers to record
    # their constructor arguments; they used to fail it with "cannot be recreated".
    env = wrap(gym.make("ManySensor/LadderScan-v0", k_max=k_max, episode_length=5, **FAST))
    try:
        gym_check_env(env, skip_render_check=True)
        sb3_check_env(env, warn=True)
        recreated = gym.make(env.spec)
        assert type(recreated) is type(env)
        recreated.close()
    finally:
        env.close()


def test_k_max_above_the_camera_count_is_an_error() -> None:
    # It used to be clamped silently, leaving the config (and stored results) saying 25.
    with pytest.raises(ValueError, match="k_max' must be at most the design's 20 cameras, got 25"):
        SensorSchedulingEnv(scene="ladder_scan", k_max=25, **FAST)
    env = SensorSchedulingEnv(scene="ladder_scan", k_max=20, **FAST)
    try:
        assert env.k_max == env.model.k_max == env.n_cameras == 20
    finally:
        env.close()


def test_raw_env_refuses_step_before_reset() -> None:
    env = SensorSchedulingEnv(scene="ladder_scan", **FAST)
    try:
        with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
            env.step(_one_hot(0))
        env.reset(seed=0)
        env.step(_one_hot(0))  # fine once reset
    finally:
        env.close()


def test_render_returns_an_image() -> None:
    env = gym.make("ManySensor/LadderScan-v0", render_mode="rgb_array", **FAST)
    try:
        env.reset(seed=0)
        env.step(_one_hot(0))
        image = env.render()
        assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
        assert image.std() > 0
    finally:
        env.close()


def _rss_bytes() -> int:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * 4096


def test_thousand_random_steps_without_errors_or_memory_growth() -> None:
    env = gym.make(
        "ManySensor/StairClimb-v0", k_max=3, episode_length=100, image_scale=0.25, resolution=0.1
    )
    env.action_space.seed(0)
    try:
        env.reset(seed=0)
        rss_after_first_episode = None
        for _ in range(1000):
            _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            assert np.isfinite(reward)
            if terminated or truncated:
                env.reset()
                if rss_after_first_episode is None:
                    rss_after_first_episode = _rss_bytes()
        growth = _rss_bytes() - rss_after_first_episode
        assert growth < 20 * 2**20, f"memory grew by {growth / 2**20:.1f} MiB over 9 episodes"
    finally:
        env.close()


def _summaries_recomputed(env: SensorSchedulingEnv) -> tuple[np.ndarray, bool]:
    """(K, 2) ray-summary columns rebuilt from the map and the robot, and whether any ray is
    blocked by the robot."""
    from envs.map_queries import ray_entropy_summary

    model, builder = env.model, env._observer
    positions, rotations = model.camera_poses()
    local, lengths = builder._summary_directions, builder._summary_lengths
    out, any_blocked = np.zeros((len(positions), 2)), False
    for k in range(len(positions)):
        directions = local @ rotations[k].T
        origins = np.repeat(positions[k][None], len(local), axis=0)
        blocked = model.robot_first_hit(origins, directions, lengths).distance
        any_blocked |= bool(np.isfinite(blocked).any())
        share = np.minimum(blocked, lengths) / lengths
        ends = origins + directions * (share * lengths)[:, None]
        entropy, unknown, _ = ray_entropy_summary(model.grid, origins, ends)
        out[k] = (entropy * share).mean(), (unknown * share).mean()
    return out, any_blocked


def test_observation_contents_follow_their_definitions() -> None:
    """Beyond shapes: posture relative to the start, the ray summaries weighted by the share
    of each ray the robot leaves free (recomputed from the map), activation counts and steps
    since the last use (1/T for the camera used in the step just taken)."""
    env = SensorSchedulingEnv(scene="ladder_scan", episode_length=10, summary_rays=(8, 6), **FAST)
    try:
        obs, _ = env.reset(seed=0)
        np.testing.assert_array_equal(obs["posture"][:3], 0.0)
        env.step(_one_hot(3))
        obs, *_ = env.step(_one_hot(5))
        summaries = obs["camera_summaries"]
        expected_uses = np.zeros(20)
        expected_uses[[3, 5]] = 0.1
        np.testing.assert_allclose(summaries[:, 2], expected_uses, atol=1e-7)
        expected_since = np.ones(20)
        expected_since[3], expected_since[5] = 0.2, 0.1
        np.testing.assert_allclose(summaries[:, 3], expected_since, atol=1e-7)
        np.testing.assert_allclose(summaries[:, :2], _summaries_recomputed(env)[0], atol=1e-6)
        obs, _ = env.reset(seed=0)  # here the robot blocks some summary rays
        recomputed, any_blocked = _summaries_recomputed(env)
        assert any_blocked
        np.testing.assert_allclose(obs["camera_summaries"][:, :2], recomputed, atol=1e-6)
    finally:
        env.close()
