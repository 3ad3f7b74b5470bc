"""Standing a described robot on flat ground: base pose for a named posture.

The base is oriented so the description's up axis points along world +z and its forward axis
along world +x (the canonical frame becomes the world frame), and lifted so the lowest point of
its collision geometry is on z = 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from envs.geometry import matrix_to_quaternion
from envs.robot import Robot


def level_quaternion(robot: Robot) -> NDArray[np.float64]:
    """(4,) base orientation (x, y, z, w) with the robot's up axis up and forward axis +x."""
    return matrix_to_quaternion(robot.require_description().base_to_canonical())


def standing_pose(
    robot: Robot, posture: str, xy: tuple[float, float] = (0.0, 0.0)
) -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, float]]:
    """Base position (3,), quaternion (4,) and joint angles (rad) of ``posture`` standing on
    z = 0 at ``xy`` (m). The robot is left in that configuration."""
    angles = robot.posture(posture)
    quaternion = level_quaternion(robot)
    robot.set_configuration((xy[0], xy[1], 0.0), quaternion, angles)
    height = -float(robot.collision_vertices()[:, 2].min())
    position = np.array([xy[0], xy[1], height])
    robot.set_configuration(position, quaternion, angles)
    return position, quaternion, angles
