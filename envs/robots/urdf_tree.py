"""A URDF's kinematic tree read from its XML alone (no physics client, no meshes loaded).

Cheap enough to validate a robot description against its URDF on every load, and the base of
the drafting command's limb search. Lengths in metres, angles in radians, as in URDF.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

MOVABLE_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>``: name, type, parent and child links, limits (rad or m; +-inf if none)."""

    name: str
    type: str
    parent: str
    child: str
    lower: float = -math.inf
    upper: float = math.inf

    @property
    def movable(self) -> bool:
        return self.type in MOVABLE_TYPES


@dataclass(frozen=True)
class UrdfTree:
    """Links, joints and the tree they form.

    Attributes:
        name: the ``<robot name>``.
        links: link names in file order.
        joints: joints in file order.
        root: the one link that is no joint's child (the base link).
        mesh_files: collision mesh files that exist, resolved against the URDF's folder.
    """

    name: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    root: str
    mesh_files: tuple[Path, ...]

    @property
    def movable_joints(self) -> tuple[str, ...]:
        """Names of the revolute, continuous and prismatic joints, in file order."""
        return tuple(j.name for j in self.joints if j.movable)

    def joint(self, name: str) -> UrdfJoint:
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise KeyError(name)

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link``; ``None`` for the root."""
        for joint in self.joints:
            if joint.child == link:
                return joint
        return None

    def children(self, link: str) -> tuple[UrdfJoint, ...]:
        return tuple(j for j in self.joints if j.parent == link)

    def path_to_root(self, link: str) -> tuple[UrdfJoint, ...]:
        """Joints from ``link`` up to the root, tip first."""
        chain = []
        joint = self.parent_joint(link)
        while joint is not None:
            chain.append(joint)
            joint = self.parent_joint(joint.parent)
        return tuple(chain)

    def leaves(self) -> tuple[str, ...]:
        """Links without child joints, in file order."""
        parents = {j.parent for j in self.joints}
        return tuple(link for link in self.links if link not in parents)


def _mesh_path(filename: str, folder: Path) -> Path | None:
    """A collision mesh's file: relative to the URDF, or a ``package://pkg/rel`` under it."""
    if filename.startswith("package://"):
        relative = filename[len("package://") :].split("/", 1)[-1]
        candidates = [folder / relative, folder.parent / filename[len("package://") :]]
    else:
        candidates = [folder / filename]
    return next((c.resolve() for c in candidates if c.is_file()), None)


def read_urdf_tree(path: str | Path) -> UrdfTree:
    """Parse ``path``; ``ValueError`` naming the file if it is not a single-rooted URDF tree."""
    source = Path(path)
    try:
        root = ElementTree.parse(source).getroot()
    except ElementTree.ParseError as exc:
        raise ValueError(f"{source}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise ValueError(f"{source}: the root element is <{root.tag}>, not <robot>")
    links = tuple(link.get("name", "") for link in root.findall("link"))
    joints = []
    for element in root.findall("joint"):
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None:
            raise ValueError(f"{source}: joint {element.get('name')!r} lacks <parent> or <child>")
        kind = element.get("type", "")
        limit = element.find("limit")
        bounds = (-math.inf, math.inf)
        if kind in ("revolute", "prismatic") and limit is not None:
            bounds = (float(limit.get("lower", 0.0)), float(limit.get("upper", 0.0)))
        joints.append(
            UrdfJoint(
                element.get("name", ""),
                kind,
                parent.get("link", ""),
                child.get("link", ""),
                *bounds,
            )
        )
    children = {j.child for j in joints}
    roots = [link for link in links if link not in children]
    if len(roots) != 1:
        raise ValueError(f"{source}: expected one root link, found {roots}")
    meshes = []
    for mesh in root.findall("link/collision/geometry/mesh"):
        found = _mesh_path(mesh.get("filename", ""), source.parent)
        if found is not None and found not in meshes:
            meshes.append(found)
    return UrdfTree(root.get("name", ""), links, tuple(joints), roots[0], tuple(meshes))
