"""Scenes: static geometry plus where and how the robot stands, loaded from JSON files.

A scene file holds::

    {
      "schema_version": 1,
      "name": "demo_stairs",
      "description": "...",
      "geometry": [...primitives, see envs.scenes.geometry...],
      "robot": {"base_position": [x, y, z], "base_yaw": 0.0, "posture": "stand"}
    }

``robot.posture`` names one of the shipped robot's postures (:data:`envs.robot.POSTURES`) or maps
joint names to angles in radians. Shipped scenes live next to this module and are found by name;
any other path to a JSON file works too.
"""

from __future__ import annotations

import importlib.resources
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from envs.robot import POSTURES, Robot
from envs.scenes.geometry import Primitive, parse_geometry, scene_mesh

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class RobotPlacement:
    """Base pose and joint angles of the robot in a scene (world frame; metres, radians)."""

    base_position: tuple[float, float, float]
    base_yaw: float
    joint_angles: Mapping[str, float]

    @classmethod
    def from_dict(cls, entry: Any, where: str = "robot") -> RobotPlacement:
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where} must be an object")
        try:
            position = np.asarray(entry.get("base_position"), dtype=np.float64)
        except (TypeError, ValueError):
            position = np.empty(0)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            got = entry.get("base_position")
            raise ValueError(f"{where}.base_position must be 3 finite numbers, got {got!r}")
        yaw = entry.get("base_yaw", 0.0)
        if isinstance(yaw, bool) or not isinstance(yaw, int | float) or not np.isfinite(yaw):
            raise ValueError(f"{where}.base_yaw must be a finite number of radians, got {yaw!r}")
        posture = entry.get("posture", "stand")
        if isinstance(posture, str):
            if posture not in POSTURES:
                raise ValueError(
                    f"{where}.posture must be one of {sorted(POSTURES)} or a joint-angle map, "
                    f"got {posture!r}"
                )
            angles = dict(POSTURES[posture].joint_angles)
        elif isinstance(posture, Mapping):
            angles = {str(k): float(v) for k, v in posture.items()}
        else:
            raise ValueError(f"{where}.posture must be a posture name or a joint-angle map")
        return cls(tuple(float(v) for v in position), float(yaw), angles)

    @property
    def base_quaternion(self) -> NDArray[np.float64]:
        """(4,) base orientation (x, y, z, w): a yaw about world z."""
        half = 0.5 * self.base_yaw
        return np.array([0.0, 0.0, np.sin(half), np.cos(half)])

    def apply(self, robot: Robot) -> None:
        """Put ``robot`` in this placement."""
        robot.set_configuration(self.base_position, self.base_quaternion, self.joint_angles)


@dataclass(frozen=True)
class Scene:
    """A named static scene and the robot's placement in it."""

    name: str
    description: str
    primitives: tuple[Primitive, ...]
    robot: RobotPlacement

    def mesh(self) -> tuple[trimesh.Trimesh, NDArray[np.int64]]:
        """World-frame mesh of the static geometry and each face's primitive index."""
        return scene_mesh(self.primitives)

    def labels(self) -> tuple[str, ...]:
        """Distinct object labels in file order."""
        return tuple(dict.fromkeys(p.label for p in self.primitives))

    @classmethod
    def from_dict(cls, data: Any) -> Scene:
        if not isinstance(data, Mapping):
            raise ValueError("a scene must be a JSON object")
        if data.get("schema_version") != SCHEMA_VERSION:
            raise ValueError(
                f"schema_version must be {SCHEMA_VERSION}, got {data.get('schema_version')!r}"
            )
        name = data.get("name")
        if not isinstance(name, str) or not name:
            raise ValueError(f"name must be a non-empty string, got {name!r}")
        if "robot" not in data:
            raise ValueError("missing field 'robot'")
        return cls(
            name=name,
            description=str(data.get("description", "")),
            primitives=parse_geometry(data.get("geometry")),
            robot=RobotPlacement.from_dict(data["robot"]),
        )


def shipped_scene_names() -> tuple[str, ...]:
    """Names of the scene files shipped in this package."""
    folder = importlib.resources.files("envs.scenes")
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json")))


def load_scene(name_or_path: str | os.PathLike[str]) -> Scene:
    """A shipped scene by name, or a scene file by path; errors name the file and field."""
    candidate = Path(name_or_path)
    if candidate.suffix != ".json":
        names = shipped_scene_names()
        if str(name_or_path) not in names:
            raise ValueError(f"unknown scene {str(name_or_path)!r}; shipped scenes: {names}")
        candidate = Path(str(importlib.resources.files("envs.scenes") / f"{name_or_path}.json"))
    try:
        data = json.loads(candidate.read_text())
    except FileNotFoundError:
        raise
    except json.JSONDecodeError as exc:
        raise ValueError(f"{candidate}: not valid JSON ({exc})") from exc
    try:
        return Scene.from_dict(data)
    except ValueError as exc:
        raise ValueError(f"{candidate}: {exc}") from exc
