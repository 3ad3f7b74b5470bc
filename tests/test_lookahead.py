"""The non-myopic planner (agents.lookahead), its ray kernel and the model's future poses."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the environments)
from agents import SCHEDULERS, make_scheduler
from agents.info_gain import rays_information
from agents.lookahead import (
    LookaheadScheduler,
    LookaheadSettings,
    SearchSettings,
    Views,
    beam_search,
)
from agents.ray_voxels import ray_voxel_gains
from agents.voxel_loss import expected_entropy_loss

ENV_ID = "ManySensor/LadderScan-v0"


def _env(**kwargs):
    return gym.make(ENV_ID, image_scale=0.25, episode_length=12, **kwargs)


@pytest.fixture(scope="module")
def ladder():
    env = _env()
    env.reset(seed=0)
    yield env
    env.close()


def _some_rays(model, n=64, seed=1):
    rng = np.random.default_rng(seed)
    positions, _ = model.camera_poses()
    origins = positions[rng.integers(0, len(positions), n)]
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return origins, directions


# ------------------------------------------------------------------- model: future poses
@pytest.mark.parametrize("future", [0.35, 0.8, 2.6])  # 2.6 s wraps the 1.5 s leg cycle
def test_camera_poses_at_equals_poses_after_moving_there(ladder, future):
    model = ladder.unwrapped.model
    now = model.camera_poses()
    predicted = model.camera_poses_at(future)
    np.testing.assert_array_equal(model.camera_poses()[0], now[0])  # state untouched
    np.testing.assert_array_equal(model.camera_poses()[1], now[1])
    start = model.time
    try:
        model.move_to(future)
        moved = model.camera_poses()
        moved_base = model.base_pose()
    finally:
        model.move_to(start)
    np.testing.assert_allclose(predicted[0], moved[0], atol=1e-12)
    np.testing.assert_allclose(predicted[1], moved[1], atol=1e-12)
    base = model.base_pose_at(future)
    np.testing.assert_allclose(base[0], moved_base[0], atol=1e-12)
    np.testing.assert_allclose(base[1], moved_base[1], atol=1e-12)


def test_leg_cameras_move_and_trunk_cameras_do_not(ladder):
    model = ladder.unwrapped.model
    now, later = model.camera_poses()[0], model.camera_poses_at(0.75)[0]
    moved = np.linalg.norm(later - now, axis=1) > 1e-3
    names = np.array(model.camera_names)
    assert moved.any()
    assert all("FR_" in n for n in names[moved])  # the ladder scene waves FR only
    period = model.scene.trajectory.duration  # one leg cycle: back where it started
    np.testing.assert_allclose(model.camera_poses_at(period)[0], now, atol=1e-9)


def test_robot_first_hit_at_matches_moving_and_restores_state(ladder):
    model = ladder.unwrapped.model
    origins, directions = _some_rays(model)
    before = model.robot_first_hit(origins, directions).distance
    future = model.robot_first_hit_at(0.75, origins, directions).distance
    np.testing.assert_array_equal(model.robot_first_hit(origins, directions).distance, before)
    start = model.time
    try:
        model.move_to(0.75)
        moved = model.robot_first_hit(origins, directions).distance
    finally:
        model.move_to(start)
    np.testing.assert_array_equal(future, moved)
    assert not np.array_equal(future, before)  # the leg did move through some rays


# ------------------------------------------------------------------------ ray kernel
@pytest.mark.parametrize("future_self_occlusion", [True, False])
def test_planned_steps_cast_from_the_future_poses(ladder, monkeypatch, future_self_occlusion):
    """Step h's rays start at the sampled cameras' poses at t + h·Δt and are cut where the
    robot, posed at that time, hides them; without future self-occlusion only step 0 is cut."""
    import agents.lookahead as lookahead

    model = ladder.unwrapped.model
    captured = {}
    views = LookaheadScheduler._views

    def record_views(self, model_, cameras, local, times):
        captured.update(cameras=cameras, local=local, times=times)
        return views(self, model_, cameras, local, times)

    def record_rays(grid, origins, ends, occluded):
        captured.update(origins=origins, ends=ends, occluded=occluded)
        return ray_voxel_gains(grid, origins, ends, occluded)

    monkeypatch.setattr(LookaheadScheduler, "_views", record_views)
    monkeypatch.setattr(lookahead, "ray_voxel_gains", record_rays)
    agent = make_scheduler(
        "lookahead", horizon=3, n_sampled_cameras=6, future_self_occlusion=future_self_occlusion
    )
    agent.reset(model, seed=4)
    agent.act(None, model)
    step = model.config["step_time"]
    np.testing.assert_allclose(captured["times"], model.time + step * np.arange(3))
    cameras, local = captured["cameras"], captured["local"]
    n = len(cameras) * local.shape[1]
    lengths = (model.intrinsics.max_range / local[:, :, 2]).reshape(-1)
    moving = hidden_later = False
    for h, t in enumerate(captured["times"]):
        positions, rotations = model.camera_poses_at(t)
        origins = np.repeat(positions[cameras], local.shape[1], axis=0)
        directions = np.einsum("mij,mrj->mri", rotations[cameras], local).reshape(-1, 3)
        rows = slice(h * n, (h + 1) * n)
        np.testing.assert_allclose(captured["origins"][rows], origins, atol=1e-12)
        np.testing.assert_allclose(
            captured["ends"][rows], origins + directions * lengths[:, None], atol=1e-9
        )
        hidden = model.robot_first_hit_at(t, origins, directions, lengths).distance
        expected = hidden if h == 0 or future_self_occlusion else np.full(n, np.inf)
        np.testing.assert_allclose(captured["occluded"][rows], expected, atol=1e-9)
        moving |= h > 0 and not np.allclose(origins, captured["origins"][:n])
        hidden_later |= h > 0 and bool(np.isfinite(hidden).any())
    # The sampled legs move and the body hides some later rays: the checks tell steps apart.
    assert moving and hidden_later


def test_ray_voxel_gains_agree_with_the_information_kernel(ladder):
    model = ladder.unwrapped.model
    ladder.step(np.eye(model.n_cameras, dtype=np.int8)[0])  # a map with known voxels
    origins, directions = _some_rays(model, n=200)
    ends = origins + 3.0 * directions
    occluded = np.where(np.arange(200) % 3 == 0, 0.5, np.inf)
    rays = ray_voxel_gains(model.grid, origins, ends, occluded)
    sums, counts = rays_information(model.grid, origins, ends, "expected_entropy_loss", occluded)
    np.testing.assert_array_equal(rays.visited, counts)  # same walks, same stopping rule
    ray = rays.ray_of_entry()
    # Same tables as rays_information, summed in another order.
    np.testing.assert_allclose(
        np.bincount(ray, rays.gains, minlength=200), sums, rtol=1e-6, atol=1e-9
    )
    # Each entry is eq. 13 at the voxel centre's range (range terms tabulated per mm), 0 beyond the
    # robot.
    grid, sensor = model.grid, model.grid.sensor_model
    centres = grid.grid_origin + (np.array(np.unravel_index(rays.ids, grid.shape)).T + 0.5) * (
        grid.resolution
    )
    distance = np.linalg.norm(centres - origins[ray], axis=1)
    expected = [
        0.0
        if d > occluded[r]
        else expected_entropy_loss(
            float(grid.log_odds.reshape(-1)[v]),
            d,
            grid.resolution,
            sensor.axial_noise_coefficient,
            sensor.gaussian,
            sensor.fixed_hit_probability,
            sensor.free_log_odds,
            sensor.clamp_min_log_odds,
            sensor.clamp_max_log_odds,
            sensor.clamp_max,
        )
        for v, d, r in zip(rays.ids, distance, ray, strict=True)
    ]
    np.testing.assert_allclose(rays.gains, expected, rtol=5e-3, atol=1e-5)
    assert (rays.gains[distance > occluded[ray]] == 0).all()
    assert rays.gains.max() > 0


# --------------------------------------------------------------------------- planner
def test_registered():
    assert SCHEDULERS["lookahead"] is LookaheadScheduler


@pytest.mark.parametrize(
    "bad",
    [
        {"horizon": 0},
        {"horizon": 2.5},
        {"discount": 0.0},
        {"discount": 1.5},
        {"beam_width": 0},
        {"metric": "entropy"},
        {"pixel_fraction": 0.0},
    ],
)
def test_settings_are_validated(bad):
    with pytest.raises(ValueError):
        LookaheadSettings(**bad)


def test_horizon_one_is_the_greedy_planner():
    env = _env()
    try:
        observation, _ = env.reset(seed=3)
        model = env.unwrapped.model
        greedy = make_scheduler("ours", ucb=False)
        look = make_scheduler("lookahead", horizon=1, discount=0.5, ucb=False)
        greedy.reset(model, seed=3)
        look.reset(model, seed=3)
        for _ in range(5):
            a, b = look.act(observation, model), greedy.act(observation, model)
            np.testing.assert_array_equal(a, b)
            # Same samples, same tables, same eq. 9 score.
            np.testing.assert_allclose(look.last_scores, greedy.last_scores, rtol=1e-6)
            np.testing.assert_allclose(look.last_information, greedy.last_information, rtol=1e-6)
            assert np.isfinite(greedy.last_scores).sum() == 20
            observation, *_ = env.step(b)
    finally:
        env.close()


def _episode_choices(seed, **settings):
    env = _env(k_max=3)
    try:
        observation, _ = env.reset(seed=seed)
        model = env.unwrapped.model
        agent = make_scheduler("lookahead", horizon=3, beam_width=2, **settings)
        agent.reset(model, seed=seed)
        choices, terminated = [], False
        while not terminated:
            mask = agent.act(observation, model)
            assert mask.sum() == 3  # k_max cameras every step, never more
            assert all(len(step) == 3 for step in agent.last_plan)
            assert len(agent.last_plan) == 3
            choices.append(tuple(np.flatnonzero(mask)))
            observation, _, terminated, _, _ = env.step(mask)
    finally:
        env.close()
    return choices


def test_k_max_respected_and_same_seed_same_choices():
    first = _episode_choices(seed=5)
    assert first == _episode_choices(seed=5)
    # UCB: the 20 cameras are all used within the first ceil(20 / 3) steps.
    assert {c for step in first[:7] for c in step} == set(range(20))


def _synthetic(now, later, overlap_ok):
    """Two cameras, two steps. Camera 0 sees voxels {0, 1} at both steps; camera 1 sees voxel 2
    now and voxel 3 later (or voxel 2 again when not ``overlap_ok``)."""
    voxel = np.array([0, 1, 2, 0, 1, 2 if not overlap_ok else 3])
    weight = np.array([now[0] / 2, now[0] / 2, now[1], later[0] / 2, later[0] / 2, later[1]])
    camera = np.array([0, 0, 1, 0, 0, 1])
    bounds = np.array([[0, 2, 3], [3, 5, 6]])
    return Views(voxel, weight, camera, bounds, np.ones(2), 4)


def _plan(views, horizon, discount=1.0):
    return beam_search(views, None, None, SearchSettings(horizon, discount, 4, 1))


def test_waits_for_a_view_that_stays_and_takes_the_one_that_goes():
    # Camera 0 is worth 1.0 now and later; camera 1 is worth 0.8 now and nothing later.
    views = _synthetic(now=(1.0, 0.8), later=(1.0, 0.0), overlap_ok=True)
    assert _plan(views, horizon=1) == ((0,),)  # greedy takes the best view now
    assert _plan(views, horizon=2) == ((1,), (0,))  # 0.8 + 1.0 beats 1.0 + 0
    # A steep discount makes the future not worth waiting for.
    assert _plan(views, horizon=2, discount=0.1)[0] == (0,)


def test_voxels_are_credited_once():
    # Camera 1 would see the same voxel again later: taking it twice earns nothing the second
    # time (1.0 + 0.9·0), so the plan switches cameras (1.0 + 0.9·0.5) instead.
    views = _synthetic(now=(0.5, 1.0), later=(0.5, 1.0), overlap_ok=False)
    assert _plan(views, horizon=2, discount=0.9) == ((1,), (0,))


def test_unused_cameras_come_first_with_ucb():
    views = _synthetic(now=(1.0, 0.1), later=(1.0, 0.1), overlap_ok=True)
    search = SearchSettings(horizon=2, discount=0.9, beam_width=4, k=1)
    plan = beam_search(views, np.zeros(2), np.array([False, True]), search)
    assert plan[0] == (1,)


def test_compute_aware_step_length_uses_the_configured_planning_time():
    env = _env(time_mode="compute", planning_time=0.2, acquisition_time=0.45)
    try:
        env.reset(seed=0)
        model = env.unwrapped.model
        look = make_scheduler("lookahead", horizon=2)
        look.reset(model, seed=0)
        assert look.step_duration(model) == pytest.approx(0.2 + 0.45)
    finally:
        env.close()
