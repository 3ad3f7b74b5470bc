"""Generator and named postures of the shipped four-limbed robot ``warec_like``.

The robot follows the kinematic structure and bulk of WAREC-1 (reference numbers in the project's
``robots/warec1_facts.md``) but is our own model built from boxes and cylinders.

Base frame (link ``trunk``): x forward, y left, z up, origin at the trunk centre, which is the
centre of the rectangle of the four hip-roll joints. At zero joint angles every limb is straight
and horizontal: the front limbs (``FL``, ``FR``) point along +x, the rear limbs (``RL``, ``RR``)
along -x, and every link frame is parallel to the base frame. All limbs use the same joint axes:

=============  ====  ======================================
joint          axis  reference range for RL (degrees)
=============  ====  ======================================
hip_roll        +z   [-148, 51]  (swings the limb outward)
hip_pitch       +y   [-107, 107]
hip_yaw         +x   [-180, 180] (unlimited in the reference)
knee_pitch      +y   [-163, 38]
ankle_yaw       +x   [-180, 180] (unlimited in the reference)
ankle_pitch     +y   [-93, 93]
ankle_roll      +z   [-106, 106]
=============  ====  ======================================

The other limbs are exact mirror images of RL about the planes x = 0 and y = 0. Mirroring a rotation
about an axis lying in the mirror plane reverses its sense, so a limb mirrored about x = 0 flips the
sign of its y- and z-axis joints (pitch, roll) and one mirrored about y = 0 flips its x- and z-axis
joints (yaw, roll); the limits flip accordingly. :func:`mirror_sign` gives these factors.

Run ``python -m envs.assets.warec_like`` to rewrite ``warec_like.urdf`` from this file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

LIMBS = ("FL", "FR", "RL", "RR")
JOINTS = (
    "hip_roll",
    "hip_pitch",
    "hip_yaw",
    "knee_pitch",
    "ankle_yaw",
    "ankle_pitch",
    "ankle_roll",
)
AXES = {"hip_roll": 2, "hip_pitch": 1, "hip_yaw": 0, "knee_pitch": 1, "ankle_yaw": 0}
AXES |= {"ankle_pitch": 1, "ankle_roll": 2}

HIP_X = 0.2729  # half the front-rear hip spacing (m)
HIP_Y = 0.164905  # half the left-right hip spacing (m)
TRUNK_SIZE = (0.465, 0.283, 0.22)  # fore-aft, lateral, vertical (m)
TRUNK_MASS = 47.12  # kg
TRUNK_INERTIA = (0.87692, 1.92992, 2.27862)  # kg m^2 about x, y, z
HIP_HOUSING = (0.057, 0.14)  # radius, height of the vertical hip-roll housings (m)
FOOT_OFFSET = 0.0955  # ankle_roll joint to foot frame, along the limb (m)


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in a link frame, given for RL in limb coordinates.

    Limb coordinates are (u, y, z): u along the limb pointing away from the trunk, y and z as in the
    base frame. Ranges are (low, high) in metres.
    """

    u: tuple[float, float]
    y: tuple[float, float]
    z: tuple[float, float]


@dataclass(frozen=True)
class Cylinder:
    """Cylinder in a link frame (RL limb coordinates): centre (u, y, z), axis 0=x, 1=y, 2=z."""

    centre: tuple[float, float, float]
    radius: float
    length: float
    axis: int


@dataclass(frozen=True)
class LinkSpec:
    """One limb link of RL: joint origin in the parent link, limits, mass and geometry.

    ``origin`` is (u, y, z) in the parent's limb coordinates (metres; for the hip roll the parent is
    the trunk, whose "limb coordinates" are those of the base frame mirrored into RL's quadrant);
    ``limits`` are RL's, in degrees;
    ``com`` is the centre of mass in limb coordinates.
    """

    joint: str
    origin: tuple[float, float, float]
    limits: tuple[float, float]
    mass: float
    com: tuple[float, float, float]
    shapes: tuple[Box | Cylinder, ...]


