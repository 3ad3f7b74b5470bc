"""Drafting a robot description from a URDF: limbs, feet, axes and mirror planes, guessed.

The guesses, each reported (:attr:`Draft.notes`) and commented in the written file:

- **limbs**: leaf links with at least two movable joints above them; a leaf whose movable joints
  all lie on another limb's chain (a sensor bracket on a hip) is not a limb. A limb's joints are
  the movable joints on its root-to-leaf path that no other limb shares.
- **end-effector and contact point**: the leaf, or its nearest ancestor with collision geometry;
  the contact point is its collision mesh's lowest point (centre of the lowest vertices) at the
  reference posture with the base level.
- **reference posture**: every joint at 0, clipped into its limits.
- **up axis**: the base-frame axis opposite to the mean foot position; **forward**: the axis
  along which limbs named front (``F``) and rear (``R``/``H``/``B``) differ most (names such as
  ``FL_hip``, ``abduct_fr``), else the axis of widest limb spread.
- **limb names**: ``FL``/``FR``/``RL``/``RR``... from the limbs' positions in the canonical frame
  (front/rear, left/right), checked against their names.
- **symmetry planes**: a canonical plane is kept if the robot's collision vertices mirrored in it
  land within :data:`MIRROR_TOLERANCE` of the robot's size on its own vertices (95th percentile).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet_data
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from envs.robot import Robot
from envs.robots.description import AXES
from envs.robots.urdf_tree import UrdfTree, read_urdf_tree

MIRROR_TOLERANCE = 0.02  # fraction of the robot's bounding-box diagonal
LOWEST_BAND = 1e-3  # m: vertices this close to the lowest one average into the contact point
FRONT, REAR = {"f"}, {"r", "h", "b"}  # first letter of a two-letter limb code
LEFT, RIGHT = {"l"}, {"r"}


@dataclass
class DraftLimb:
    name: str
    joints: tuple[str, ...]
    end_effector: str
    contact_point: tuple[float, float, float]
    code: str | None  # the two-letter code found in its names, if any


@dataclass
class Draft:
    """A drafted description: its fields and what was guessed."""

    name: str
    urdf: str
    up_axis: str
    forward_axis: str
    limbs: list[DraftLimb]
    reference: dict[str, float]
    symmetry_planes: list[str]
    mirror_error: dict[str, float]
    excluded_links: list[str]
    notes: list[str] = field(default_factory=list)


def _code(names: list[str]) -> str | None:
    """A two-letter limb code (``fl``, ``hr``...) among the name tokens, lower case."""
    for name in names:
        for token in re.split(r"[_\-\s.]+", name.lower()):
            if len(token) == 2 and token[0] in FRONT | REAR and token[1] in LEFT | RIGHT:
                return token
    return None


def _limb_leaves(tree: UrdfTree) -> list[str]:
    chains = {
        leaf: {j.name for j in tree.path_to_root(leaf) if j.movable} for leaf in tree.leaves()
    }
    chains = {leaf: joints for leaf, joints in chains.items() if len(joints) >= 2}
    return [
        leaf
        for leaf, joints in chains.items()
        if not any(joints < other for other in chains.values())
    ]


def _axis_name(vector: NDArray[np.float64]) -> str:
    k = int(np.argmax(np.abs(vector)))
    return ("+" if vector[k] > 0 else "-") + "xyz"[k]


def _mirror_errors(vertices: NDArray[np.float64]) -> dict[str, float]:
    """95th-percentile distance (m) from mirrored vertices (canonical frame) to the vertices."""
    tree = cKDTree(vertices)
    errors = {}
    for k, plane in enumerate("xyz"):
        mirrored = vertices.copy()
        mirrored[:, k] *= -1.0
        errors[plane] = float(np.percentile(tree.query(mirrored)[0], 95))
    return errors


def urdf_spec(urdf: Path, output: Path | None) -> str:
    """How the description refers to ``urdf``: ``pybullet_data:...`` or a relative path."""
    data = Path(pybullet_data.getDataPath()).resolve()
    resolved = urdf.resolve()
    if resolved.is_relative_to(data):
        return "pybullet_data:" + resolved.relative_to(data).as_posix()
    folder = (output.parent if output is not None else Path.cwd()).resolve()
    try:
        return Path(resolved).relative_to(folder).as_posix()
    except ValueError:
        import os

        return Path(os.path.relpath(resolved, folder)).as_posix()


def draft_description(urdf: str | Path, output: Path | None = None) -> Draft:
    """Guess a description for ``urdf`` (see the module docstring); ``output`` is where the
    file will be written (a relative URDF path is relative to it; default: the working dir)."""
    path = Path(urdf)
    tree = read_urdf_tree(path)
    notes: list[str] = []
    leaves = _limb_leaves(tree)
    if not leaves:
        raise ValueError(f"{path}: no leaf link has two or more movable joints above it: no limbs")
    with Robot(path) as robot:
        limits = robot.joint_limits
        reference = {j: float(np.clip(0.0, *limits[j])) for j in robot.joint_names}
        clipped = [j for j, v in reference.items() if v != 0.0]
        if clipped:
            notes.append(f"reference posture: 0 is outside the limits of {clipped}; clipped")
        robot.set_configuration((0, 0, 0), (0, 0, 0, 1), reference)
        meshes = robot.link_meshes()
        chains = {
            leaf: [j for j in reversed(tree.path_to_root(leaf)) if j.movable] for leaf in leaves
        }
        shared = {j.name for leaf in leaves for j in chains[leaf]}
        counts = {
            name: sum(name in {j.name for j in chains[leaf]} for leaf in leaves) for name in shared
        }
        limbs, roots = [], []
        for leaf in leaves:
            joints = tuple(j.name for j in chains[leaf] if counts[j.name] == 1)
            effector = leaf
            for joint in tree.path_to_root(leaf):
                if len(meshes[effector].faces):
                    break
                effector = joint.parent
            limbs.append(DraftLimb("", joints, effector, (0.0, 0.0, 0.0), _code([*joints, leaf])))
            roots.append(robot.link_pose(tree.joint(joints[0]).child)[0])
        feet = np.array([robot.link_pose(limb.end_effector)[0] for limb in limbs])
        up = -np.mean(feet, axis=0)
        up_axis = _axis_name(up)
        notes.append(f"up_axis {up_axis}: opposite to the mean foot position {np.round(-up, 3)}")
        forward_axis = _forward(limbs, np.array(roots), up_axis, notes)
        canonical = _canonical(up_axis, forward_axis)
        for limb in limbs:
            limb.contact_point = _lowest_point(robot, meshes[limb.end_effector], limb, canonical)
        _name_limbs(limbs, np.array(roots) @ canonical.T, notes)
        vertices = robot.collision_vertices() @ canonical.T
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    errors = _mirror_errors(vertices)
    planes = [p for p in "xyz" if errors[p] <= MIRROR_TOLERANCE * size]
    notes.append(
        "symmetry planes "
        + ", ".join(f"{p}: {1000 * errors[p]:.1f} mm" for p in "xyz")
        + f" (95th percentile mirror mismatch; kept if <= {1000 * MIRROR_TOLERANCE * size:.1f} mm)"
    )
    return Draft(
        name=path.stem,
        urdf=urdf_spec(path, output),
        up_axis=up_axis,
        forward_axis=forward_axis,
        limbs=limbs,
        reference=reference,
        symmetry_planes=planes,
        mirror_error=errors,
        excluded_links=sorted({limb.end_effector for limb in limbs}),
        notes=notes,
    )


def _canonical(up_axis: str, forward_axis: str) -> NDArray[np.float64]:
    axes = {a: np.eye(3)["xyz".index(a[1])] * (1 if a[0] == "+" else -1) for a in AXES}
    up, forward = axes[up_axis], axes[forward_axis]
    return np.array([forward, np.cross(up, forward), up])


def _forward(limbs: list[DraftLimb], roots: NDArray, up_axis: str, notes: list[str]) -> str:
    lateral = [k for k in range(3) if k != "xyz".index(up_axis[1])]
    front = [k for k, limb in enumerate(limbs) if limb.code and limb.code[0] in FRONT]
    rear = [k for k, limb in enumerate(limbs) if limb.code and limb.code[0] in REAR]
    if front and rear:
        delta = roots[front].mean(axis=0) - roots[rear].mean(axis=0)
        delta["xyz".index(up_axis[1])] = 0.0
        axis = _axis_name(delta)
        notes.append(f"forward_axis {axis}: from front limbs' names to rear limbs' (by position)")
        return axis
    spread = np.ptp(roots, axis=0)
    k = max(lateral, key=lambda a: spread[a])
    notes.append(
        f"forward_axis +{'xyz'[k]}: no front/rear limb names; widest limb spread (check it)"
    )
    return "+" + "xyz"[k]


def _lowest_point(robot: Robot, mesh, limb: DraftLimb, canonical: NDArray) -> tuple[float, ...]:
    """Centre of the end-effector's lowest vertices (canonical down), in its link frame."""
    origin, rotation = robot.link_pose(limb.end_effector)
    world = np.asarray(mesh.vertices) @ rotation.T + origin
    height = world @ canonical[2]
    low = np.asarray(mesh.vertices)[height <= height.min() + LOWEST_BAND].mean(axis=0)
    return tuple(float(round(v, 6)) for v in low)


