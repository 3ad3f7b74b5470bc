"""Limb chains of a robot description on a :class:`~envs.robot.Robot`: FK and Jacobians.

A limb (:class:`envs.robots.description.Limb`) names its joints root to tip, its end-effector
link and a contact point (3,) in that link's frame. :class:`LimbChain` resolves those names
against the loaded URDF once and gives, for the robot's current configuration, the contact
point's world position (3,) and its positional Jacobian (3, n_joints) with respect to the limb's
joints (rad or m). Frames: world; metres, radians.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import NDArray

from envs.robot import Robot
from envs.robots.description import Limb


@dataclass(frozen=True)
class LimbChain:
    """One limb resolved against a robot.

    Attributes:
        name: limb name.
        joints: (n,) joint names, root to tip.
        columns: (n,) indices of the joints in ``robot.joint_names``.
        links: (n,) the child link of each joint (its frame is the joint frame).
        axes: (n, 3) joint axes in their joint frames.
        prismatic: (n,) whether each joint is prismatic.
        end_effector: end-effector link name.
        contact_point: (3,) contact point in the end-effector link frame (m).
        lower, upper: (n,) joint limits (rad or m; +-inf where unlimited).
    """

    name: str
    joints: tuple[str, ...]
    columns: NDArray[np.int64]
    links: tuple[str, ...]
    axes: NDArray[np.float64]
    prismatic: NDArray[np.bool_]
    end_effector: str
    contact_point: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]

    def contact_position(self, robot: Robot) -> NDArray[np.float64]:
        """World position (3,) of the contact point at the robot's current configuration."""
        origin, rotation = robot.link_pose(self.end_effector)
        return origin + rotation @ self.contact_point

    def jacobian(
        self, poses: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Contact position (3,) and d(position)/d(joints) (3, n) from ``robot.link_poses()``."""
        origin, rotation = poses[self.end_effector]
        point = origin + rotation @ self.contact_point
        columns = np.empty((3, len(self.joints)))
        for k, link in enumerate(self.links):
            joint_origin, joint_rotation = poses[link]
            axis = joint_rotation @ self.axes[k]
            columns[:, k] = axis if self.prismatic[k] else np.cross(axis, point - joint_origin)
        return point, columns


def _joint_info(robot: Robot) -> dict[str, tuple[str, NDArray[np.float64], bool]]:
    """Joint name -> (child link, axis (3,) in the joint frame, prismatic)."""
    client, body = robot.physics_client, robot.body_id
    info = {}
    for i in range(pybullet.getNumJoints(body, physicsClientId=client)):
        entry = pybullet.getJointInfo(body, i, physicsClientId=client)
        info[entry[1].decode()] = (
            entry[12].decode(),
            np.asarray(entry[13], dtype=np.float64),
            entry[2] == pybullet.JOINT_PRISMATIC,
        )
    return info


def limb_chains(robot: Robot, limbs: Sequence[Limb]) -> tuple[LimbChain, ...]:
    """Resolve ``limbs`` against ``robot``; ``ValueError`` naming a limb's unknown joint or link."""
    info = _joint_info(robot)
    lookup = {name: k for k, name in enumerate(robot.joint_names)}
    limits = robot.joint_limits
    chains = []
    for limb in limbs:
        unknown = [j for j in limb.joints if j not in lookup]
        if unknown:
            raise ValueError(
                f"limb {limb.name!r}: joints {unknown} are not movable joints of {robot.name}"
            )
        robot.link_index(limb.end_effector)  # raises naming the valid links
        contact = np.asarray(limb.contact_point, dtype=np.float64)
        if contact.shape != (3,) or not np.all(np.isfinite(contact)):
            raise ValueError(f"limb {limb.name!r}: contact_point must be 3 finite numbers")
        chains.append(
            LimbChain(
                name=limb.name,
                joints=tuple(limb.joints),
                columns=np.array([lookup[j] for j in limb.joints], dtype=np.int64),
                links=tuple(info[j][0] for j in limb.joints),
                axes=np.array([info[j][1] for j in limb.joints]),
                prismatic=np.array([info[j][2] for j in limb.joints]),
                end_effector=limb.end_effector,
                contact_point=contact,
                lower=np.array([limits[j][0] for j in limb.joints]),
                upper=np.array([limits[j][1] for j in limb.joints]),
            )
        )
    return tuple(chains)