# Each link's shapes span exactly the per-link collision AABB of the reference model.
LIMB_SPEC = (
    LinkSpec(
        "hip_roll",
        (HIP_X, HIP_Y, 0.0),
        (-148.0, 51.0),
        2.4001,
        (0.09652, -0.01238, 0.00771),
        (Box((-0.04, 0.216), (-0.095, 0.075), (-0.0745, 0.0745)),),
    ),
    LinkSpec(
        "hip_pitch",
        (0.169, 0.0, 0.0),
        (-107.0, 107.0),
        8.64,
        (0.07045, 0.00091, 0.0),
        (
            Cylinder((0.0, 0.0155, 0.0), 0.078, 0.161, 1),
            Box((0.0, 0.243), (-0.065, 0.096), (-0.06, 0.06)),
        ),
    ),
    LinkSpec(
        "hip_yaw",
        (0.241, 0.0, 0.0),
        (-180.0, 180.0),
        1.72,
        (0.02905, -0.01113, -0.0199),
        (Box((0.0, 0.116), (-0.0924, 0.0742), (-0.084, 0.043)),),
    ),
    LinkSpec(
        "knee_pitch",
        (0.07804, 0.0, -0.046),
        (-163.0, 38.0),
        5.72,
        (0.06496, -0.00027, 0.02134),
        (
            Cylinder((0.0, 0.0124, 0.0), 0.061, 0.1552, 1),
            Box((0.0, 0.2159), (-0.0652, 0.09), (-0.045, 0.105)),
        ),
    ),
    LinkSpec(
        "ankle_yaw",
        (0.213, 0.0, 0.046),
        (-180.0, 180.0),
        1.16,
        (0.02873, -0.00909, 0.0),
        (Box((0.0055, 0.11), (-0.0782, 0.0658), (-0.045, 0.045)),),
    ),
    LinkSpec(
        "ankle_pitch",
        (0.08, 0.0, 0.0),
        (-93.0, 93.0),
        5.06,
        (0.07672, 0.0017, -0.00215),
        (
            Cylinder((0.0, 0.011, 0.0), 0.061, 0.144, 1),
            Box((0.0, 0.215), (-0.061, 0.083), (-0.082, 0.05)),
        ),
    ),
    LinkSpec(
        "ankle_roll",
        (0.154, 0.0, 0.0),
        (-106.0, 106.0),
        0.82,
        (0.02816, 0.0, 0.01007),
        (Box((-0.028, 0.073), (-0.0403, 0.0405), (-0.066, 0.066)),),
    ),
)
# Foot: force-sensor cylinder along the limb, then the sole plate; its outer face is the sole.
FOOT_MASS = 1.50
FOOT_COM = (0.02635, 0.0, 0.00972)
FOOT_SHAPES = (
    Cylinder((0.0, 0.0, 0.0), 0.05, 0.045, 0),
    Box((0.0225, 0.0526), (-0.05, 0.05), (-0.0949, 0.1301)),
)
SOLE_OFFSET = 0.0526  # foot frame to sole, along the limb (m)


def limb_signs(limb: str) -> tuple[int, int]:
    """(sx, sy) of a limb: sx = +1 front / -1 rear, sy = +1 left / -1 right."""
    if limb not in LIMBS:
        raise ValueError(f"unknown limb {limb!r}; valid: {LIMBS}")
    return (1 if limb[0] == "F" else -1, 1 if limb[1] == "L" else -1)


def mirror_sign(limb: str, joint: str) -> int:
    """Factor that maps an RL joint angle to the mirrored angle of ``limb`` (+1 or -1)."""
    sx, sy = limb_signs(limb)
    fx, fy = -sx, sy  # RL has sx = -1, sy = +1
    axis = AXES[joint]
    return (fy, fx, fx * fy)[axis]


def mirrored_angles(rl_angles_deg: tuple[float, ...]) -> Mapping[str, float]:
    """Joint angles (radians) of all limbs from RL's 7 angles (degrees, in JOINTS order).

    The result is read-only, so named postures cannot be changed by accident.
    """
    if len(rl_angles_deg) != len(JOINTS):
        raise ValueError(f"expected {len(JOINTS)} angles, got {len(rl_angles_deg)}")
    return MappingProxyType(
        {
            f"{limb}_{joint}": math.radians(mirror_sign(limb, joint) * angle)
            for limb in LIMBS
            for joint, angle in zip(JOINTS, rl_angles_deg, strict=True)
        }
    )


@dataclass(frozen=True)
class Posture:
    """A whole-body posture: trunk height above flat ground (m) and joint angles (rad).

    The trunk is level (identity orientation) at (0, 0, base_height); at that height the lowest
    point of the robot, the soles, is on z = 0.
    """

    base_height: float
    joint_angles: Mapping[str, float]


# The standing pose is the reference model's standardPose (roll signs follow our +z roll axis);
# the crawl pose spreads the limbs and lowers the trunk. Both keep the soles flat (pitch sum -90 deg
# for RL). Base heights come from forward kinematics (checked in tests/test_robot.py).
POSTURES: dict[str, Posture] = {
    "zero": Posture(0.0, mirrored_angles((0.0,) * 7)),
    "stand": Posture(0.410863, mirrored_angles((-20.0, 20.0, 0.0, -65.0, 0.0, -45.0, 0.0))),
    "crawl": Posture(0.171132, mirrored_angles((-45.0, 70.0, 0.0, -110.0, 0.0, -50.0, 0.0))),
}


def _fmt(values: tuple[float, ...] | list[float]) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _origin_xyz(limb: str, u: float, y: float, z: float) -> tuple[float, float, float]:
    sx, sy = limb_signs(limb)
    return (sx * u, sy * y, z)


_CYL_RPY = {0: (0.0, math.pi / 2, 0.0), 1: (math.pi / 2, 0.0, 0.0), 2: (0.0, 0.0, 0.0)}


