"""Robot description files: the one place a robot's specifics live (SPEC §2 "Your robot").

A description (YAML or JSON, next to its URDF) names the URDF, the base frame's up and forward
axes, the limbs (joint chains root to tip, end-effector link, contact point), named postures,
symmetry planes, links that carry no sensors, and the tolerances placement uses. Example::

    name: aliengo
    urdf: pybullet_data:aliengo/aliengo.urdf   # or a path relative to this file
    up_axis: "+z"
    forward_axis: "+x"
    limbs:
      - {name: FL, joints: [FL_hip_joint, FL_upper_joint, FL_lower_joint],
         end_effector: FL_toe, contact_point: [0, 0, -0.0265]}
    postures:
      reference: {FL_hip_joint: 0.0, ...}   # radians; every movable joint, every posture
    reference_posture: reference
    symmetry_planes: [y]                    # canonical frame: x forward, y left, z up
    excluded_links: ["*_toe"]               # fnmatch patterns, each must match a link
    contact_tolerance: null                 # m; null = from the foot's collision geometry
    candidate_spacing: null                 # m; null = from the sensor body
    symmetry_tolerance: null                # m; null = scaled to the robot's size

:func:`load_description` validates every field (unknown keys are errors naming their path) and
checks joints, links and posture values against the URDF's kinematic tree.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from fnmatch import fnmatchcase
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pybullet_data  # installed with pybullet: its robots are loaded in place, never copied
import yaml
from numpy.typing import NDArray

from envs.json_files import check_keys, require_object
from envs.robots import fields
from envs.robots.urdf_tree import UrdfTree, read_urdf_tree

AXES = ("+x", "-x", "+y", "-y", "+z", "-z")
PLANES = ("x", "y", "z")
PYBULLET_DATA_PREFIXES = ("pybullet_data:", "package://pybullet_data/")
SHIPPED_DESCRIPTION = Path(__file__).resolve().parents[1] / "assets" / "warec_like.yaml"
REQUIRED = ("name", "urdf", "limbs", "postures", "reference_posture")
OPTIONAL = (
    "up_axis",
    "forward_axis",
    "symmetry_planes",
    "excluded_links",
    "contact_tolerance",
    "candidate_spacing",
    "symmetry_tolerance",
)


@dataclass(frozen=True)
class Limb:
    """One limb: revolute joints root to tip, the link that touches the ground, where it does.

    ``contact_point`` is in the end-effector link's frame, metres.
    """

    name: str
    joints: tuple[str, ...]
    end_effector: str
    contact_point: tuple[float, float, float]


@dataclass(frozen=True)
class RobotDescription:
    """A validated robot description; see the module docstring for the file format.

    Attributes:
        name: robot name (free text; not the URDF's ``<robot name>``).
        urdf: absolute URDF path.
        source: the description file, or ``None`` if built in code.
        up_axis, forward_axis: base-frame axes pointing up and forward when standing.
        limbs: the limbs, in file order.
        postures: posture name -> movable joint -> angle (rad; m if prismatic).
        reference_posture: the symmetric posture candidates and symmetry are computed in.
        symmetry_planes: mirror planes in the canonical frame (x forward, y left, z up).
        excluded_links: ``fnmatch`` patterns of links that carry no sensors.
        contact_tolerance: m; ``None`` = derived from the foot's collision geometry.
        candidate_spacing: m; ``None`` = derived from the sensor body.
        symmetry_tolerance: m; ``None`` = scaled to the robot's size.
        urdf_spec: the ``urdf`` field as written (what the digest hashes, so moving the
            checkout keeps the digest).
    """

    name: str
    urdf: Path
    source: Path | None
    up_axis: str
    forward_axis: str
    limbs: tuple[Limb, ...]
    postures: Mapping[str, Mapping[str, float]]
    reference_posture: str
    symmetry_planes: tuple[str, ...]
    excluded_links: tuple[str, ...]
    contact_tolerance: float | None
    candidate_spacing: float | None
    symmetry_tolerance: float | None = None
    urdf_spec: str = ""

    def base_to_canonical(self) -> NDArray[np.float64]:
        """(3, 3) rotation R with ``v_canonical = R @ v_base`` (canonical: x fwd, y left, z up)."""
        forward, up = axis_vector(self.forward_axis), axis_vector(self.up_axis)
        return np.array([forward, np.cross(up, forward), up])

    def limb(self, name: str) -> Limb:
        for limb in self.limbs:
            if limb.name == name:
                return limb
        raise ValueError(f"unknown limb {name!r}; limbs: {[x.name for x in self.limbs]}")

    def content(self) -> dict[str, Any]:
        """The description as file content (JSON-compatible), ``urdf`` as written."""
        return {
            "name": self.name,
            "urdf": self.urdf_spec or str(self.urdf),
            "up_axis": self.up_axis,
            "forward_axis": self.forward_axis,
            "limbs": [
                {
                    "name": limb.name,
                    "joints": list(limb.joints),
                    "end_effector": limb.end_effector,
                    "contact_point": list(limb.contact_point),
                }
                for limb in self.limbs
            ],
            "postures": {name: dict(angles) for name, angles in self.postures.items()},
            "reference_posture": self.reference_posture,
            "symmetry_planes": list(self.symmetry_planes),
            "excluded_links": list(self.excluded_links),
            "contact_tolerance": self.contact_tolerance,
            "candidate_spacing": self.candidate_spacing,
            "symmetry_tolerance": self.symmetry_tolerance,
        }

    def digest(self) -> str:
        """sha256 (hex) over the content, the URDF's bytes and its collision meshes' bytes."""
        sha = hashlib.sha256(json.dumps(self.content(), sort_keys=True).encode())
        sha.update(self.urdf.read_bytes())
        for mesh in read_urdf_tree(self.urdf).mesh_files:
            sha.update(mesh.name.encode())
            sha.update(mesh.read_bytes())
        return sha.hexdigest()


def axis_vector(axis: str) -> NDArray[np.float64]:
    """Unit vector (3,) of ``"+x"``, ``"-y"``...; ``ValueError`` listing the allowed axes."""
    fields.choice(axis, AXES, "axis")
    vector = np.zeros(3)
    vector["xyz".index(axis[1])] = 1.0 if axis[0] == "+" else -1.0
    return vector


def resolve_urdf(spec: str, folder: Path) -> Path:
    """A description's ``urdf`` field as an absolute path; ``ValueError`` if there is no file."""
    for prefix in PYBULLET_DATA_PREFIXES:
        if spec.startswith(prefix):
            path = Path(pybullet_data.getDataPath()) / spec[len(prefix) :]
            break
    else:
        path = Path(spec) if Path(spec).is_absolute() else folder / spec
    if not path.is_file():
        raise ValueError(f"urdf: no such file {str(path)!r} (from {spec!r})")
    return path.resolve()


class _StrictLoader(yaml.SafeLoader):
    """YAML loader that refuses a key given twice (PyYAML keeps the last one silently)."""


def _mapping(loader: _StrictLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    result = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            line = key_node.start_mark.line + 1
            raise ValueError(f"key {key!r} given twice (line {line})")
        result[key] = loader.construct_object(value_node, deep=True)
    return result


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def read_data_file(path: str | os.PathLike[str]) -> Any:
    """Parsed ``.json`` (JSON) or other (YAML, duplicate keys refused); errors name the file."""
    source = Path(path)
    text = source.read_text()
    try:
        if source.suffix.lower() == ".json":
            return json.loads(text)
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except (json.JSONDecodeError, yaml.YAMLError, ValueError) as exc:
        raise ValueError(f"{source}: cannot parse ({exc})") from None


def _limbs(data: Any, tree: UrdfTree) -> tuple[Limb, ...]:
    if not isinstance(data, list) or not data:
        raise ValueError(f"limbs must be a non-empty list, got {data!r}")
    movable = set(tree.movable_joints)
    limbs: list[Limb] = []
    owner: dict[str, str] = {}
    for i, entry in enumerate(data):
        where = f"limbs[{i}]"
        limb_keys = ("name", "joints", "end_effector", "contact_point")
        check_keys(require_object(entry, where), limb_keys, where, limb_keys)
        name = fields.string(entry["name"], f"{where}.name")
        if name in (limb.name for limb in limbs):
            raise ValueError(f"{where}.name {name!r} repeats an earlier limb")
        joints = fields.strings(entry["joints"], f"{where}.joints")
        if not joints:
            raise ValueError(f"{where}.joints must name at least one joint")
        for k, joint in enumerate(joints):
            if joint not in movable:
                raise ValueError(
                    f"{where}.joints[{k}]: {joint!r} is not a movable joint of the URDF; "
                    f"movable joints: {list(tree.movable_joints)}"
                )
            if joint in owner:
                raise ValueError(f"{where}.joints[{k}]: {joint!r} is in limb {owner[joint]!r}")
            owner[joint] = name
        effector = fields.string(entry["end_effector"], f"{where}.end_effector")
        if effector not in tree.links:
            raise ValueError(
                f"{where}.end_effector: unknown link {effector!r}; links: {list(tree.links)}"
            )
        # The listed joints must be every movable joint from the first one down to the tip.
        path = [j.name for j in reversed(tree.path_to_root(effector)) if j.movable]
        if joints[0] not in path or tuple(path[path.index(joints[0]) :]) != joints:
            raise ValueError(
                f"{where}.joints must be the movable joints from the first one to "
                f"{effector!r}, root to tip; the URDF's chain there is {path}"
            )
        point = fields.vector(entry["contact_point"], 3, f"{where}.contact_point")
        limbs.append(Limb(name, joints, effector, point))  # type: ignore[arg-type]
    return tuple(limbs)


def _postures(data: Any, tree: UrdfTree) -> Mapping[str, Mapping[str, float]]:
    if not isinstance(data, Mapping) or not data:
        raise ValueError("postures must be a non-empty mapping name -> {joint: radians}")
    expected = set(tree.movable_joints)
    result = {}
    for name, angles in data.items():
        where = f"postures.{name}"
        if not isinstance(angles, Mapping):
            raise ValueError(f"{where} must be a mapping joint -> angle (rad)")
        unknown = sorted(set(angles) - expected)
        if unknown:
            raise ValueError(f"{where}.{unknown[0]}: not a movable joint of the URDF")
        missing = [j for j in tree.movable_joints if j not in angles]
        if missing:
            raise ValueError(f"{where}: missing joints {missing} (every posture names every joint)")
        values = {}
        for joint in tree.movable_joints:
            value = fields.number(angles[joint], f"{where}.{joint}")
            spec = tree.joint(joint)
            lower, upper = spec.lower, spec.upper
            if lower <= upper and not lower - 1e-9 <= value <= upper + 1e-9:
                raise ValueError(
                    f"{where}.{joint} = {value} is outside the joint's limits [{lower}, {upper}]"
                )
            values[joint] = value
        result[str(name)] = MappingProxyType(values)
    return MappingProxyType(result)


def description_from_dict(data: Any, folder: Path, source: Path | None = None) -> RobotDescription:
    """Validated description from parsed content; relative URDF paths resolve in ``folder``."""
    check_keys(require_object(data, "the description"), (*REQUIRED, *OPTIONAL), "", REQUIRED)
    spec = fields.string(data["urdf"], "urdf")
    urdf = resolve_urdf(spec, folder)
    tree = read_urdf_tree(urdf)
    up = fields.choice(data.get("up_axis", "+z"), AXES, "up_axis")
    forward = fields.choice(data.get("forward_axis", "+x"), AXES, "forward_axis")
    if up[1] == forward[1]:
        raise ValueError(f"forward_axis {forward!r} must be perpendicular to up_axis {up!r}")
    postures = _postures(data["postures"], tree)
    reference = fields.choice(data["reference_posture"], tuple(postures), "reference_posture")
    planes = fields.strings(data.get("symmetry_planes", []), "symmetry_planes")
    for i, plane in enumerate(planes):
        fields.choice(plane, PLANES, f"symmetry_planes[{i}]")
    if len(set(planes)) != len(planes):
        raise ValueError(f"symmetry_planes repeats a plane: {list(planes)}")
    excluded = fields.strings(data.get("excluded_links", []), "excluded_links")
    for i, pattern in enumerate(excluded):
        if not any(fnmatchcase(link, pattern) for link in tree.links):
            raise ValueError(f"excluded_links[{i}]: {pattern!r} matches no link of the URDF")
    return RobotDescription(
        name=fields.string(data["name"], "name"),
        urdf=urdf,
        source=source,
        up_axis=up,
        forward_axis=forward,
        limbs=_limbs(data["limbs"], tree),
        postures=postures,
        reference_posture=reference,
        symmetry_planes=planes,
        excluded_links=excluded,
        contact_tolerance=fields.optional_positive(
            data.get("contact_tolerance"), "contact_tolerance"
        ),
        candidate_spacing=fields.optional_positive(
            data.get("candidate_spacing"), "candidate_spacing"
        ),
        symmetry_tolerance=fields.optional_positive(
            data.get("symmetry_tolerance"), "symmetry_tolerance"
        ),
        urdf_spec=spec,
    )


def load_description(path: str | os.PathLike[str]) -> RobotDescription:
    """Read and validate a description file; every error starts with the file's path."""
    source = Path(path).resolve()
    if not source.is_file():
        raise FileNotFoundError(f"robot description not found: {path}")
    data = read_data_file(source)
    try:
        return description_from_dict(data, source.parent, source)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


@functools.cache
def shipped_description() -> RobotDescription:
    """The shipped ``warec_like`` robot's description (``envs/assets/warec_like.yaml``)."""
    return load_description(SHIPPED_DESCRIPTION)
