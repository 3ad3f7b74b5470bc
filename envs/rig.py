"""A robot carrying the cameras of a design: world poses and depth renders of each camera.

The rig ties a :class:`~envs.design.Design` to a :class:`~envs.robot.Robot`: camera k's
optical centre and orientation follow its link as the robot moves.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCamera, DepthFrame, camera_pose_on_link
from envs.design import Design, design_robot, load_design
from envs.raycast import RayScene
from envs.robot import Robot


def default_design_path() -> Path:
    """The design the scheduling environment uses unless told otherwise."""
    return Path(str(importlib.resources.files("envs.assets") / "default_design.json"))


class CameraRig:
    """The cameras of ``design`` mounted on ``robot``.

    Args:
        design: the design, or a path to a design file (default: :func:`default_design_path`).
        robot: the robot to mount on; by default a new one is loaded from the design's robot
            (:func:`envs.design.design_robot`: its description, digest checked) and closed with
            the rig. A robot given must be the design's (same name and links).
    """

    def __init__(
        self, design: Design | str | os.PathLike[str] | None = None, robot: Robot | None = None
    ) -> None:
        if not isinstance(design, Design):
            design = load_design(design if design is not None else default_design_path())
        self.design = design
        self._owns_robot = robot is None
        self.robot = robot if robot is not None else Robot(design_robot(design))
        given = robot.description.name if robot is not None and robot.description else None
        if given is not None and given != design.robot and not design.robot.endswith(".urdf"):
            raise ValueError(f"design {design.name!r} is for robot {design.robot!r}, not {given!r}")
        design.check_links(self.robot.link_names)
        self.camera = DepthCamera(design.intrinsics)
        self._mount_positions = np.array([s.position for s in design.sensors])
        self._mount_rotations = np.stack([s.rotation for s in design.sensors])

    @property
    def n_cameras(self) -> int:
        return self.design.n_sensors

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.design.sensors)

    def camera_pose(self, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World optical centre (3,) and rotation camera → world (3, 3) of camera ``k``."""
        if not 0 <= k < self.n_cameras:
            raise ValueError(f"camera index must be in [0, {self.n_cameras - 1}], got {k}")
        sensor = self.design.sensors[k]
        return camera_pose_on_link(
            self.robot, sensor.link, self._mount_positions[k], self._mount_rotations[k]
        )

    def camera_poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World optical centres (K, 3) and rotations (K, 3, 3) of all cameras."""
        links = self.robot.link_poses()
        link_positions = np.stack([links[s.link][0] for s in self.design.sensors])
        link_rotations = np.stack([links[s.link][1] for s in self.design.sensors])
        positions = link_positions + np.einsum("kij,kj->ki", link_rotations, self._mount_positions)
        return positions, link_rotations @ self._mount_rotations

    def render(
        self,
        k: int,
        scene: RayScene,
        rng: np.random.Generator | None = None,
        noise: bool = True,
    ) -> DepthFrame:
        """Depth frame of camera ``k`` at the robot's current configuration.

        ``scene`` must contain this rig's robot, updated after the last configuration change.
        """
        position, rotation = self.camera_pose(k)
        return self.camera.render(position, rotation, scene, rng=rng, noise=noise)

    def close(self) -> None:
        if self._owns_robot:
            self.robot.close()
