"""A hand-made 20-camera design for the shipped robot, and the tools to mount cameras by intent.

Cameras are specified as "on this link, looking this way in the world when the robot stands":
:func:`mount_looking` finds the link's bounding-box face that faces the view direction best,
puts the optical centre just outside that face and converts the pose to the link frame. The
hand-made design (8 trunk cameras, 2 per limb, 1 per foot) is a reference design by intent; the
shipped default (``envs/assets/default_design.json``) is the optimised one of :mod:`placement`.
Write it with::

    python -m placement.handmade results/handmade_design.json
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from envs.camera import look_at
from envs.design import Design, SensorMount, save_design
from envs.geometry import matrix_to_quaternion
from envs.robot import POSTURES, Robot

MOUNT_CLEARANCE = 0.01  # m between the link's bounding box and the optical centre
WORLD_UP = np.array([0.0, 0.0, 1.0])
WORLD_FORWARD = np.array([1.0, 0.0, 0.0])


def optical_rotation(direction: ArrayLike) -> NDArray[np.float64]:
    """(3, 3) rotation optical frame → world for a camera looking along ``direction``.

    The image's y axis points as far down as possible; a camera looking straight up or down has
    the top of its image towards world +x.
    """
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    up = WORLD_UP if abs(d @ WORLD_UP) < 0.99 else WORLD_FORWARD * np.sign(d @ WORLD_UP)
    return look_at(np.zeros(3), d, up=up)


def mount_looking(
    robot: Robot,
    name: str,
    link: str,
    direction: ArrayLike,
    offset: ArrayLike = (0.0, 0.0, 0.0),
) -> SensorMount:
    """Camera on ``link`` looking along world ``direction`` at the robot's current posture.

    Args:
        robot: robot already set to the reference configuration.
        name: sensor name.
        link: link to mount on.
        direction: (3,) world view direction (any length).
        offset: (3,) shift of the optical centre within the chosen face, link frame, metres.
    """
    position, rotation = robot.link_pose(link)
    bounds = robot.link_meshes()[link].bounds
    local_direction = rotation.T @ np.asarray(direction, dtype=np.float64)
    axis = int(np.argmax(np.abs(local_direction)))
    side = 1 if local_direction[axis] > 0 else 0
    normal = np.zeros(3)
    normal[axis] = 1.0 if side else -1.0
    anchor = bounds.mean(axis=0)
    anchor[axis] = bounds[side, axis] + normal[axis] * MOUNT_CLEARANCE
    anchor = anchor + np.asarray(offset, dtype=np.float64)
    camera_to_link = rotation.T @ optical_rotation(direction)
    return SensorMount(name, link, tuple(anchor), tuple(matrix_to_quaternion(camera_to_link)))


@dataclass(frozen=True)
class MountSpec:
    """A camera in the hand-made design: name, link, world direction at stand, face offset."""

    name: str
    link: str
    direction: tuple[float, float, float]
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _pitched(heading: Sequence[float], down_deg: float) -> tuple[float, float, float]:
    """Horizontal ``heading`` tilted ``down_deg`` degrees below the horizon."""
    h = np.asarray(heading, dtype=np.float64)
    h = h / np.linalg.norm(h)
    a = np.radians(down_deg)
    d = np.cos(a) * h - np.sin(a) * WORLD_UP
    return (float(d[0]), float(d[1]), float(d[2]))


def handmade_specs() -> tuple[MountSpec, ...]:
    """The 20 cameras: trunk front/rear pairs, sides, top; thigh and shank per limb; feet."""
    specs = [
        MountSpec("trunk_front_low", "trunk", _pitched((1, 0, 0), 20), (0, 0, 0.05)),
        MountSpec("trunk_front_down", "trunk", _pitched((1, 0, 0), 40), (0, 0, -0.05)),
        MountSpec("trunk_rear_low", "trunk", _pitched((-1, 0, 0), 20), (0, 0, 0.05)),
        MountSpec("trunk_rear_down", "trunk", _pitched((-1, 0, 0), 40), (0, 0, -0.05)),
        MountSpec("trunk_left", "trunk", _pitched((0, 1, 0), 30)),
        MountSpec("trunk_right", "trunk", _pitched((0, -1, 0), 30)),
        MountSpec("trunk_top_front", "trunk", _pitched((1, 0, 0), -60), (0.15, 0, 0)),
        MountSpec("trunk_top_rear", "trunk", _pitched((-1, 0, 0), -60), (-0.15, 0, 0)),
    ]
    for limb, sx, sy in (("FL", 1, 1), ("FR", 1, -1), ("RL", -1, 1), ("RR", -1, -1)):
        specs += [
            MountSpec(f"{limb}_thigh", f"{limb}_hip_pitch_link", _pitched((0.5 * sx, sy, 0), 20)),
            MountSpec(f"{limb}_shank", f"{limb}_ankle_pitch_link", _pitched((sx, 0.3 * sy, 0), 10)),
            MountSpec(f"{limb}_foot", f"{limb}_foot", _pitched((sx, 0, 0), -5)),
        ]
    return tuple(specs)


def handmade_design(robot: Robot | None = None) -> Design:
    """The hand-made 20-camera design, mounted on ``robot`` (default: the shipped robot)."""
    owned = robot is None
    robot = Robot() if robot is None else robot
    try:
        stand = POSTURES["stand"]
        robot.set_configuration((0.0, 0.0, stand.base_height), (0, 0, 0, 1), stand.joint_angles)
        sensors = tuple(
            mount_looking(robot, s.name, s.link, s.direction, s.offset) for s in handmade_specs()
        )
        return Design(
            name="handmade-20",
            robot=robot.name,
            sensors=sensors,
            metadata={
                "source": "placement.handmade: cameras mounted by intent at the 'stand' posture",
                "command": "python -m placement.handmade results/handmade_design.json",
            },
        )
    finally:
        if owned:
            robot.close()


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", help="design file to write (JSON)")
    args = parser.parse_args(argv)
    path = save_design(handmade_design(), args.output)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
