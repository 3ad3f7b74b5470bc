"""The team exploration environment: PettingZoo and Gymnasium API checks, budgets, rewards,
determinism and action errors (on the tiny world of world_fixtures)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st
from pettingzoo.test import parallel_api_test

import envs  # noqa: F401  (registers ManySensor/TeamExploration-v0)
from envs.team import CentralisedTeamEnv, TeamConfig, TeamExplorationEnv, TeamWorld


def test_parallel_api(tiny):
    parallel_api_test(TeamExplorationEnv(tiny), num_cycles=40)


def test_gymnasium_wrapper_passes_check_env(tiny):
    env = CentralisedTeamEnv(tiny)
    check_env(env, skip_render_check=True)
    assert gym.make("ManySensor/TeamExploration-v0", config=tiny).unwrapped.world.config == tiny


def test_unknown_region_model_names_the_field(tiny):
    from dataclasses import replace

    with pytest.raises(ValueError, match="TeamConfig.region_model: unknown region model 'nope'"):
        TeamWorld(replace(tiny, region_model="nope"))


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 16), st.floats(0, 16)), min_size=1, max_size=25))
def test_budgets_are_never_exceeded(tiny, waypoints):
    world = TeamWorld(tiny)
    before = world.positions.copy()
    for w in waypoints:
        if world.done:
            break
        world.step({i: np.array(w) for i in np.flatnonzero(world.alive)})
        moved = np.hypot(*(world.positions - before).T)
        assert np.all(moved <= tiny.step + 1e-9)
        assert np.all(world.budgets >= 0)
        before = world.positions.copy()
    for trail in world.trails:
        t = np.array(trail)
        assert np.sum(np.hypot(*np.diff(t, axis=0).T)) <= tiny.budget + 1e-9


def test_rewards_count_every_region_once(tiny):
    """Walk back and forth through the world: the summed step rewards equal the rewards of the
    distinct parts and goals observed after the reset, however often a region is revisited."""
    world = TeamWorld(tiny)
    start_parts = world.truth_observed.copy()
    start_goals = world.goal_explored.copy()
    total = 0.0
    for k in range(40):
        target = np.array([15.0, 15.0]) if (k // 5) % 2 == 0 else np.array([1.0, 1.0])
        if world.done:
            break
        total += world.step({i: target for i in np.flatnonzero(world.alive)}).sum()
    new_parts = world.truth_observed & ~start_parts
    new_goals = world.goal_explored & ~start_goals
    expected = world.truth_rewards[new_parts].sum() + new_goals.sum() * tiny.exploration_reward
    assert new_parts.any() and new_goals.any()
    assert total == pytest.approx(expected)
    # Known primary regions never contain a position observed from.
    obs = world.observation_points()
    for r in world.known:
        from shapely import Polygon, intersects_xy

        assert not intersects_xy(Polygon(r.polygon), obs[:, 0], obs[:, 1]).any()


def test_same_config_same_episode(tiny):
    rng = np.random.default_rng(3)
    plan = rng.uniform(0, 16, size=(30, 3, 2))
    runs = []
    for _ in range(2):
        env = CentralisedTeamEnv(tiny)
        env.reset(seed=1)
        rewards = []
        for a in plan:
            _, r, term, trunc, _ = env.step(a)
            rewards.append(r)
            if term or trunc:
                break
        runs.append((rewards, env.world.positions.copy(), env.world.revealed.copy()))
    assert runs[0][0] == runs[1][0]
    assert np.array_equal(runs[0][1], runs[1][1]) and np.array_equal(runs[0][2], runs[1][2])


def test_bad_actions_raise_clear_errors(tiny):
    env = TeamExplorationEnv(tiny)
    env.reset()
    with pytest.raises(ValueError, match="robot 0: waypoint must be two finite numbers"):
        env.step({"robot_0": np.array([np.nan, 1.0])})
    with pytest.raises(ValueError, match=r"robot 1: waypoint \(17, 3\) lies outside the world"):
        env.step({"robot_1": np.array([17.0, 3.0])})
    with pytest.raises(ValueError, match="unknown agent 'robot_9'"):
        env.step({"robot_9": np.array([1.0, 1.0])})
    while "robot_0" in env.agents:
        env.step({"robot_0": np.array([16.0, 1.0])})
    assert env.world.budgets[0] == 0.0
    with pytest.raises(ValueError, match="agent 'robot_0' is done"):
        env.step({"robot_0": np.array([1.0, 1.0])})
    with pytest.raises(ValueError, match="robot 0 has no budget left"):
        env.world.step({0: np.array([1.0, 1.0])})


def test_config_validation_names_fields():
    with pytest.raises(ValueError, match="TeamConfig.density must be one of"):
        TeamConfig(density="dense")
    with pytest.raises(ValueError, match=r"TeamConfig.starts\[0\]"):
        TeamConfig(starts=((-1.0, 0.0),))
    with pytest.raises(ValueError, match="TeamConfig.budget must be finite and > 0"):
        TeamConfig(budget=float("nan"))


def test_observation_arrays_hold_the_known_regions(tiny):
    from dataclasses import replace

    env = TeamExplorationEnv(tiny)
    obs, _ = env.reset()
    regions = env.world.regions()
    o = obs["robot_1"]
    valid = o["region_info"][:, 2] == 1
    assert valid.sum() == len(regions) > 0
    assert sorted(o["region_info"][valid, 0]) == sorted(np.float32(r.reward) for r in regions)
    assert np.array_equal(o["self"][0, :2], env.world.positions[1].astype(np.float32))
    assert np.array_equal(o["others"][:, :2], env.world.positions[[0, 2]].astype(np.float32))
    assert o["explored"].sum() == env.world.explored.sum() > 0
    # Too small a pad keeps the highest rewards and counts the rest as left out.
    small = TeamExplorationEnv(replace(tiny, max_regions=3))
    obs, infos = small.reset()
    kept = obs["robot_0"]["region_info"][:, 0]
    rewards = sorted((r.reward for r in small.world.regions()), reverse=True)
    assert sorted(kept, reverse=True) == rewards[:3]
    assert infos["robot_0"]["regions_left_out"] == len(rewards) - 3
