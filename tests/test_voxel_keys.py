"""Voxel keys do not depend on the map centre; depth frames free no voxel a ray only touches at
its endpoint; OctoMap's default occupancy threshold 0.5 works."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from envs.camera import DepthCamera, DepthCameraIntrinsics, look_at
from envs.occupancy import OccupancyMap
from envs.raycast import RayScene
from envs.scenes.geometry import scene_mesh
from envs.sensor_model import SensorModel
from tests.test_frame_insertion import ROOM

RES = 0.05


def _world_keys(grid: OccupancyMap, indices: np.ndarray) -> np.ndarray:
    """Grid indices (N, 3) as world voxel keys: index + the origin's whole number of voxels."""
    return indices + np.round(grid.grid_origin / grid.resolution).astype(np.int64)


def test_a_point_on_a_voxel_face_has_one_key_whatever_the_centre() -> None:
    """The audit's case: x = 2.5 m at δ = 0.05 used to land in key 50 or 49 by the centre."""
    keys = set()
    for centre_x in np.linspace(-3.0, 3.0, 121):
        grid = OccupancyMap(center=(centre_x, 0.0, 0.0), size=12.0)
        index = grid.world_to_index([[2.5, 0.0, 0.0]])
        assert np.all(index >= 0)
        keys.add(int(_world_keys(grid, index)[0, 0]))
    assert keys == {50}


lattice = st.integers(-78, 78).map(lambda k: k * RES)  # voxel faces, as floats round them
generic = st.floats(-3.9, 3.9, allow_nan=False)  # inside every map below


@settings(max_examples=200, deadline=None)
@given(
    x=st.one_of(lattice, generic),
    centres=st.lists(st.floats(-2.0, 2.0, allow_nan=False), min_size=2, max_size=4),
)
@example(x=2.5, centres=[0.0, 0.013])
def test_keys_agree_between_maps_and_with_floor_p_over_delta(x: float, centres) -> None:
    point = np.array([[x, 0.1, -0.2]])
    expected = np.floor(point / RES).astype(np.int64)
    for centre in centres:
        grid = OccupancyMap(center=(centre, 0.0, 0.0), size=12.0)
        np.testing.assert_array_equal(_world_keys(grid, grid.world_to_index(point)), expected)


def _hit_keys(grid: OccupancyMap) -> set[tuple[int, ...]]:
    return {tuple(k) for k in _world_keys(grid, np.argwhere(grid.log_odds > 0))}


@pytest.mark.parametrize("x", [2.5, -1.35, 0.05 * 17, 0.05 * -23])
def test_the_ray_walk_hits_the_same_key_from_any_centre(x: float) -> None:
    expected = {tuple(np.floor(np.array([x, 0.3, 0.1]) / RES).astype(np.int64))}
    for centre in (0.0, 0.013, -0.4, 0.77):
        grid = OccupancyMap(center=(centre, 0.0, 0.0), size=8.0)
        grid.insert_point_cloud((0.0, 0.3, 0.1), [[x, 0.3, 0.1]])
        assert _hit_keys(grid) == expected, centre


# The test room's walls, ceiling and floor: their inner faces lie on voxel faces (±2.0 m, ±1.5 m
# at δ = 0.05).
WALLS = ROOM[:6]
POSITION = np.array([0.13, 0.07, 0.02])
NOISELESS = DepthCameraIntrinsics(axial_noise=0.0)


@pytest.fixture(scope="module")
def room() -> RayScene:
    return RayScene(scene_mesh(WALLS)[0])


@pytest.mark.parametrize(
    "target", [(-2.0, 0.3, 0.1), (2.0, -0.3, 0.1), (0.1, -2.0, 0.0), (0.3, 0.2, -1.5)]
)
def test_depth_frame_at_grid_aligned_walls_equals_the_ray_walk(room, target) -> None:
    """Noiseless points on the walls' faces: the depth-frame pass used to free 880 voxels
    behind the x = −2 m wall (rays only touch them at their endpoints) that the ray walk, the
    reference, leaves alone."""
    frame = DepthCamera(NOISELESS).render(
        tuple(POSITION), look_at(POSITION, target), room, rng=np.random.default_rng(0)
    )
    by_frame = OccupancyMap(center=POSITION, size=6.0)
    by_walk = OccupancyMap(center=POSITION, size=6.0)
    a = by_frame.insert_depth_frame(frame)
    b = by_walk.insert_point_cloud(frame.origin, frame.points_world)
    differ = np.argwhere(by_frame.log_odds != by_walk.log_odds)
    assert len(differ) == 0, f"{len(differ)} voxels differ, e.g. {differ[:3].tolist()}"
    assert (a.n_free_updates, a.n_hit_updates) == (b.n_free_updates, b.n_hit_updates)


def test_depth_frames_give_the_same_world_map_from_two_centres(room) -> None:
    """The map in world keys does not depend on where the grid was centred."""
    frame = DepthCamera(NOISELESS).render(
        tuple(POSITION), look_at(POSITION, (-2.0, 0.3, 0.1)), room, rng=np.random.default_rng(0)
    )
    maps = []
    for centre in (POSITION, POSITION + (0.013, -0.021, 0.0)):
        grid = OccupancyMap(center=centre, size=6.0)
        grid.insert_depth_frame(frame)
        known = np.argwhere(grid.log_odds != 0)
        maps.append(
            {
                tuple(k): grid.log_odds[tuple(i)]
                for k, i in zip(_world_keys(grid, known), known, strict=True)
            }
        )
    assert maps[0] == maps[1]


def test_octomap_default_threshold_half_counts_updated_voxels_above_the_prior() -> None:
    model = SensorModel(occupied_threshold=0.5, endpoint_model="fixed")
    grid = OccupancyMap(center=(0.0, 0.0, 0.0), size=3.0, sensor_model=model)
    assert grid.surface_count == 0  # the prior P = 0.5 is unknown, not surface
    rng = np.random.default_rng(4)
    for _ in range(3):
        grid.insert_point_cloud((0.0, 0.0, 0.0), rng.uniform(-1.4, 1.4, (300, 3)))
    brute = int(np.count_nonzero(grid.log_odds > 0))
    assert 0 < brute == grid.surface_count == grid.recompute_metrics()[1]
    assert grid.occupied_mask().sum() == brute
    with pytest.raises(ValueError, match=r"occupied_threshold must be in \[0.5"):
        SensorModel(occupied_threshold=0.49)
