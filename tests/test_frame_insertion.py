"""Depth-frame insertion (voxel by voxel) against the ray walk of insert_point_cloud."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from envs.camera import DepthCamera, DepthCameraIntrinsics, DepthFrame, look_at
from envs.occupancy import OccupancyMap
from envs.raycast import RayScene
from envs.scenes.geometry import Primitive, scene_mesh
from envs.sensor_model import SensorModel

# A closed 4 m × 4 m × 3 m room with a few solids in it, so that most pixels return a point.
ROOM = (
    Primitive("box", (0.2, 4.4, 3.4), (2.1, 0.0, 0.0), (0.0, 0.0, 0.0), "wall"),
    Primitive("box", (0.2, 4.4, 3.4), (-2.1, 0.0, 0.0), (0.0, 0.0, 0.0), "wall"),
    Primitive("box", (4.4, 0.2, 3.4), (0.0, 2.1, 0.0), (0.0, 0.0, 0.0), "wall"),
    Primitive("box", (4.4, 0.2, 3.4), (0.0, -2.1, 0.0), (0.0, 0.0, 0.0), "wall"),
    Primitive("box", (4.4, 4.4, 0.2), (0.0, 0.0, 1.6), (0.0, 0.0, 0.0), "ceiling"),
    Primitive("box", (4.4, 4.4, 0.2), (0.0, 0.0, -1.6), (0.0, 0.0, 0.0), "floor"),
    Primitive("box", (0.5, 0.4, 0.9), (1.0, 0.6, -0.8), (0.1, 0.0, 0.4), "crate"),
    Primitive("cylinder", (0.15, 2.5), (-0.7, -0.9, 0.0), (0.3, 0.2, 0.0), "pillar"),
    Primitive("box", (0.3, 0.3, 0.3), (0.0, 0.0, 0.0), (0.5, 0.5, 0.5), "cube"),
)
SCENE = RayScene(scene_mesh(ROOM)[0])


def _frame(
    position: tuple[float, float, float],
    rotation: np.ndarray,
    intrinsics: DepthCameraIntrinsics,
    seed: int,
) -> DepthFrame:
    return DepthCamera(intrinsics).render(
        position, rotation, SCENE, rng=np.random.default_rng(seed)
    )


def _maps(
    frames: list[DepthFrame], model: SensorModel, center: np.ndarray, size: float
) -> tuple[OccupancyMap, OccupancyMap]:
    """The same frames inserted by depth frame and by ray walk."""
    by_frame = OccupancyMap(center=center, size=size, sensor_model=model)
    by_walk = OccupancyMap(center=center, size=size, sensor_model=model)
    for frame in frames:
        a = by_frame.insert_depth_frame(frame)
        b = by_walk.insert_point_cloud(frame.origin, frame.points_world)
        assert (a.n_points, a.n_free_updates, a.n_hit_updates, a.surface_change) == (
            b.n_points,
            b.n_free_updates,
            b.n_hit_updates,
            b.surface_change,
        )
        assert a.entropy_change == pytest.approx(b.entropy_change, rel=1e-9, abs=1e-6)
    return by_frame, by_walk


def _assert_same_map(a: OccupancyMap, b: OccupancyMap) -> None:
    differ = np.argwhere(a.log_odds != b.log_odds)
    assert len(differ) == 0, f"{len(differ)} voxels differ, e.g. {differ[:5].tolist()}"
    np.testing.assert_array_equal(a.touched_blocks, b.touched_blocks)
    assert a.surface_count == b.surface_count
    assert a.entropy == pytest.approx(b.entropy, rel=1e-12)
    entropy, surface = a.recompute_metrics()
    assert a.entropy == pytest.approx(entropy, rel=1e-9)
    assert a.surface_count == surface


@pytest.mark.parametrize("endpoint_model", ["gaussian", "fixed"])
def test_full_pico_flexx_frame_equals_the_ray_walk(endpoint_model: str) -> None:
    position = np.array([-1.2, 0.3, 0.2])
    frame = _frame(
        tuple(position), look_at(position, (1.5, -0.4, -0.5)), DepthCameraIntrinsics(), 0
    )
    assert len(frame.points_world) > 30_000
    a, b = _maps([frame], SensorModel(endpoint_model=endpoint_model), position, 15.0)
    _assert_same_map(a, b)


# A 4 × 3-pixel camera on a voxel corner of a 1 m, 0.05 m grid: the pinned edge cases below.
_TINY_CAMERA_AT_ORIGIN = {
    "position": (0.0, 0.0, 0.0),
    "width": 4,
    "height": 3,
    "fov": (1.0, 1.0),
    "max_range": 1.0,
    "resolution": 0.05,
    "size": 1.0,
    "seed": 0,
}


@settings(max_examples=40, deadline=None)
@given(
    position=st.tuples(*[st.floats(-1.2, 1.2)] * 2, st.floats(-0.9, 0.9)),
    quaternion=st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(
        lambda q: 0.1 < math.sqrt(sum(c * c for c in q)) <= 1.0
    ),
    width=st.integers(4, 40),
    height=st.integers(3, 30),
    fov=st.tuples(st.floats(0.3, 2.6), st.floats(0.3, 2.2)),
    max_range=st.floats(0.5, 6.0),
    resolution=st.sampled_from([0.05, 0.1, 0.17]),
    size=st.floats(0.8, 6.0),
    offset=st.tuples(*[st.floats(-0.6, 0.6)] * 3),
    seed=st.integers(0, 2**16),
)
@example(  # the optical centre on voxel corners, the middle pixel row along a grid plane
    position=(0.0, 0.0, 0.0),
    quaternion=(0.0, 0.0, 0.0, 1.0),
    width=20,
    height=15,
    fov=(1.2, 0.9),
    max_range=4.0,
    resolution=0.1,
    size=4.0,
    offset=(0.0, 0.0, 0.0),
    seed=0,
)
@example(  # a nearly flat slope in the frustum's column ranges (overflowed int64 once)
    **_TINY_CAMERA_AT_ORIGIN,
    quaternion=(0.0, 0.5, 0.5, 1.4697724626066199e-69),
    offset=(0.0, 0.0, 0.0),
)
@example(  # on a voxel corner in the grid's bottom face, looking out of the grid
    **_TINY_CAMERA_AT_ORIGIN, quaternion=(0.0, 1.0, 0.0, 0.0), offset=(0.0, 0.0, 0.5)
)
def test_random_frames_equal_the_ray_walk(
    position: tuple[float, float, float],
    quaternion: tuple[float, float, float, float],
    width: int,
    height: int,
    fov: tuple[float, float],
    max_range: float,
    resolution: float,
    size: float,
    offset: tuple[float, float, float],
    seed: int,
) -> None:
    """Any camera pose and pinhole camera, maps whose edges the rays cross, two frames in a
    row (the second meets updated voxels), both insertions give the same map bit for bit."""
    rotation = Rotation.from_quat(quaternion).as_matrix()
    intrinsics = DepthCameraIntrinsics(
        width=width,
        height=height,
        fov_horizontal=fov[0],
        fov_vertical=fov[1],
        min_range=0.05,
        max_range=max_range,
        axial_noise=0.02,
    )
    turned = rotation @ Rotation.from_rotvec((0.0, 0.4, 0.2)).as_matrix()
    frames = [
        _frame(position, rotation, intrinsics, seed),
        _frame(position, turned, intrinsics, seed + 1),
    ]
    center = np.asarray(position) + np.asarray(offset)
    a, b = _maps(frames, SensorModel(resolution=resolution), center, size)
    _assert_same_map(a, b)


def test_optical_centre_outside_the_grid_gives_the_ray_walk() -> None:
    position = np.array([-1.5, 0.0, 0.0])
    frame = _frame(tuple(position), look_at(position, (1.0, 0.0, 0.0)), DepthCameraIntrinsics(), 3)
    a, b = _maps([frame], SensorModel(), np.array([0.5, 0.0, 0.0]), 2.0)
    assert a.known_mask().any()
    _assert_same_map(a, b)


def test_frame_without_returns_changes_nothing() -> None:
    frame = _frame((0.0, 0.0, 0.0), look_at((0, 0, 0), (1, 0, 0)), DepthCameraIntrinsics(), 0)
    empty = dataclasses.replace(
        frame,
        depth=np.full_like(frame.depth, np.nan),
        points_camera=np.empty((0, 3)),
        points_world=np.empty((0, 3)),
    )
    grid = OccupancyMap(size=4.0)
    result = grid.insert_depth_frame(empty)
    assert (result.n_points, result.n_free_updates, result.n_hit_updates) == (0, 0, 0)
    assert not grid.known_mask().any()


def _rejected(grid: OccupancyMap, frame: DepthFrame, message: str) -> None:
    before = grid.log_odds.copy()
    with pytest.raises(ValueError, match=message):
        grid.insert_depth_frame(frame)
    np.testing.assert_array_equal(grid.log_odds, before)


def test_bad_frames_are_rejected_and_leave_the_map_as_it_was() -> None:
    position = np.array([0.0, -0.5, 0.2])
    frame = _frame(tuple(position), look_at(position, (1.0, 1.0, 0.0)), DepthCameraIntrinsics(), 1)
    grid = OccupancyMap(center=position, size=6.0)
    grid.insert_depth_frame(frame)

    moved = frame.points_world.copy()
    moved[1234] += (0.0, 0.0, 0.05)  # off its pixel's ray
    _rejected(grid, dataclasses.replace(frame, points_world=moved), "row 1234 does not lie")
    nan = frame.points_world.copy()
    nan[77, 1] = np.nan
    _rejected(grid, dataclasses.replace(frame, points_world=nan), "row 77 is not finite")
    _rejected(grid, dataclasses.replace(frame, points_world=frame.points_world[:-1]), "shape")
    _rejected(grid, dataclasses.replace(frame, depth=frame.depth[:-1]), "frame.depth")
    _rejected(grid, dataclasses.replace(frame, rotation=np.eye(4)), "frame.rotation")
    # A scaled rotation with points scaled to match still puts each point on its pixel's ray
    # as the frame pass computes it; before it was refused, it left hit marks behind.
    scaled = 2.0 * frame.rotation
    on_scaled_rays = frame.points_camera / 4.0 @ scaled.T + frame.origin
    _rejected(
        grid,
        dataclasses.replace(frame, rotation=scaled, points_world=on_scaled_rays),
        "frame.rotation is not a proper rotation",
    )

    # The rejected frames left no marks behind: the next insertion is exact. It is another
    # noisy frame from the same pose, so some of its voxels are free where the rejected ones'
    # hits were (a stale hit mark would be applied there).
    other = _frame(tuple(position), look_at(position, (1.0, 1.0, 0.0)), DepthCameraIntrinsics(), 5)
    again = OccupancyMap(center=position, size=6.0)
    again.insert_point_cloud(frame.origin, frame.points_world)
    grid.insert_depth_frame(other)
    again.insert_point_cloud(other.origin, other.points_world)
    _assert_same_map(grid, again)
