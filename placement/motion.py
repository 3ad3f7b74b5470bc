"""Our motion generator: analytic limb inverse kinematics and stance sequences for the robot.

Every limb of the shipped robot is planar when its two yaw joints and the ankle roll are zero:
hip roll (about the trunk z axis) turns the limb's plane, and hip, knee and ankle pitch form a
planar three-link chain in it. :func:`solve_limb` places the sole centre at a target and points
the foot along a "press" direction projected into the limb plane (into the contact surface),
with the knee bent like the reference standing pose. Targets of the other limbs are mirrored into
RL's quadrant, solved there and mirrored back with :func:`envs.assets.warec_like.mirror_sign`.

A :class:`Stance` gives the base pose and the world targets of the soles; :func:`solve_stance`
turns it into a :class:`~placement.tasks.Configuration`. Frames: world z up; base frame as in
:mod:`envs.robot`; metres and radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from envs.assets.warec_like import (
    FOOT_OFFSET,
    HIP_X,
    HIP_Y,
    JOINTS,
    LIMB_SPEC,
    LIMBS,
    SOLE_OFFSET,
    limb_signs,
    mirror_sign,
)
from envs.robot import POSTURES, Robot
from placement.tasks import Configuration

WORLD_DOWN = (0.0, 0.0, -1.0)
_ORIGINS = {spec.joint: np.array(spec.origin) for spec in LIMB_SPEC}
# Planar chain of RL in (along-limb, z) coordinates: hip pitch -> knee -> ankle pitch -> sole.
_HIP_TO_PITCH = _ORIGINS["hip_pitch"][0]
_THIGH = _ORIGINS["hip_yaw"][[0, 2]] + _ORIGINS["knee_pitch"][[0, 2]]
_SHANK = _ORIGINS["ankle_yaw"][[0, 2]] + _ORIGINS["ankle_pitch"][[0, 2]]
_FOOT = _ORIGINS["ankle_roll"][0] + FOOT_OFFSET + SOLE_OFFSET


def _to_rl(limb: str, vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """Mirror a base-frame vector of ``limb``'s quadrant into RL's (an involution)."""
    sx, sy = limb_signs(limb)
    return vector * np.array([-sx, sy, 1.0])


def solve_limb(limb: str, sole: ArrayLike, press: ArrayLike = WORLD_DOWN) -> dict[str, float]:
    """Joint angles (rad) of ``limb`` putting its sole centre at ``sole`` (3,), base frame.

    ``press`` (3,) is the base-frame direction the foot should point (sole facing it), projected
    into the limb plane. Raises ``ValueError`` if the target is out of reach.
    """
    target = _to_rl(limb, np.asarray(sole, dtype=np.float64))
    direction = _to_rl(limb, np.asarray(press, dtype=np.float64))
    d = target - np.array([-HIP_X, HIP_Y, 0.0])
    roll = math.atan2(-d[1], -d[0])  # RL's limb points along -x at zero roll
    along = np.array([-math.cos(roll), -math.sin(roll)])
    radial, height = float(along @ d[:2]), float(d[2])
    foot_angle = math.atan2(direction[2], float(along @ direction[:2]))
    ankle = np.array([radial, height]) - _FOOT * np.array(
        [math.cos(foot_angle), math.sin(foot_angle)]
    )
    reach = ankle - np.array([_HIP_TO_PITCH, 0.0])
    l1, l2 = np.linalg.norm(_THIGH), np.linalg.norm(_SHANK)
    cos_bend = (reach @ reach - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not -1.0 <= cos_bend <= 1.0:
        raise ValueError(f"{limb}: sole target {np.round(sole, 3).tolist()} is out of reach")
    bend = -math.acos(cos_bend)  # knee "up", as in the reference standing pose
    thigh_angle = math.atan2(reach[1], reach[0]) - math.atan2(
        l2 * math.sin(bend), l1 + l2 * math.cos(bend)
    )
    hip_pitch = thigh_angle - math.atan2(_THIGH[1], _THIGH[0])
    shank_angle = thigh_angle + bend
    knee_total = shank_angle - math.atan2(_SHANK[1], _SHANK[0])
    rl = {
        "hip_roll": roll,
        "hip_pitch": hip_pitch,
        "hip_yaw": 0.0,
        "knee_pitch": knee_total - hip_pitch,
        "ankle_yaw": 0.0,
        "ankle_pitch": foot_angle - knee_total,
        "ankle_roll": 0.0,
    }
    return {f"{limb}_{j}": mirror_sign(limb, j) * _wrap(rl[j]) for j in JOINTS}


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class Stance:
    """A keyframe: base pose and the world sole targets of all four limbs.

    Attributes:
        base_position: (3,) world position of the base (m).
        base_rpy: (3,) base roll, pitch, yaw (rad; extrinsic x-y-z).
        soles: limb -> (3,) world sole-centre target.
        contacts: limb -> whether that end-effector is in contact.
        press: limb -> (3,) world direction the foot points; world down if absent.
    """

    base_position: tuple[float, float, float]
    base_rpy: tuple[float, float, float]
    soles: Mapping[str, tuple[float, float, float]]
    contacts: Mapping[str, bool]
    press: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)


def solve_stance(robot: Robot, stance: Stance) -> Configuration:
    """Whole-body configuration of ``stance`` (joint angles in ``robot.joint_names`` order)."""
    rotation = Rotation.from_euler("xyz", stance.base_rpy)
    base = np.asarray(stance.base_position, dtype=np.float64)
    angles: dict[str, float] = {}
    for limb in LIMBS:
        local = rotation.inv().apply(np.asarray(stance.soles[limb]) - base)
        press = rotation.inv().apply(np.asarray(stance.press.get(limb, WORLD_DOWN)))
        angles |= solve_limb(limb, local, press)
    return Configuration(
        tuple(float(v) for v in base),
        tuple(float(v) for v in rotation.as_quat()),
        tuple(angles[name] for name in robot.joint_names),
        tuple(bool(stance.contacts[limb]) for limb in LIMBS),
    )


def sole_offsets(robot: Robot, posture: str) -> dict[str, NDArray[np.float64]]:
    """Base-frame sole centres (3,) of each limb at a named posture (base at the origin)."""
    robot.set_configuration((0, 0, 0), (0, 0, 0, 1), POSTURES[posture].joint_angles)
    offsets = {}
    for limb in LIMBS:
        origin, rotation = robot.link_pose(f"{limb}_foot")
        sx, _ = limb_signs(limb)
        offsets[limb] = origin + rotation @ np.array([sx * SOLE_OFFSET, 0.0, 0.0])
    return offsets


def swing_point(
    start: NDArray[np.float64], end: NDArray[np.float64], clearance: float
) -> NDArray[np.float64]:
    """Mid-swing sole position: halfway and ``clearance`` (m) above the higher end."""
    middle = (start + end) / 2
    middle[2] = max(start[2], end[2]) + clearance
    return middle
