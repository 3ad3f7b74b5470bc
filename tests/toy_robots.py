"""Small URDF robots written on the fly for tests: exact geometry, known answers."""

from __future__ import annotations

from pathlib import Path

import yaml


def _box_link(name: str, size: tuple[float, float, float], xyz=(0.0, 0.0, 0.0)) -> str:
    s = " ".join(str(v) for v in size)
    o = " ".join(str(v) for v in xyz)
    return (
        f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" '
        f'iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><origin xyz="{o}"/>'
        f'<geometry><box size="{s}"/></geometry></collision></link>'
    )


def _joint(name: str, parent: str, child: str, xyz) -> str:
    o = " ".join(str(v) for v in xyz)
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{o}"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


def two_legged(
    folder: Path,
    asymmetry: float = 0.0,
    trunk_x: float = 0.0,
    leg_inside: float = 0.0,
    hip_y: float = 0.2,
    **fields,
) -> Path:
    """A trunk (0.4 x 0.3 x 0.1 m box at x = ``trunk_x``) with a left and a right leg box
    (0.1 x 0.05 x 0.3 m) hanging from y = +-``hip_y`` (the right one ``asymmetry`` m further out);
    ``leg_inside`` raises the legs' top that far into the trunk. Writes ``robot.urdf`` and
    ``robot.yaml`` (extra description ``fields`` override) and returns the description path."""
    top = -0.05 + leg_inside
    links = [_box_link("trunk", (0.4, 0.3, 0.1), (trunk_x, 0.0, 0.0))]
    joints = []
    for side, y in (("L", hip_y), ("R", -hip_y - asymmetry)):
        links.append(_box_link(f"{side}_leg", (0.1, 0.05, 0.3), (0.0, 0.0, -0.15)))
        joints.append(_joint(f"{side}_hip", "trunk", f"{side}_leg", (0.1, y, top)))
    urdf = folder / "robot.urdf"
    urdf.write_text(f'<robot name="toy">{"".join(links)}{"".join(joints)}</robot>')
    description = {
        "name": "toy",
        "urdf": "robot.urdf",
        "limbs": [
            {"name": s, "joints": [f"{s}_hip"], "end_effector": f"{s}_leg",
             "contact_point": [0.0, 0.0, -0.3]}
            for s in ("L", "R")
        ],
        "postures": {"zero": {"L_hip": 0.0, "R_hip": 0.0}},
        "reference_posture": "zero",
        "symmetry_planes": ["y"],
        "candidate_spacing": 0.1,
    } | fields  # fmt: skip
    path = folder / "robot.yaml"
    path.write_text(yaml.safe_dump(description))
    return path
