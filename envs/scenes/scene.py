"""Scenes: static geometry plus where and how the robot stands, loaded from JSON files.

A scene file holds::

    {
      "schema_version": 1,
      "name": "demo_stairs",
      "description": "...",
      "geometry": [...primitives, see envs.scenes.geometry...],
      "robot": {"base_position": [x, y, z], "base_quaternion": [0, 0, 0, 1], "posture": "stand"},
      "trajectory": {...see envs.scenes.trajectory...},
      "object_of_interest": "valve"
    }

A scene gives one of ``robot`` (a static placement; ``posture`` names one of the shipped robot's
:data:`envs.robot.POSTURES` or maps joint names to angles in radians), ``trajectory`` (the
robot's motion over the episode as keyframes) and ``motion`` (a gait along waypoints, or a
stance, generated at load time for the robot the scene is loaded for: see
:mod:`envs.scenes.scene_motion`). The robot's orientation is ``base_quaternion`` (x, y, z, w; unit
norm) or the legacy ``base_yaw`` (radians about world z), exactly one of them. Unknown keys are
errors naming their path. ``object_of_interest`` optionally names a geometry label whose
first observation is reported. Shipped scenes live next to this module and are found by name;
any other path to a JSON file works too.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from envs.json_files import check_keys, read_validated, require_object
from envs.robot import Robot
from envs.robots.description import shipped_description
from envs.scenes.geometry import Primitive, parse_geometry, scene_mesh
from envs.scenes.scene_motion import SceneMotion
from envs.scenes.trajectory import Configuration, Trajectory
from envs.scenes.validation import base_orientation, posture_angles, vector

SCHEMA_VERSION = 1
SCENE_KEYS = (
    "schema_version",
    "name",
    "description",
    "geometry",
    "robot",
    "trajectory",
    "motion",
    "object_of_interest",
)
ROBOT_KEYS = ("base_position", "base_quaternion", "base_yaw", "posture")


@dataclass(frozen=True)
class RobotPlacement:
    """Static base pose and joint angles of the robot (world frame; metres, radians).

    Attributes:
        base_position: (3,) base origin, metres.
        base_quaternion: (4,) unit (x, y, z, w) rotation of the base frame into the world frame.
        joint_angles: joint name -> angle, radians.
    """

    base_position: tuple[float, float, float]
    base_quaternion: tuple[float, float, float, float]
    joint_angles: Mapping[str, float]

    @classmethod
    def from_dict(cls, entry: Any, where: str = "robot") -> RobotPlacement:
        entry = require_object(entry, where)
        check_keys(entry, ROBOT_KEYS, where, required=("base_position",))
        position = vector(entry, "base_position", where, 3)
        quaternion = base_orientation(entry, where)
        angles = posture_angles(entry.get("posture", "stand"), f"{where}.posture")
        return cls(tuple(float(v) for v in position), tuple(float(v) for v in quaternion), angles)

    def trajectory(self) -> Trajectory:
        """This placement as a one-keyframe trajectory."""
        names = tuple(self.joint_angles)
        return Trajectory.from_arrays(
            names,
            [0.0],
            [self.base_position],
            [self.base_quaternion],
            [[self.joint_angles[n] for n in names]],
        )


@dataclass(frozen=True)
class Scene:
    """A named static scene, the robot's motion in it and its object of interest (if any)."""

    name: str
    description: str
    primitives: tuple[Primitive, ...]
    trajectory: Trajectory
    object_of_interest: str | None = None

    def mesh(self) -> tuple[trimesh.Trimesh, NDArray[np.int64]]:
        """World-frame mesh of the static geometry and each face's primitive index."""
        return scene_mesh(self.primitives)

    def labels(self) -> tuple[str, ...]:
        """Distinct object labels in file order."""
        return tuple(dict.fromkeys(p.label for p in self.primitives))

    def object_primitives(self, label: str) -> tuple[Primitive, ...]:
        """The primitives that make up the object ``label``."""
        found = tuple(p for p in self.primitives if p.label == label)
        if not found:
            raise ValueError(f"no object labelled {label!r}; labels: {self.labels()}")
        return found

    def configuration(self, time: float) -> Configuration:
        """The robot's configuration ``time`` seconds into the scene."""
        return self.trajectory.at(time)

    def apply(self, robot: Robot, time: float = 0.0) -> None:
        """Put ``robot`` in its configuration at ``time`` seconds."""
        c = self.configuration(time)
        joints = dict(zip(self.trajectory.joint_names, c.joint_angles, strict=True))
        robot.set_configuration(c.base_position, c.base_quaternion, joints)

    @classmethod
    def from_dict(
        cls,
        data: Any,
        where: str = "scene",
        robot_joints: Sequence[str] | None = None,
        robot: Any = None,
    ) -> Scene:
        """Validated scene; errors name the field's path (``scene.trajectory.keyframes[3]...``).

        ``robot_joints``: the robot's joint names; a joint the scene moves that is not one of
        them is an error naming its field (None: not checked). A ``motion`` field is generated
        for ``robot`` (a robot description; the shipped robot's if ``None``): see
        :mod:`envs.scenes.scene_motion`.
        """
        data = require_object(data, where)
        check_keys(data, SCENE_KEYS, where, required=("schema_version", "name", "geometry"))
        if data["schema_version"] != SCHEMA_VERSION:
            raise ValueError(
                f"{where}.schema_version must be {SCHEMA_VERSION}, got {data['schema_version']!r}"
            )
        name = data["name"]
        if not isinstance(name, str) or not name:
            raise ValueError(f"{where}.name must be a non-empty string, got {name!r}")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise ValueError(f"{where}.description must be a string, got {description!r}")
        given = [key for key in ("robot", "trajectory", "motion") if key in data]
        if len(given) != 1:
            raise ValueError(
                f"{where} needs exactly one of the fields 'robot', 'trajectory' and 'motion', "
                f"got {given or 'none'}"
            )
        primitives = parse_geometry(data["geometry"], f"{where}.geometry")
        if "trajectory" in data:
            trajectory = Trajectory.from_dict(data["trajectory"], f"{where}.trajectory")
        elif "motion" in data:
            motion = SceneMotion.from_dict(data["motion"], f"{where}.motion")
            description = shipped_description() if robot is None else robot
            try:
                trajectory = motion.trajectory(description, primitives)
            except ValueError as exc:  # out of reach, no ground: name the field and robot
                raise ValueError(f"{where}.motion for {description.name}: {exc}") from None
        else:
            trajectory = RobotPlacement.from_dict(data["robot"], f"{where}.robot").trajectory()
        if robot_joints is not None:
            _check_joints(data, trajectory.joint_names, robot_joints, where)
        scene = cls(name, description, primitives, trajectory, data.get("object_of_interest"))
        label = scene.object_of_interest
        if label is not None and label not in scene.labels():
            raise ValueError(
                f"{where}.object_of_interest {label!r} is not a geometry label; "
                f"labels: {scene.labels()}"
            )
        return scene

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "name": self.name,
            "description": self.description,
            "geometry": [p.to_dict() for p in self.primitives],
            "trajectory": self.trajectory.to_dict(),
        }
        if self.object_of_interest is not None:
            data["object_of_interest"] = self.object_of_interest
        return data


