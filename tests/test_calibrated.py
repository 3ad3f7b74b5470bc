"""The calibrated scheduler's switches, its kernels and its return model.

Each switch has a test that fails when it is broken: a sky-facing camera's prediction after one
empty frame (return model), the visibility behind an occupied voxel and through known-free
space (visibility), the prediction's unit against a real insertion (footprint), the order of
unused cameras (tie break), the exploration bonuses. A light stand-in for the environment's
model (the documented attributes only) keeps them fast.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from agents import make_scheduler
from agents.calibrated import CalibratedScheduler
from agents.info_gain import rays_information
from agents.return_model import ReturnModel, ReturnModelSettings
from agents.visibility_gain import ray_gains
from envs.camera import DepthCamera, DepthCameraIntrinsics
from envs.occupancy import OccupancyMap
from envs.sensor_model import SensorModel

INTRINSICS = DepthCameraIntrinsics(width=32, height=24, max_range=4.0)
WALL_X = 2.0  # m; camera 0 faces a wall x = WALL_X, camera 1 the open sky
FORWARD = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # optical z → +x
UP = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # optical z → +z


@dataclass
class _Hits:
    distance: np.ndarray


class FakeModel:
    """The parts of :class:`envs.scheduling.model.SchedulingModel` a scheduler may use."""

    def __init__(self, rotations: list[np.ndarray], k_max: int = 1) -> None:
        self.grid = OccupancyMap((0.0, 0.0, 0.0), 10.0, SensorModel(resolution=0.1))
        self.intrinsics = INTRINSICS
        self._camera = DepthCamera(INTRINSICS)
        self._rotations = np.array(rotations)
        self.n_cameras = len(rotations)
        self.k_max = k_max

    def camera_poses(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((self.n_cameras, 3)), self._rotations.copy()

    def pixel_directions(self) -> np.ndarray:
        return self._camera.pixel_directions()

    def robot_first_hit(self, origins, directions, max_distance=np.inf) -> _Hits:  # noqa: ANN001
        return _Hits(np.full(len(origins), np.inf))

    def acquire_and_insert(self, k: int) -> float:
        """Insert camera k's frame of the wall world (x = WALL_X within range); entropy loss."""
        local = self.pixel_directions().reshape(-1, 3)
        directions = local @ self._rotations[k].T
        with np.errstate(divide="ignore"):
            t = np.where(directions[:, 0] > 1e-9, WALL_X / directions[:, 0], np.inf)
        valid = t * local[:, 2] <= INTRINSICS.max_range
        before = self.grid.entropy
        self.grid.insert_point_cloud(np.zeros(3), directions[valid] * t[valid, None])
        return before - self.grid.entropy


def _run(agent: CalibratedScheduler, model: FakeModel, steps: int) -> list[int]:
    chosen = []
    for _ in range(steps):
        k = int(np.flatnonzero(agent.act({}, model))[0])
        model.acquire_and_insert(k)
        chosen.append(k)
    return chosen


def _agent(model: FakeModel, **settings) -> CalibratedScheduler:
    agent = make_scheduler("calibrated", **{"pixel_fraction": 0.5, **settings})
    agent.reset(model, seed=0)
    return agent


def test_sky_camera_predicts_about_zero_after_one_empty_frame() -> None:
    for return_model in (True, False):
        model = FakeModel([FORWARD, UP])
        agent = _agent(model, return_model=return_model)
        assert _run(agent, model, 1) == [1]  # the unknown sky looks best before any frame
        sky_before = agent.last_information[1]
        _run(agent, model, 1)  # the wall
        agent.act({}, model)  # has learnt from both frames
        wall, sky = agent.last_information
        if return_model:
            assert sky < 0.05 * wall
            assert sky < 0.1 * sky_before  # the prior (rate 0.5) halved it already
        else:  # the switch matters: the sky's unknown voxels keep their prediction
            assert sky > 0.9 * sky_before
            assert sky > 0.3 * wall


def test_ties_among_unused_cameras_go_by_information() -> None:
    model = FakeModel([FORWARD, UP])
    for _ in range(5):  # the wall camera's view is known: it predicts little
        model.acquire_and_insert(0)
    by_information = _agent(model)
    assert int(np.flatnonzero(by_information.act({}, model))[0]) == 1
    assert np.isinf(by_information.last_bonus).all()
    by_index = _agent(model, tie_break="index")
    assert int(np.flatnonzero(by_index.act({}, model))[0]) == 0


def _map_with_wall() -> tuple[OccupancyMap, float]:
    """Voxels along +x from the origin known free up to an occupied voxel at 2.05 m."""
    grid = OccupancyMap((0.0, 0.0, 0.0), 10.0, SensorModel(resolution=0.1))
    for _ in range(6):
        grid.insert_point_cloud(np.zeros(3), [[2.05, 0.05, 0.05]])
    return grid, 2.05


def test_voxels_behind_an_occupied_voxel_are_not_visible() -> None:
    grid, wall = _map_with_wall()
    start = np.array([[0.0, 0.05, 0.05]])
    # Known free to the range end: no return, no gain.
    gain, returns = ray_gains(grid, start, [[1.9, 0.05, 0.05]])
    assert returns[0] == pytest.approx(0.0, abs=1e-9)
    assert gain[0] == pytest.approx(0.0, abs=1e-9)
    # Through the occupied voxel: p_vis behind it is 1 − P(occupied) ≈ 0.03.
    _, returns = ray_gains(grid, start, [[2.11, 0.05, 0.05]])
    assert 1.0 - returns[0] < 0.05
    to_wall, _ = ray_gains(grid, start, [[2.11, 0.05, 0.05]])
    beyond, _ = ray_gains(grid, start, [[4.0, 0.05, 0.05]])
    fresh, _ = ray_gains(grid, [[2.15, 0.05, 0.05]], [[4.0, 0.05, 0.05]])  # unknown voxels
    assert 0 < beyond[0] - to_wall[0] < 0.05 * fresh[0]


