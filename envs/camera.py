"""Time-of-flight depth camera model (defaults: CamBoard pico flexx) rendered by ray casting.

Camera frame: OpenCV optical frame, z along the optical axis (forward), x right, y down in the
image; a camera pose is its optical centre (3,) and the rotation (3, 3) camera -> world.

Pinhole model: ``fx = (W / 2) / tan(fov_h / 2)``, ``fy = (H / 2) / tan(fov_v / 2)``, principal
point at the image centre, pixel (row j, column i) looks through (i + 0.5, j + 0.5). Depth is
axial (the camera-frame z of the surface point, metres). A pixel returns a point only if its first
surface lies within [min_range, max_range] in axial depth, decided on the noiseless depth;
otherwise its depth is NaN and it gives no point. Axial noise: ``z' = z + N(0, (lambda_a z^2)^2)``
with lambda_a = ``axial_noise``; the point moves along the pixel ray to axial depth z'. Lateral
noise is neglected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from envs.geometry import as_finite_array, check_rotation
from envs.raycast import RayScene
from envs.robot import Robot

__all__ = ["DepthCamera", "DepthCameraIntrinsics", "DepthFrame", "camera_pose_on_link", "look_at"]


@dataclass(frozen=True)
class DepthCameraIntrinsics:
    """Sensor parameters; defaults are the CamBoard pico flexx.

    Attributes
    ----------
    width, height:
        Image size in pixels (columns, rows).
    fov_horizontal, fov_vertical:
        Full fields of view (rad), each in (0, pi).
    min_range, max_range:
        Valid axial depth interval (m), 0 <= min_range < max_range < inf.
    body_size:
        Sensor housing extents (m) along the camera x, y, z axes (used for placement spacing).
    axial_noise:
        lambda_a (1/m): axial noise standard deviation is lambda_a * z^2, z in m; >= 0.
    """

    width: int = 224
    height: int = 171
    fov_horizontal: float = math.radians(62.0)
    fov_vertical: float = math.radians(45.0)
    min_range: float = 0.1
    max_range: float = 4.0
    body_size: tuple[float, float, float] = (0.068, 0.017, 0.00725)
    axial_noise: float = 0.005

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            # bool is an int subclass: a design file's ``true`` would give a 1-pixel image.
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name in ("fov_horizontal", "fov_vertical"):
            value = getattr(self, name)
            if not 0 < value < math.pi:
                raise ValueError(f"{name} must be in (0, pi) radians, got {value!r}")
        if not (0 <= self.min_range < self.max_range < math.inf):
            raise ValueError(
                f"need 0 <= min_range < max_range < inf, got {self.min_range}, {self.max_range}"
            )
        if len(self.body_size) != 3 or not all(0 < s < math.inf for s in self.body_size):
            raise ValueError(f"body_size must be three positive lengths, got {self.body_size!r}")
        if not 0 <= self.axial_noise < math.inf:
            raise ValueError(f"axial_noise must be finite and >= 0, got {self.axial_noise!r}")

    @property
    def fx(self) -> float:
        """Horizontal focal length in pixels."""
        return (self.width / 2) / math.tan(self.fov_horizontal / 2)

    @property
    def fy(self) -> float:
        """Vertical focal length in pixels."""
        return (self.height / 2) / math.tan(self.fov_vertical / 2)


@dataclass(frozen=True)
class DepthFrame:
    """One rendered depth image.

    Attributes
    ----------
    depth:
        (H, W) axial depth (m), NaN for pixels without a return.
    points_camera:
        (N, 3) points of the valid pixels in the camera frame (m), in row-major pixel order.
    points_world:
        (N, 3) the same points in the world frame.
    origin:
        (3,) optical centre in the world frame.
    rotation:
        (3, 3) camera -> world rotation.
    intrinsics:
        The camera's :class:`DepthCameraIntrinsics` (its pixel grid, for
        :meth:`envs.occupancy.OccupancyMap.insert_depth_frame`).
    """

    depth: NDArray[np.float64]
    points_camera: NDArray[np.float64]
    points_world: NDArray[np.float64]
    origin: NDArray[np.float64]
    rotation: NDArray[np.float64]
    intrinsics: DepthCameraIntrinsics


class DepthCamera:
    """Renders :class:`DepthFrame` s of a :class:`~envs.raycast.RayScene` (robot and scene)."""

    def __init__(self, intrinsics: DepthCameraIntrinsics | None = None) -> None:
        self.intrinsics = intrinsics if intrinsics is not None else DepthCameraIntrinsics()
        k = self.intrinsics
        columns = (np.arange(k.width) + 0.5 - k.width / 2) / k.fx
        rows = (np.arange(k.height) + 0.5 - k.height / 2) / k.fy
        x, y = np.meshgrid(columns, rows)
        directions = np.stack([x, y, np.ones_like(x)], axis=-1)
        directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
        directions.flags.writeable = False
        self._directions = directions

    def pixel_directions(self) -> NDArray[np.float64]:
        """(H, W, 3) unit ray direction of each pixel in the camera frame (read-only, cached)."""
        return self._directions

    def render(
        self,
        position: ArrayLike,
        rotation: ArrayLike,
        scene: RayScene,
        rng: np.random.Generator | None = None,
        noise: bool = True,
    ) -> DepthFrame:
        """Render a depth frame from optical centre ``position`` (3,) with ``rotation`` (3, 3).

        The robot in ``scene`` occludes like any other surface, so call
        ``scene.update_robot()`` after moving it. With ``noise=True`` an ``rng`` is required (every
        random draw comes from the caller's generator); it draws one standard normal per pixel.
        """
        if noise and rng is None:
            raise ValueError("noise=True needs an rng (np.random.Generator); or pass noise=False")
        origin = as_finite_array(position, (3,), "position")
        r = check_rotation(rotation)
        k = self.intrinsics
        local = self._directions.reshape(-1, 3)
        axial = local[:, 2]  # cos of each pixel ray's angle to the optical axis
        hits = scene.first_hit(
            np.broadcast_to(origin, local.shape), local @ r.T, max_distance=k.max_range / axial
        )
        z = hits.distance * axial
        valid = np.isfinite(z) & (z >= k.min_range) & (z <= k.max_range)
        measured = z[valid]
        if noise:
            # One draw per pixel, valid or not, so a pixel's noise does not depend on the others.
            standard = rng.standard_normal(len(z))[valid]
            measured = measured + standard * (k.axial_noise * measured * measured)
        depth = np.full(len(z), np.nan)
        depth[valid] = measured
        points_camera = local[valid] * (measured / axial[valid])[:, None]
        return DepthFrame(
            depth=depth.reshape(k.height, k.width),
            points_camera=points_camera,
            points_world=points_camera @ r.T + origin,
            origin=origin,
            rotation=r,
            intrinsics=k,
        )


def camera_pose_on_link(
    robot: Robot, link: str, position: ArrayLike, rotation: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World pose of a camera mounted on ``link`` at the robot's current configuration.

    ``position`` (3,) and ``rotation`` (3, 3, camera -> link) give the mount in the link frame;
    returns the optical centre (3,) and camera -> world rotation (3, 3).
    """
    offset = as_finite_array(position, (3,), "position")
    mount = check_rotation(rotation)
    link_position, link_rotation = robot.link_pose(link)
    return link_position + link_rotation @ offset, link_rotation @ mount


def look_at(
    position: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)
) -> NDArray[np.float64]:
    """Camera -> world rotation (3, 3) of an optical frame at ``position`` looking at ``target``.

    Image "up" (-y) is as close to ``up`` as possible; ``up`` must not be parallel to the view.
    """
    forward = as_finite_array(target, (3,), "target") - as_finite_array(position, (3,), "position")
    norm = np.linalg.norm(forward)
    if norm < 1e-12:
        raise ValueError("target coincides with position")
    z = forward / norm
    x = np.cross(z, as_finite_array(up, (3,), "up"))
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("up is parallel to the viewing direction")
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])