def _check_joints(
    data: Mapping[str, Any], names: Sequence[str], robot_joints: Sequence[str], where: str
) -> None:
    """Raise naming the field of the first joint in ``names`` the robot does not have."""
    known = set(robot_joints)
    for i, name in enumerate(names):
        if name in known:
            continue
        if "trajectory" in data:
            field = f"{where}.trajectory.joint_names[{i}]"
        elif isinstance(data["robot"].get("posture", "stand"), str):
            field = f"{where}.robot.posture ({data['robot'].get('posture', 'stand')!r})"
        else:
            field = f"{where}.robot.posture[{name!r}]"
        raise ValueError(
            f"{field}: the robot has no joint {name!r}; its joints: {', '.join(robot_joints)}"
        )


def shipped_scene_names() -> tuple[str, ...]:
    """Names of the scene files shipped in this package."""
    folder = importlib.resources.files("envs.scenes")
    return tuple(
        sorted(
            p.name[:-5]
            for p in folder.iterdir()
            if p.name.endswith(".json") and not p.name.endswith(".schema.json")
        )
    )


def scene_path(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a shipped scene name, or ``name_or_path`` itself if it ends in ``.json``."""
    candidate = Path(name_or_path)
    if candidate.suffix == ".json":
        return candidate
    names = shipped_scene_names()
    if str(name_or_path) not in names:
        raise ValueError(f"unknown scene {str(name_or_path)!r}; shipped scenes: {names}")
    return Path(str(importlib.resources.files("envs.scenes") / f"{name_or_path}.json"))


def read_scene(
    name_or_path: str | os.PathLike[str],
    robot_joints: Sequence[str] | None = None,
    robot: Any = None,
) -> tuple[Scene, str]:
    """A scene (see :func:`load_scene`) and the ``sha256:<hex>`` digest of its file's content.

    The digest is of the file's JSON values (key order and formatting do not count, every
    value does), read in the same pass as the scene, so stored results can be keyed by what
    the file says rather than where it lies: an edited file gets a new digest.
    """

    def parse(data: Any) -> tuple[Scene, str]:
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        scene = Scene.from_dict(data, robot_joints=robot_joints, robot=robot)
        return scene, "sha256:" + hashlib.sha256(text.encode()).hexdigest()

    return read_validated(scene_path(name_or_path), parse)


def load_scene(
    name_or_path: str | os.PathLike[str],
    robot_joints: Sequence[str] | None = None,
    robot: Any = None,
) -> Scene:
    """A shipped scene by name, or a scene file by path; errors name the file and field.

    ``robot_joints``: the robot's joint names, to check the scene's joints against; ``robot``
    (a robot description; the shipped robot's if ``None``): the robot a ``motion`` field is
    generated for.
    """
    return read_scene(name_or_path, robot_joints, robot)[0]
