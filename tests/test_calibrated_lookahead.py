"""The lookahead fed by the calibrated predictions: per-voxel shares, switches, horizon, k_max."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the environments)
from agents import make_scheduler
from agents.calibrated_lookahead import CalibratedLookaheadSettings
from agents.sampling import sample_camera_rays
from agents.visibility_gain import ray_gains
from agents.visibility_voxels import ray_visibility_voxels

ENV = "ManySensor/LadderScan-v0"
TINY = {"image_scale": 0.1, "resolution": 0.2, "episode_length": 6}
SWITCHES = [{}, {"visibility": False}, {"footprint": False}, {"return_model": False}]


def episode(agents: dict, k_max: int = 1) -> dict[str, list[np.ndarray]]:
    """Step one env with the first agent's choices; every agent predicts on the same states
    and seeds (the others' choices are recorded, not executed)."""
    env = gym.make(ENV, k_max=k_max, **TINY)
    try:
        env.reset(seed=2)
        model = env.unwrapped.model
        for agent in agents.values():
            agent.reset(model, seed=5)
        records: dict[str, list] = {name: [] for name in agents}
        done = False
        while not done:
            masks = {name: agent.act({}, model) for name, agent in agents.items()}
            for name, agent in agents.items():
                records[name].append((masks[name], agent.last_information.copy()))
            *_, terminated, truncated, _ = env.step(next(iter(masks.values())))
            done = terminated or truncated
        return records
    finally:
        env.close()


@pytest.fixture(scope="module")
def mapped():
    """A LadderScan map after three acquisitions, and sampled rays of six cameras."""
    env = gym.make(ENV, **TINY)
    env.reset(seed=0)
    model = env.unwrapped.model
    for camera in (0, 5, 9):
        action = np.zeros(env.action_space.shape, np.int8)
        action[camera] = 1
        env.step(action)
    rays = sample_camera_rays(model, np.arange(6), 0.2, True, np.random.default_rng(0))
    yield model, rays
    env.close()


@pytest.mark.parametrize("visibility", [True, False])
@pytest.mark.parametrize("footprint", [True, False])
def test_voxel_shares_sum_to_the_rays_loss(mapped, visibility: bool, footprint: bool) -> None:
    model, rays = mapped
    omega = 1e-4 if footprint else None
    args = (model.grid, rays.origins, rays.ends, rays.occluded_from, visibility, 0.05, omega)
    expected, _ = ray_gains(*args)
    entries = ray_visibility_voxels(*args)
    sums = np.bincount(entries.ray_of_entry(), weights=entries.gains, minlength=len(expected))
    assert np.abs(expected).max() > 0
    np.testing.assert_allclose(sums, expected, rtol=1e-9, atol=1e-12)
    assert entries.offsets[-1] == len(entries.ids) == entries.visited.sum()
    assert np.all((entries.ids >= 0) & (entries.ids < model.grid.log_odds.size))


@pytest.mark.parametrize("switch", SWITCHES, ids=str)
def test_horizon_one_predicts_and_chooses_as_calibrated(switch: dict) -> None:
    records = episode(
        {
            "calibrated": make_scheduler("calibrated", **switch),
            "lookahead": make_scheduler("calibrated_lookahead", horizon=1, **switch),
        }
    )
    for (mask, information), (mask_h1, information_h1) in zip(*records.values(), strict=True):
        np.testing.assert_array_equal(mask, mask_h1)
        np.testing.assert_allclose(information_h1, information, rtol=1e-9, equal_nan=True)


def test_each_switch_changes_the_scores() -> None:
    agents = {str(s): make_scheduler("calibrated_lookahead", horizon=2, **s) for s in SWITCHES}
    records = episode(agents)
    default = np.array([info for _, info in records[str({})]])
    for switch in SWITCHES[1:]:
        other = np.array([info for _, info in records[str(switch)]])
        # Step 1 has the same (empty) map for all; afterwards the switch must show.
        assert not np.allclose(np.nan_to_num(other[1:]), np.nan_to_num(default[1:])), switch


def test_plans_the_horizon_and_acts_within_k_max() -> None:
    agent = make_scheduler("calibrated_lookahead", horizon=3)
    records = episode({"lookahead": agent}, k_max=2)
    assert all(1 <= mask.sum() <= 2 for mask, _ in records["lookahead"])
    assert len(agent.last_plan) == 3 and all(1 <= len(p) <= 2 for p in agent.last_plan)
    chosen = tuple(np.flatnonzero(records["lookahead"][-1][0]))
    assert tuple(sorted(agent.last_plan[0])) == chosen


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"horizon": 0}, "horizon"),
        ({"discount": 0.0}, "discount"),
        ({"beam_width": 1.5}, "beam_width"),
        ({"tie_break": "index"}, "tie_break"),
        ({"future_self_occlusion": "yes"}, "future_self_occlusion"),
    ],
)
def test_bad_settings_are_rejected(overrides: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        CalibratedLookaheadSettings(**overrides)
    with pytest.raises(ValueError, match="horizonn"):
        make_scheduler("calibrated_lookahead", horizonn=2)
