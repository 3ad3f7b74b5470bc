"""Rendering of the team world: images from both APIs, the library render checks, and what a
frame draws (on the tiny world of world_fixtures)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from pettingzoo.test import parallel_api_test, render_test
from pettingzoo.utils.conversions import parallel_to_aec

import envs  # noqa: F401  (registers ManySensor/TeamExploration-v0)
from envs.team import CentralisedTeamEnv, TeamExplorationEnv, TeamWorld
from envs.team.render import Frame, draw_frame, render_rgb


def test_rgb_array_image_and_it_changes_after_a_step(tiny):
    env = TeamExplorationEnv(tiny, render_mode="rgb_array")
    env.reset()
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape[1] == 1200 and 300 <= first.shape[0] <= 1400
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10  # a picture, not a blank
    env.step({a: np.array([15.0, 15.0]) for a in env.agents})
    second = env.render()
    assert second.shape == first.shape and not np.array_equal(first, second)


def test_no_render_mode_renders_nothing_and_bad_modes_are_refused(tiny):
    env = TeamExplorationEnv(tiny)
    env.reset()
    assert env.render() is None
    with pytest.raises(ValueError, match=r"render_mode must be None or one of \['rgb_array'\]"):
        TeamExplorationEnv(tiny, render_mode="human")


def test_pettingzoo_checks_with_render_mode(tiny):
    parallel_api_test(TeamExplorationEnv(tiny, render_mode="rgb_array"), num_cycles=10)

    def env_fn(render_mode=None):
        # render_test builds a "human" env first only to read the declared modes; there is no
        # human mode, so that one env is built without rendering.
        mode = None if render_mode == "human" else render_mode
        return parallel_to_aec(TeamExplorationEnv(tiny, render_mode=mode))

    render_test(env_fn)


@pytest.mark.filterwarnings("ignore:.*not having a spec")
def test_gymnasium_checks_with_render_mode(tiny):
    env = CentralisedTeamEnv(tiny, render_mode="rgb_array")
    check_env(env)
    made = gym.make("ManySensor/TeamExploration-v0", config=tiny, render_mode="rgb_array")
    # Through the spec, check_env also re-makes the env in every declared render mode.
    check_env(made.unwrapped)
    made.reset(seed=0)
    assert made.render().dtype == np.uint8


def test_frame_draws_regions_goals_paths_and_sensor_circles(tiny):
    world = TeamWorld(tiny)
    for _ in range(4):
        world.step({i: np.array([15.0, 8.0]) for i in np.flatnonzero(world.alive)})
    assert world.known, "the tiny world should know some regions after four steps"
    planned = tuple(np.array([p, [8.0, 8.0]]) for p in world.positions)
    frame = Frame.of(world, planned)
    fig = Figure()
    ax = fig.add_subplot()
    draw_frame(ax, world, frame)
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)]
    sizes = sorted(len(c.get_paths()) for c in polys)
    unexplored = int((~world.goal_explored).sum())
    assert sizes == sorted([len(world.known), unexplored]) or (
        unexplored == 0 and sizes == [len(world.known)]
    )
    known = next(c for c in polys if len(c.get_paths()) == len(world.known))
    assert np.array_equal(known.get_array(), [r.reward for r in world.known])
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    radii = sorted(c.get_radius() for c in circles)
    n_alive = int(world.alive.sum())
    assert radii == sorted([tiny.long_range] * n_alive + [tiny.close_range] * n_alive)
    # Per robot: trail, start, planned path, pose.
    assert len(ax.lines) == 4 * tiny.n_robots
    # The frame is a copy: stepping on does not change it.
    before = frame.positions.copy()
    world.step({i: np.array([1.0, 1.0]) for i in np.flatnonzero(world.alive)})
    assert np.array_equal(frame.positions, before)
    assert render_rgb(world, planned, width=400).shape[1] == 400