def test_without_visibility_the_gain_is_eq13_summed_to_the_first_occupied_voxel() -> None:
    grid, _ = _map_with_wall()
    rng = np.random.default_rng(0)
    starts = rng.uniform(-1, 1, (40, 3))
    ends = starts + rng.normal(size=(40, 3)) * 2
    gains, returns = ray_gains(grid, starts, ends, visibility=False)
    sums, _ = rays_information(grid, starts, ends, "expected_entropy_loss")
    np.testing.assert_allclose(gains, sums, rtol=1e-9)
    assert np.all(returns == 1.0)


def test_prediction_is_the_frames_entropy_loss_in_bits() -> None:
    """The footprint share makes a camera's prediction the loss its frame realises, once the
    map holds the wall and the return model has seen one frame."""
    for footprint, low, high in ((True, 0.8, 1.25), (False, 5.0, np.inf)):
        model = FakeModel([FORWARD])
        agent = _agent(model, footprint=footprint, pixel_fraction=1.0)
        _run(agent, model, 1)
        agent.act({}, model)
        predicted = agent.last_information[0]
        realised = model.acquire_and_insert(0)
        assert low < predicted / realised < high


@pytest.mark.parametrize("memory, tolerance", [(1.0, 0.03), (0.8, 0.12)])
def test_return_model_converges_to_a_known_rate(memory: float, tolerance: float) -> None:
    rate = np.array([0.1, 0.3, 0.6, 0.9])  # true return rate of the four blocks (2 × 2)
    model = ReturnModel(1, (20, 20), ReturnModelSettings(blocks=(2, 2), memory=memory))
    rng = np.random.default_rng(1)
    pixels = np.arange(400)
    blocks = model.block_of_pixels(pixels)
    for _ in range(300):
        probes = rng.choice(pixels, 40, replace=False)
        returned = rng.random(40) < rate[blocks[probes]]
        model.update(0, blocks[probes], returned)
    np.testing.assert_allclose(model.rate(0, np.arange(4)), rate, atol=tolerance)


def test_block_of_pixels_splits_the_image_evenly() -> None:
    model = ReturnModel(1, (4, 6), ReturnModelSettings(blocks=(3, 2)))
    blocks = model.block_of_pixels(np.arange(24)).reshape(4, 6)
    expected = np.array([[0, 0, 1, 1, 2, 2]] * 2 + [[3, 3, 4, 4, 5, 5]] * 2)
    np.testing.assert_array_equal(blocks, expected)


def test_exploration_bonuses() -> None:
    model = FakeModel([FORWARD, UP, FORWARD @ np.diag([1, -1, -1])])
    spread = _agent(model, exploration="spread", exploration_scale=0.5)
    _run(spread, model, 3)  # every camera used once
    spread.act({}, model)
    info = spread.last_information
    expected = 0.5 * (info.max() - info.min()) * np.sqrt(2 * np.log(4) / 1)
    np.testing.assert_allclose(spread.last_bonus, expected)
    model = FakeModel([FORWARD, UP, FORWARD @ np.diag([1, -1, -1])])
    none = _agent(model, exploration="none")
    _run(none, model, 3)
    none.act({}, model)
    np.testing.assert_array_equal(none.last_bonus, 0.0)
    model = FakeModel([FORWARD, UP, FORWARD @ np.diag([1, -1, -1])])
    thompson = _agent(model, exploration="thompson", exploration_scale=0.0)
    _run(thompson, model, 3)
    thompson.act({}, model)  # no spread: the draw is each camera's mean realised/predicted
    assert np.all(np.isfinite(thompson.last_bonus))
    assert not np.allclose(thompson.last_bonus, 0.0)


def test_k_max_and_seeded_determinism() -> None:
    choices = []
    for _ in range(2):
        model = FakeModel([FORWARD, UP, FORWARD @ np.diag([1, -1, -1])], k_max=2)
        agent = _agent(model)
        steps = []
        for _ in range(4):
            mask = agent.act({}, model)
            assert mask.sum() == 2
            steps.append(tuple(np.flatnonzero(mask)))
            for k in np.flatnonzero(mask):
                model.acquire_and_insert(int(k))
        choices.append(steps)
    assert choices[0] == choices[1]


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"visibilty": True}, "unknown setting 'visibilty'"),
        ({"unknown_hazard": 0.0}, "unknown_hazard must be in (0, 1]"),
        ({"tie_break": "random"}, "tie_break must be one of"),
        ({"exploration": "ucb"}, "exploration must be one of"),
        ({"exploration_scale": -1}, "exploration_scale must be"),
        ({"return_blocks": (0, 2)}, "return_blocks must be 2 integers"),
        ({"return_memory": 1.5}, "return_memory must be in (0, 1]"),
        ({"visibility": 1}, "visibility must be true or false"),
        ({"pixel_fraction": 0}, "pixel_fraction must be in (0, 1]"),
        ({"probe_near": -0.1}, "probe_near must be"),
        ({"min_rays": 0}, "min_rays must be an integer >= 1"),
    ],
)
def test_settings_are_validated(settings: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        make_scheduler("calibrated", **settings)


def test_return_blocks_from_a_json_list() -> None:
    agent = make_scheduler("calibrated", return_blocks=[2, 3])
    assert agent.settings.return_blocks == (2, 3)
