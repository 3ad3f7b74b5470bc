"""Tests of the depth camera model."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from envs.camera import DepthCamera, DepthCameraIntrinsics, camera_pose_on_link, look_at
from envs.raycast import RayScene
from envs.robot import POSTURES, Robot

INTRINSICS = DepthCameraIntrinsics()
CAMERA = DepthCamera(INTRINSICS)
FORWARD = look_at((0, 0, 0), (1, 0, 0))  # optical axis along world +x


def _wall(distance: float, rotation: np.ndarray | None = None) -> trimesh.Trimesh:
    """A 40 m square, 0.1 m thick wall whose front face passes through (distance, 0, 0)."""
    wall = trimesh.creation.box(
        (0.1, 40, 40), trimesh.transformations.translation_matrix((0.05, 0, 0))
    )
    if rotation is not None:
        transform = np.eye(4)
        transform[:3, :3] = rotation
        wall.apply_transform(transform)
    wall.apply_translation((distance, 0, 0))
    return wall


def test_intrinsics_and_pixel_directions() -> None:
    k = INTRINSICS
    assert (k.width, k.height, k.min_range, k.max_range, k.axial_noise) == (
        224,
        171,
        0.1,
        4.0,
        0.005,
    )
    directions = CAMERA.pixel_directions()
    assert directions.shape == (171, 224, 3)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=-1), 1.0)
    # The outer pixel edges lie on the field-of-view boundary.
    assert math.atan((0 - k.width / 2) / k.fx) == pytest.approx(-k.fov_horizontal / 2)
    assert math.atan((k.height - k.height / 2) / k.fy) == pytest.approx(k.fov_vertical / 2)
    # OpenCV frame: column 0 looks left (-x), row 0 looks up (-y).
    assert directions[0, 0, 0] < 0 and directions[0, 0, 1] < 0
    np.testing.assert_allclose(directions[:, ::-1, 0], -directions[..., 0])
    np.testing.assert_allclose(directions[::-1, :, 1], -directions[..., 1])
    with pytest.raises(ValueError):
        directions[0, 0, 0] = 1.0


def test_flat_wall_gives_exact_depth() -> None:
    frame = CAMERA.render((0, 0, 0), FORWARD, RayScene(_wall(2.0)), noise=False)
    assert frame.depth.shape == (171, 224)
    np.testing.assert_allclose(frame.depth, 2.0, rtol=0, atol=1e-12)
    assert len(frame.points_world) == 171 * 224
    np.testing.assert_allclose(frame.points_world[:, 0], 2.0, atol=1e-12)
    np.testing.assert_allclose(frame.points_camera[:, 2], 2.0, atol=1e-12)
    # Row-major pixel order: the first point is the top-left pixel (world +y is image left).
    assert frame.points_world[0, 1] > 0 and frame.points_world[0, 2] > 0


def test_range_limits_give_nan_and_no_points() -> None:
    far = CAMERA.render((0, 0, 0), FORWARD, RayScene(_wall(4.2)), noise=False)
    assert np.isnan(far.depth).all() and len(far.points_world) == 0
    near = CAMERA.render((0, 0, 0), FORWARD, RayScene(_wall(0.05)), noise=False)
    assert np.isnan(near.depth).all() and len(near.points_camera) == 0
    # A wall yawed by 40 degrees crosses the 4 m limit inside the image.
    yaw = math.radians(40)
    rotation = np.array(
        [[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]]
    )
    frame = CAMERA.render((0, 0, 0), FORWARD, RayScene(_wall(3.6, rotation)), noise=False)
    normal = rotation @ [-1.0, 0.0, 0.0]
    world = CAMERA.pixel_directions().reshape(-1, 3) @ FORWARD.T
    expected = (normal @ [3.6, 0, 0]) / (world @ normal) * CAMERA.pixel_directions()[..., 2].ravel()
    expected = expected.reshape(frame.depth.shape)
    inside = expected <= 4.0 - 1e-9
    assert 0.2 < inside.mean() < 0.8
    np.testing.assert_allclose(frame.depth[inside], expected[inside], atol=1e-9)
    assert np.isnan(frame.depth[expected > 4.0 + 1e-9]).all()
    assert len(frame.points_world) == np.isfinite(frame.depth).sum()


def test_robot_occludes() -> None:
    with Robot() as robot:
        posture = POSTURES["stand"]
        robot.set_configuration((0, 0, posture.base_height), (0, 0, 0, 1), posture.joint_angles)
        ground = trimesh.creation.box(
            (10, 10, 0.1), trimesh.transformations.translation_matrix((0, 0, -0.05))
        )
        scene = RayScene(ground, robot)
        down = look_at((0, 0, 3.0), (0, 0, 0), up=(1, 0, 0))
        frame = CAMERA.render((0, 0, 3.0), down, scene, noise=False)
        top = 3.0 - (posture.base_height + 0.11)
        # Pixels around the optical axis see the trunk's flat top, the corners see the ground.
        np.testing.assert_allclose(frame.depth[80:91, 107:117], top, atol=1e-9)
        np.testing.assert_allclose(frame.depth[0, 0], 3.0, atol=1e-9)
        # Without the robot the same pixels see the ground.
        bare = CAMERA.render((0, 0, 3.0), down, RayScene(ground), noise=False)
        np.testing.assert_allclose(bare.depth, 3.0, atol=1e-9)


def test_noise_statistics_and_determinism() -> None:
    scene = RayScene(_wall(3.0))
    frame = CAMERA.render((0, 0, 0), FORWARD, scene, rng=np.random.default_rng(7))
    error = frame.depth - 3.0
    sigma = INTRINSICS.axial_noise * 9.0
    assert error.std() == pytest.approx(sigma, rel=0.03)
    assert abs(error.mean()) < 4 * sigma / math.sqrt(error.size)
    # Points move along their pixel rays to the noisy depth.
    np.testing.assert_allclose(frame.points_camera[:, 2], frame.depth.ravel())
    again = CAMERA.render((0, 0, 0), FORWARD, scene, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(frame.depth, again.depth)
    other = CAMERA.render((0, 0, 0), FORWARD, scene, rng=np.random.default_rng(8))
    assert not np.array_equal(frame.depth, other.depth)
    # Validity is decided on the noiseless depth: near the limit no pixel is dropped.
    edge = CAMERA.render((0, 0, 0), FORWARD, RayScene(_wall(3.999)), rng=np.random.default_rng(0))
    assert np.isfinite(edge.depth).all() and np.nanmax(edge.depth) > 4.0


def test_camera_pose_on_link() -> None:
    with Robot() as robot:
        robot.set_configuration((1.0, 2.0, 0.5), (0, 0, math.sin(0.25), math.cos(0.25)))
        mount = look_at((0, 0, 0), (1, 0, 0))
        position, rotation = camera_pose_on_link(robot, "trunk", (0.2, 0.0, 0.11), mount)
        link_position, link_rotation = robot.link_pose("trunk")
        np.testing.assert_allclose(position, link_position + link_rotation @ [0.2, 0, 0.11])
        np.testing.assert_allclose(rotation[:, 2], link_rotation[:, 0])  # looks along trunk x
        with pytest.raises(ValueError, match="valid links"):
            camera_pose_on_link(robot, "head", (0, 0, 0), mount)


def test_bad_inputs_raise() -> None:
    scene = RayScene(_wall(2.0))
    with pytest.raises(ValueError, match="rng"):
        CAMERA.render((0, 0, 0), FORWARD, scene)
    with pytest.raises(ValueError, match="shape"):
        CAMERA.render((0, 0), FORWARD, scene, noise=False)
    with pytest.raises(ValueError, match="rotation"):
        CAMERA.render((0, 0, 0), 2 * FORWARD, scene, noise=False)
    with pytest.raises(ValueError, match="NaN"):
        CAMERA.render((0, np.nan, 0), FORWARD, scene, noise=False)
    for bad in (
        {"width": 0},
        {"height": 1.5},
        {"fov_horizontal": math.pi},
        {"min_range": 5.0},
        {"max_range": math.inf},
        {"axial_noise": -0.1},
        {"body_size": (0.1, 0.0, 0.1)},
        {"width": True},  # bool is an int subclass; used to give a 1-pixel-wide image
    ):
        with pytest.raises(ValueError):
            DepthCameraIntrinsics(**bad)
    with pytest.raises(ValueError, match="parallel"):
        look_at((0, 0, 0), (0, 0, 1))