def _name_limbs(limbs: list[DraftLimb], roots: NDArray, notes: list[str]) -> None:
    """Names from canonical positions (roots (L, 3)), checked against the limbs' own codes."""
    labels = [("F" if r[0] > 0 else "R") + ("L" if r[1] > 0 else "R") for r in roots]
    if len(set(labels)) != len(labels):
        labels = [f"limb{k}" for k in range(len(limbs))]
        notes.append("limbs named limb0, limb1...: front/rear-left/right does not tell them apart")
    for limb, label in zip(limbs, labels, strict=True):
        limb.name = label
        if limb.code and label[0] in "FR" and len(label) == 2:
            named_front = limb.code[0] in FRONT
            named_left = limb.code[1] in LEFT
            if named_front != (label[0] == "F") or named_left != (label[1] == "L"):
                notes.append(
                    f"limb {label} ({limb.joints[0]}...) is named {limb.code!r} but sits at the "
                    f"{label} position: check up_axis and forward_axis"
                )


def _flow(values: list) -> str:
    return "[" + ", ".join(str(v) for v in values) + "]"


def draft_yaml(draft: Draft) -> str:
    """The draft as a commented YAML description, for the user to check and edit."""
    lines = [
        "# Robot description DRAFTED by `python -m envs.robots describe`: check every guess.",
        "# Format: envs/robots/description.py. What was guessed:",
        *(f"#   - {note}" for note in draft.notes),
        f"name: {draft.name}",
        f"urdf: {draft.urdf}",
        "# Base-frame axes pointing up and forward when the robot stands (guessed).",
        f'up_axis: "{draft.up_axis}"',
        f'forward_axis: "{draft.forward_axis}"',
        "# Joints root to tip; the end-effector link touches the ground at contact_point (m, in",
        "# its own frame; guessed as its lowest point at the reference posture).",
        "limbs:",
    ]
    for limb in draft.limbs:
        lines += [
            f"  - name: {limb.name}",
            f"    joints: {_flow(list(limb.joints))}",
            f"    end_effector: {limb.end_effector}",
            f"    contact_point: {_flow(list(limb.contact_point))}",
        ]
    lines += [
        "# Named postures, radians, every movable joint in each. The reference posture must be",
        "# mirror symmetric: candidates and their symmetry are computed in it. Add your own",
        "# (stand, crawl...) here.",
        "postures:",
        "  reference:",
        *(f"    {joint}: {value!r}" for joint, value in draft.reference.items()),
        "reference_posture: reference",
        "# Mirror planes of the canonical frame (x forward, y left, z up); 95th-percentile",
        "# mismatch of the mirrored collision mesh: "
        + ", ".join(f"{p} {1000 * e:.1f} mm" for p, e in draft.mirror_error.items()),
        f"symmetry_planes: {_flow(draft.symmetry_planes)}",
        "# Links that carry no sensors (fnmatch patterns); the feet by default.",
        f"excluded_links: {_flow(draft.excluded_links)}",
        "# null: own-link hits this close to a task point do not hide it, from the feet's size.",
        "contact_tolerance: null",
        "# null: candidate grid spacing from the sensor body's size (m otherwise).",
        "candidate_spacing: null",
        "# null: mirrored candidates match within a distance scaled to the robot (m otherwise).",
        "symmetry_tolerance: null",
    ]
    return "\n".join(lines) + "\n"
