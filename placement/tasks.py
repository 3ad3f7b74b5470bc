"""Tasks: sequences of whole-body configurations with per-end-effector contact flags.

A task file is JSON (schema version 1)::

    {"schema_version": 1, "name": "ladder", "robot": "warec_like",
     "joint_names": [...], "end_effectors": ["FL", "FR", "RL", "RR"],
     "cycle": false, "cycle_shift": [0, 0, 0],
     "configurations": [{"base_position": [x, y, z], "base_quaternion": [qx, qy, qz, qw],
                         "joint_angles": [...], "contacts": [true, ...]}, ...]}

``cycle`` says the task repeats: the configuration after the last is the first moved by
``cycle_shift`` (world frame, m). Task points (SPEC §4): at configuration t, the point of every
end-effector in contact that lifts off or moves (by more than a tolerance) at t + 1.

``robot`` is the robot description's name (the URDF's ``<robot name>`` for a bare URDF) and is
checked against the loaded robot, as are the joint names. Any described robot also has one
task per posture, named ``posture:NAME`` (:func:`posture_task`): standing still in it, every
end-effector in contact, so it has no task points (spherical coverage only).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.result_files import write_text
from envs.robot import Robot
from envs.robots.posing import standing_pose
from placement.config import EndEffector

SCHEMA_VERSION = 1
TASK_DIR = Path(__file__).with_name("tasks")
POSTURE_PREFIX = "posture:"
TASK_FIELDS = (
    "schema_version",
    "name",
    "robot",
    "joint_names",
    "end_effectors",
    "cycle",
    "cycle_shift",
    "metadata",
    "configurations",
)
CONFIGURATION_FIELDS = ("base_position", "base_quaternion", "joint_angles", "contacts")


@dataclass(frozen=True)
class Configuration:
    """One whole-body configuration: base pose (world), joint angles (rad), contact flags."""

    base_position: tuple[float, float, float]
    base_quaternion: tuple[float, float, float, float]
    joint_angles: tuple[float, ...]
    contacts: tuple[bool, ...]

    def apply(self, robot: Robot) -> None:
        robot.set_configuration(self.base_position, self.base_quaternion, self.joint_angles)


@dataclass(frozen=True)
class Task:
    """A named sequence of configurations (see the module docstring for the fields)."""

    name: str
    robot: str
    joint_names: tuple[str, ...]
    end_effectors: tuple[str, ...]
    configurations: tuple[Configuration, ...]
    cycle: bool = False
    cycle_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.name,
            "robot": self.robot,
            "joint_names": list(self.joint_names),
            "end_effectors": list(self.end_effectors),
            "cycle": self.cycle,
            "cycle_shift": list(self.cycle_shift),
            "metadata": dict(self.metadata),
            "configurations": [
                {
                    "base_position": [round(v, 9) for v in c.base_position],
                    "base_quaternion": [round(v, 12) for v in c.base_quaternion],
                    "joint_angles": [round(v, 9) for v in c.joint_angles],
                    "contacts": list(c.contacts),
                }
                for c in self.configurations
            ],
        }


def _floats(entry: Mapping[str, Any], key: str, n: int, where: str) -> tuple[float, ...]:
    value = entry.get(key)
    ok = isinstance(value, list) and len(value) == n
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    if not ok or not np.all(np.isfinite(value)):
        raise ValueError(f"{where}.{key} must be a list of {n} finite numbers")
    return tuple(float(v) for v in value)


def task_from_dict(data: Any) -> Task:
    """Validated task from parsed JSON; errors name the bad field."""
    if not isinstance(data, Mapping):
        raise ValueError("a task must be a JSON object")
    unknown = sorted(set(data) - set(TASK_FIELDS))
    if unknown:
        raise ValueError(f"{unknown[0]}: unknown key; allowed: {list(TASK_FIELDS)}")
    if data.get("schema_version") != SCHEMA_VERSION:
        raise ValueError(
            f"schema_version must be {SCHEMA_VERSION}, got {data.get('schema_version')!r}"
        )
    for key in ("name", "robot"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise ValueError(f"{key} must be a non-empty string, got {data.get(key)!r}")
    names = {}
    for key in ("joint_names", "end_effectors"):
        value = data.get(key)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ValueError(f"{key} must be a list of strings")
        names[key] = tuple(value)
    if not isinstance(data.get("cycle", False), bool):
        raise ValueError("cycle must be true or false")
    entries = data.get("configurations")
    if not isinstance(entries, list) or not entries:
        raise ValueError("configurations must be a non-empty list")
    configurations = []
    n_joints, n_effectors = len(names["joint_names"]), len(names["end_effectors"])
    for i, entry in enumerate(entries):
        where = f"configurations[{i}]"
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where} must be an object")
        unknown = sorted(set(entry) - set(CONFIGURATION_FIELDS))
        if unknown:
            raise ValueError(f"{where}.{unknown[0]}: unknown key; allowed: {CONFIGURATION_FIELDS}")
        quaternion = _floats(entry, "base_quaternion", 4, where)
        if abs(np.linalg.norm(quaternion) - 1) > 1e-6:
            raise ValueError(f"{where}.base_quaternion must have unit norm")
        contacts = entry.get("contacts")
        if not (
            isinstance(contacts, list)
            and len(contacts) == n_effectors
            and all(isinstance(c, bool) for c in contacts)
        ):
            raise ValueError(f"{where}.contacts must be a list of {n_effectors} booleans")
        configurations.append(
            Configuration(
                _floats(entry, "base_position", 3, where),
                quaternion,
                _floats(entry, "joint_angles", n_joints, where),
                tuple(contacts),
            )
        )
    metadata = data.get("metadata", {})
    if not isinstance(metadata, Mapping):
        raise ValueError("metadata must be an object")
    return Task(
        name=data["name"],
        robot=data["robot"],
        joint_names=names["joint_names"],
        end_effectors=names["end_effectors"],
        configurations=tuple(configurations),
        cycle=data.get("cycle", False),
        cycle_shift=_floats(data, "cycle_shift", 3, "task") if "cycle_shift" in data else (0, 0, 0),
        metadata=dict(metadata),
    )


def task_path(name: str) -> Path:
    """Path of a shipped task file."""
    return TASK_DIR / f"{name}.json"


def load_task(name_or_path: str | os.PathLike[str]) -> Task:
    """A shipped task by name or a task file by path; errors name the file and field."""
    path = Path(name_or_path)
    if path.suffix != ".json":
        path = task_path(str(name_or_path))
        if not path.is_file():
            shipped = sorted(p.stem for p in TASK_DIR.glob("*.json"))
            raise ValueError(f"unknown task {str(name_or_path)!r}; shipped tasks: {shipped}")
    try:
        return task_from_dict(json.loads(path.read_text()))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc


def save_task(task: Task, path: str | os.PathLike[str]) -> Path:
    """Write a task file atomically."""
    return write_text(path, json.dumps(task.to_dict()) + "\n")


def robot_name(robot: Robot) -> str:
    """What task and design files call ``robot``: its description's name, else the URDF's."""
    return robot.description.name if robot.description is not None else robot.name


def _joint_mismatch(names: tuple[str, ...], robot: Robot) -> str:
    """Which joint makes ``names`` differ from ``robot.joint_names`` (first one found)."""
    known = set(robot.joint_names)
    for i, name in enumerate(names):
        if name not in known:
            return f"joint_names[{i}] {name!r} is not a joint of the robot"
    missing = [j for j in robot.joint_names if j not in set(names)]
    if missing:
        return f"joint_names lacks the robot's joint {missing[0]!r}"
    for i, (name, expected) in enumerate(zip(names, robot.joint_names, strict=False)):
        if name != expected:
            return f"joint_names[{i}] is {name!r} where the robot has {expected!r} (order differs)"
    return f"joint_names has {len(names)} entries, the robot {len(robot.joint_names)}"


def check_task(task: Task, robot: Robot, effectors: Sequence[EndEffector]) -> None:
    """Raise ``ValueError`` unless ``task`` fits ``robot`` and the configured end-effectors."""
    if task.robot != robot_name(robot):
        raise ValueError(
            f"task {task.name!r} is for robot {task.robot!r}, not the loaded {robot_name(robot)!r}"
        )
    if task.joint_names != robot.joint_names:
        raise ValueError(f"task {task.name!r}: {_joint_mismatch(task.joint_names, robot)}")
    wanted = tuple(e.name for e in effectors)
    if task.end_effectors != wanted:
        raise ValueError(
            f"task {task.name!r}: end_effectors {list(task.end_effectors)} differ from the "
            f"configured {list(wanted)}"
        )
    for i, e in enumerate(effectors):
        if e.link not in robot.link_names:
            raise ValueError(
                f"end_effectors[{i}].link: unknown link {e.link!r}; links: {list(robot.link_names)}"
            )


def posture_task(robot: Robot, posture: str, effectors: Sequence[EndEffector]) -> Task:
    """``posture:NAME``: one configuration standing in the posture, all end-effectors down."""
    position, quaternion, angles = standing_pose(robot, posture)
    configuration = Configuration(
        tuple(float(v) for v in position),
        tuple(float(v) for v in quaternion),
        tuple(float(angles[j]) for j in robot.joint_names),
        (True,) * len(effectors),
    )
    return Task(
        name=POSTURE_PREFIX + posture,
        robot=robot_name(robot),
        joint_names=robot.joint_names,
        end_effectors=tuple(e.name for e in effectors),
        configurations=(configuration,),
        metadata={"source": "placement.tasks.posture_task"},
    )


def resolve_task(name: str, robot: Robot, effectors: Sequence[EndEffector]) -> Task:
    """A ``posture:NAME`` task of ``robot``, or :func:`load_task` of a name or file."""
    if name.startswith(POSTURE_PREFIX):
        return posture_task(robot, name[len(POSTURE_PREFIX) :], effectors)
    return load_task(name)


def effector_points(
    task: Task, robot: Robot, effectors: Sequence[EndEffector]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World positions (T, E, 3) of each end-effector's link origin and of its task point.

    Motion is judged on the link origin: a planted foot may still turn about its sole (our
    inverse kinematics yaws the foot with the hip), which moves an off-centre point.
    """
    shape = (len(task.configurations), len(effectors), 3)
    origins, points = np.empty(shape), np.empty(shape)
    for t, configuration in enumerate(task.configurations):
        configuration.apply(robot)
        for e, effector in enumerate(effectors):
            origin, rotation = robot.link_pose(effector.link)
            origins[t, e] = origin
            points[t, e] = origin + rotation @ np.asarray(effector.point)
    return origins, points


def moving_effectors(
    task: Task, origins: NDArray[np.float64], tolerance: float
) -> NDArray[np.bool_]:
    """(T, E) True where an end-effector in contact at t lifts off or moves at t + 1.

    ``origins`` (T, E, 3) are the end-effector link origins (world, m).
    """
    points = origins
    contacts = np.array([c.contacts for c in task.configurations], dtype=bool)
    moving = np.zeros_like(contacts)
    if len(contacts) > 1 or task.cycle:
        if task.cycle:
            next_points = np.concatenate([points[1:], points[:1] + np.asarray(task.cycle_shift)])
            next_contacts = np.concatenate([contacts[1:], contacts[:1]])
        else:
            next_points, next_contacts = points[1:], contacts[1:]
        count = len(next_points)
        moved = np.linalg.norm(next_points - points[:count], axis=2) > tolerance
        moving[:count] = contacts[:count] & (~next_contacts | moved)
    return moving
