"""Design files: which depth cameras a robot carries, on which links, in which poses.

A design file is JSON (schema version 1)::

    {
      "schema_version": 1,
      "name": "handmade-20",
      "robot": "warec_like",                                      # the description's name
      "robot_description": "../robots/aliengo.yaml",              # optional, see below
      "robot_digest": "9f2c...",                                  # its digest, see below
      "intrinsics": {...DepthCameraIntrinsics fields...},        # optional, pico flexx default
      "sensors": [
        {"name": "trunk_front", "link": "trunk",
         "position": [x, y, z],                                   # metres, link frame
         "quaternion": [qx, qy, qz, qw]}                          # camera optical frame → link
      ],
      "metadata": {...}                                           # free-form provenance
    }

The camera's optical frame follows :mod:`envs.camera` (z forward, x right, y down).

The robot: ``robot_description`` is a robot description file (:mod:`envs.robots`) as a path
relative to the design file, ``robot`` its name and ``robot_digest`` its
:meth:`~envs.robots.RobotDescription.digest`, so a design made for one robot is refused by an
edited URDF or description (:func:`design_robot` says which). Without ``robot_description``,
``robot`` names the shipped robot (``warec_like``; the digest is then optional) or, for older
files, is a path to a bare URDF. Files are validated on load; unknown keys and bad values are
errors naming the field.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.atomic_files import write_text_atomic
from envs.camera import DepthCameraIntrinsics
from envs.geometry import quaternion_to_matrix
from envs.json_files import read_validated
from envs.robots.description import RobotDescription, load_description, shipped_description

SCHEMA_VERSION = 1
DESIGN_FIELDS = (
    "schema_version",
    "name",
    "robot",
    "robot_description",
    "robot_digest",
    "intrinsics",
    "sensors",
    "metadata",
)
SENSOR_FIELDS = ("name", "link", "position", "quaternion")


@dataclass(frozen=True)
class SensorMount:
    """One camera fixed to a robot link.

    Attributes:
        name: unique sensor name.
        link: robot link the camera is attached to.
        position: (3,) optical centre in the link frame, metres.
        quaternion: (4,) rotation optical frame → link frame, (x, y, z, w), unit norm.
    """

    name: str
    link: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]

    @property
    def rotation(self) -> NDArray[np.float64]:
        """(3, 3) rotation matrix optical frame → link frame."""
        return quaternion_to_matrix(self.quaternion)

    @classmethod
    def from_dict(cls, entry: Any, where: str) -> SensorMount:
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where} must be an object, got {type(entry).__name__}")
        _no_unknown(entry, SENSOR_FIELDS, where)
        for key in ("name", "link"):
            if not isinstance(entry.get(key), str) or not entry[key]:
                raise ValueError(
                    f"{where}.{key} must be a non-empty string, got {entry.get(key)!r}"
                )
        position = _numbers(entry, "position", 3, where)
        quaternion = _numbers(entry, "quaternion", 4, where)
        norm = float(np.linalg.norm(quaternion))
        if abs(norm - 1.0) > 1e-6:
            raise ValueError(f"{where}.quaternion must have unit norm, got norm {norm:.6g}")
        return cls(entry["name"], entry["link"], tuple(position), tuple(quaternion))

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "link": self.link,
            "position": [float(v) for v in self.position],
            "quaternion": [float(v) for v in self.quaternion],
        }


def _no_unknown(entry: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    unknown = sorted(set(entry) - set(allowed))
    if unknown:
        prefix = f"{where}." if where else ""
        raise ValueError(f"{prefix}{unknown[0]}: unknown key; allowed: {list(allowed)}")


def _numbers(entry: Mapping[str, Any], key: str, n: int, where: str) -> NDArray[np.float64]:
    if key not in entry:
        raise ValueError(f"{where}: missing field '{key}'")
    try:
        value = np.asarray(entry[key], dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{where}.{key} must be a list of {n} numbers, got {entry[key]!r}"
        ) from exc
    if value.shape != (n,) or not np.all(np.isfinite(value)):
        raise ValueError(f"{where}.{key} must be a list of {n} finite numbers, got {entry[key]!r}")
    return value


@dataclass(frozen=True)
class Design:
    """A many-camera design: the robot, shared camera intrinsics and the mounted sensors.

    ``robot_description`` is an absolute path in memory (relative in the file, see the module
    docstring); ``robot_digest`` the description's digest when the design was made.
    """

    name: str
    robot: str
    sensors: tuple[SensorMount, ...]
    intrinsics: DepthCameraIntrinsics = field(default_factory=DepthCameraIntrinsics)
    metadata: Mapping[str, Any] = field(default_factory=dict)
    robot_description: str | None = None
    robot_digest: str | None = None

    def __post_init__(self) -> None:
        if not self.sensors:
            raise ValueError("sensors must list at least one sensor")
        names = [s.name for s in self.sensors]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"sensors: names must be unique, repeated: {duplicates}")

    @property
    def n_sensors(self) -> int:
        return len(self.sensors)

    def check_links(self, link_names: Iterable[str]) -> None:
        """Raise ``ValueError`` if a sensor sits on a link the robot does not have."""
        valid = set(link_names)
        for i, sensor in enumerate(self.sensors):
            if sensor.link not in valid:
                raise ValueError(
                    f"sensors[{i}].link: unknown link {sensor.link!r}; valid links: {sorted(valid)}"
                )

    @classmethod
    def from_dict(cls, data: Any, folder: Path | None = None) -> Design:
        """Validated design from the parsed JSON of a design file; ``folder`` (default: the
        working directory) resolves a relative ``robot_description``."""
        if not isinstance(data, Mapping):
            raise ValueError(f"a design must be a JSON object, got {type(data).__name__}")
        _no_unknown(data, DESIGN_FIELDS, "")
        version = data.get("schema_version")
        if version != SCHEMA_VERSION:
            raise ValueError(f"schema_version must be {SCHEMA_VERSION}, got {version!r}")
        for key in ("name", "robot"):
            if not isinstance(data.get(key), str) or not data[key]:
                raise ValueError(f"{key} must be a non-empty string, got {data.get(key)!r}")
        sensors = data.get("sensors")
        if not isinstance(sensors, list):
            raise ValueError(f"sensors must be a list, got {type(sensors).__name__}")
        intrinsics_entry = data.get("intrinsics", {})
        if not isinstance(intrinsics_entry, Mapping):
            raise ValueError("intrinsics must be an object of DepthCameraIntrinsics fields")
        try:
            # JSON has no tuples; the dataclass's vector fields are tuples.
            intrinsics = DepthCameraIntrinsics(
                **{k: tuple(v) if isinstance(v, list) else v for k, v in intrinsics_entry.items()}
            )
        except TypeError as exc:
            raise ValueError(f"intrinsics: {exc}") from exc
        metadata = data.get("metadata", {})
        if not isinstance(metadata, Mapping):
            raise ValueError("metadata must be an object")
        description = data.get("robot_description")
        digest = data.get("robot_digest")
        for key, value in (("robot_description", description), ("robot_digest", digest)):
            if value is not None and (not isinstance(value, str) or not value):
                raise ValueError(f"{key} must be a non-empty string, got {value!r}")
        if description is not None:
            if digest is None:
                raise ValueError("robot_digest: missing (a robot_description needs its digest)")
            description = str(((folder or Path.cwd()) / description).resolve())
        return cls(
            name=data["name"],
            robot=data["robot"],
            sensors=tuple(SensorMount.from_dict(s, f"sensors[{i}]") for i, s in enumerate(sensors)),
            intrinsics=intrinsics,
            metadata=dict(metadata),
            robot_description=description,
            robot_digest=digest,
        )

    def to_dict(self, folder: Path | None = None) -> dict[str, Any]:
        """File content; ``robot_description`` relative to ``folder`` (the file's folder), or
        absolute without one."""
        robot: dict[str, Any] = {"robot": self.robot}
        if self.robot_description is not None:
            relative = self.robot_description
            if folder is not None:
                relative = os.path.relpath(self.robot_description, Path(folder).resolve())
            robot["robot_description"] = Path(relative).as_posix()
        if self.robot_digest is not None:
            robot["robot_digest"] = self.robot_digest
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.name,
            **robot,
            "intrinsics": asdict(self.intrinsics),
            "sensors": [s.to_dict() for s in self.sensors],
            "metadata": dict(self.metadata),
        }


def load_design(path: str | os.PathLike[str]) -> Design:
    """Read and validate a design file; errors name the file and the bad field."""
    folder = Path(path).resolve().parent
    return read_validated(path, lambda data: Design.from_dict(data, folder))


def save_design(design: Design, path: str | os.PathLike[str]) -> Path:
    """Write ``design`` as JSON atomically (temporary file, then rename)."""
    folder = Path(path).resolve().parent
    return write_text_atomic(path, json.dumps(design.to_dict(folder), indent=2) + "\n")


def design_robot(design: Design) -> RobotDescription | Path:
    """The robot ``design`` was made for: its description (digest checked), or a bare URDF.

    Raises ``ValueError`` naming the file when the description is missing, is of another robot,
    or has changed since the design was made (an edited URDF, mesh or description).
    """
    if design.robot_description is None:
        if design.robot == shipped_description().name:
            description = shipped_description()
        elif Path(design.robot).suffix == ".urdf" and Path(design.robot).is_file():
            return Path(design.robot)
        else:
            raise ValueError(
                f"design {design.name!r}: robot {design.robot!r} is neither the shipped robot "
                f"{shipped_description().name!r} nor a URDF file, and there is no "
                "robot_description"
            )
    else:
        description = load_description(design.robot_description)
        if description.name != design.robot:
            raise ValueError(
                f"design {design.name!r}: robot {design.robot!r} but its robot_description "
                f"{design.robot_description} describes {description.name!r}"
            )
    if design.robot_digest is not None and description.digest() != design.robot_digest:
        raise ValueError(
            f"design {design.name!r}: the robot {description.name!r} has changed since the design "
            f"was made: {description.source} or its URDF {description.urdf} (or a mesh) was "
            f"edited (digest {description.digest()[:12]}..., design has "
            f"{design.robot_digest[:12]}...). Make the design again for the robot as it is."
        )
    return description