def _geometry_xml(limb: str | None, shape: Box | Cylinder) -> str:
    if isinstance(shape, Box):
        lo = (shape.u[0], shape.y[0], shape.z[0])
        hi = (shape.u[1], shape.y[1], shape.z[1])
        centre = tuple((a + b) / 2 for a, b in zip(lo, hi, strict=True))
        size = tuple(b - a for a, b in zip(lo, hi, strict=True))
        xyz = _origin_xyz(limb, *centre) if limb else centre
        geom = f'<box size="{_fmt(size)}"/>'
        rpy = (0.0, 0.0, 0.0)
    else:
        xyz = _origin_xyz(limb, *shape.centre) if limb else shape.centre
        geom = f'<cylinder radius="{shape.radius:.9g}" length="{shape.length:.9g}"/>'
        rpy = _CYL_RPY[shape.axis]
    body = f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/><geometry>{geom}</geometry>'
    return (
        f'    <visual>{body}<material name="grey"/></visual>\n    <collision>{body}</collision>\n'
    )


def _inertial_xml(mass: float, com: tuple[float, float, float], size: tuple[float, ...]) -> str:
    # Solid-box inertia of the link's bounding box: rough, but positive definite and plausible.
    a, b, c = size
    ixx, iyy, izz = (
        mass / 12 * (b * b + c * c),
        mass / 12 * (a * a + c * c),
        mass / 12 * (a * a + b * b),
    )
    return (
        f'    <inertial><origin xyz="{_fmt(com)}" rpy="0 0 0"/><mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'
        "</inertial>\n"
    )


def _bbox_size(shapes: tuple[Box | Cylinder, ...]) -> tuple[float, float, float]:
    boxes = [s for s in shapes if isinstance(s, Box)]
    return tuple(
        max(getattr(b, k)[1] for b in boxes) - min(getattr(b, k)[0] for b in boxes) for k in "uyz"
    )


def urdf_text() -> str:
    """The complete URDF of the robot as a string."""
    out = ['<?xml version="1.0"?>\n<robot name="warec_like">\n']
    out.append('  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>\n')
    out.append('  <link name="trunk">\n')
    out.append(_trunk_inertial())
    half = tuple(s / 2 for s in TRUNK_SIZE)
    out.append(
        _geometry_xml(None, Box((-half[0], half[0]), (-half[1], half[1]), (-half[2], half[2])))
    )
    radius, height = HIP_HOUSING
    for limb in LIMBS:
        sx, sy = limb_signs(limb)
        out.append(_geometry_xml(None, Cylinder((sx * HIP_X, sy * HIP_Y, 0.0), radius, height, 2)))
    out.append("  </link>\n")
    for limb in LIMBS:
        parent = "trunk"
        for spec in LIMB_SPEC:
            name = f"{limb}_{spec.joint}"
            xyz = _origin_xyz(limb, *spec.origin)
            sign = mirror_sign(limb, spec.joint)
            lo, hi = sorted(math.radians(sign * a) for a in spec.limits)
            axis = [0, 0, 0]
            axis[AXES[spec.joint]] = 1
            out.append(f'  <link name="{name}_link">\n')
            out.append(
                _inertial_xml(spec.mass, _origin_xyz(limb, *spec.com), _bbox_size(spec.shapes))
            )
            out.extend(_geometry_xml(limb, s) for s in spec.shapes)
            out.append("  </link>\n")
            out.append(
                f'  <joint name="{name}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{name}_link"/><origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>'
                f'<axis xyz="{_fmt(axis)}"/>'
                f'<limit lower="{lo:.9g}" upper="{hi:.9g}" effort="300" velocity="6"/></joint>\n'
            )
            parent = f"{name}_link"
        foot_xyz = _origin_xyz(limb, FOOT_OFFSET, 0.0, 0.0)
        out.append(f'  <link name="{limb}_foot">\n')
        out.append(_inertial_xml(FOOT_MASS, _origin_xyz(limb, *FOOT_COM), _bbox_size(FOOT_SHAPES)))
        out.extend(_geometry_xml(limb, s) for s in FOOT_SHAPES)
        out.append("  </link>\n")
        out.append(
            f'  <joint name="{limb}_foot_fixed" type="fixed"><parent link="{parent}"/>'
            f'<child link="{limb}_foot"/><origin xyz="{_fmt(foot_xyz)}" rpy="0 0 0"/></joint>\n'
        )
    out.append("</robot>\n")
    return "".join(out)


def _trunk_inertial() -> str:
    ixx, iyy, izz = TRUNK_INERTIA
    return (
        f'    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{TRUNK_MASS:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'
        "</inertial>\n"
    )


URDF_PATH = Path(__file__).with_name("warec_like.urdf")

if __name__ == "__main__":
    URDF_PATH.write_text(urdf_text())
    print(f"wrote {URDF_PATH}")
