"""Placement configuration: candidate generation, variable bounds, coverage and optimiser settings.

A configuration is JSON (see ``placement/default_config.json``, the shipped robot's designer
choices). :func:`load_config` validates every field and names the bad one. Angles are in degrees
in the file and radians in the dataclasses; lengths are metres.

The robot is an input: the ``robot`` field (a robot description file, relative to the config
file) or ``load_config(..., robot=...)`` (the command line's ``--robot``, which wins); neither
means the shipped robot. Fields the config leaves out come from the description: symmetry
planes, reference posture, end-effectors (each limb's end-effector link and contact point),
excluded links, candidate spacing, the contact tolerance (``self_hit_tolerance``) and the
symmetry tolerance; optimisation tasks default to one ``posture:NAME`` task per posture for a
robot other than the shipped one.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from envs.json_files import read_validated
from envs.robots.description import RobotDescription, load_description, shipped_description
from envs.robots.fields import is_number as _is_number
from envs.robots.urdf_tree import read_urdf_tree

FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
PLANES = ("x", "y", "z")
DEFAULT_CONFIG_PATH = Path(__file__).with_name("default_config.json")
CANDIDATE_FIELDS = ("excluded_links", "excluded_faces", "manual", "spacing", "clearance")


@dataclass(frozen=True)
class ManualCandidate:
    """A designer-added mount: link, point (3,) in the link frame (m), outward normal (3,)."""

    link: str
    position: tuple[float, float, float]
    normal: tuple[float, float, float]


@dataclass(frozen=True)
class CandidateConfig:
    """How candidate mounts are generated.

    Attributes:
        excluded_links: ``fnmatch`` patterns of links that carry no sensors.
        excluded_faces: (link pattern, face) pairs; face is one of :data:`FACES` (link frame).
        manual: designer-added candidates (they bypass the exclusions).
        spacing: grid spacing on a face (m); ``None`` uses the sensor body's largest
            centre-to-edge distance.
        clearance: the optical centre sits this far (m) outside the link surface, so rays
            leaving the sensor do not start on the surface they are mounted on.
    """

    excluded_links: tuple[str, ...] = ()
    excluded_faces: tuple[tuple[str, str], ...] = ()
    manual: tuple[ManualCandidate, ...] = ()
    spacing: float | None = None
    clearance: float = 0.005


@dataclass(frozen=True)
class EndEffector:
    """An end-effector whose contact point is a task point: name, link, point (3,) in link frame."""

    name: str
    link: str
    point: tuple[float, float, float]


@dataclass(frozen=True)
class PlacementConfig:
    """Everything the placement pipeline needs besides the robot and the tasks.

    Attributes:
        robot: absolute path of the robot description file; ``None`` is the shipped robot.
        candidates: candidate generation settings.
        angle_bounds: (roll, pitch, yaw) bounds (rad) relative to the face orientation; a bound
            of zero width fixes that angle (it is then not an optimisation variable).
        symmetry_planes: planes of the canonical frame (x forward, y left, z up; ``"x"`` is the
            plane x = 0) the design mirrors in.
        reference_posture: name of a symmetric posture of the robot's description.
        end_effectors: task-point definitions.
        sphere_points, sphere_radius, sphere_seed: the spherical coverage sample.
        alpha: penalty weight of task coverage in objective (2).
        self_hit_tolerance: hits on an end-effector's own link this close (m) to its task point
            do not occlude it; ``None`` = from the end-effectors' collision geometry (see
            :func:`placement.pipeline.resolve_tolerances`).
        symmetry_tolerance: mirror images of candidates match within this distance (m);
            ``None`` = scaled to the robot (see :mod:`placement.symmetry`).
        move_tolerance: an end-effector moved between configurations if its point moved more (m).
        optimisation_tasks, evaluation_tasks: task names (files under ``placement/tasks``).
    """

    robot: str | None = None
    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    angle_bounds: tuple[tuple[float, float], ...] = (
        (0.0, 0.0),
        (math.radians(-65.0), math.radians(65.0)),
        (math.radians(-10.0), math.radians(10.0)),
    )
    symmetry_planes: tuple[str, ...] = ("x", "y")
    reference_posture: str = "zero"
    end_effectors: tuple[EndEffector, ...] = ()
    sphere_points: int = 2000
    sphere_radius: float = 10.0
    sphere_seed: int = 0
    alpha: float = 1.0e4
    self_hit_tolerance: float | None = 0.03
    symmetry_tolerance: float | None = 1e-4
    move_tolerance: float = 0.01
    optimisation_tasks: tuple[str, ...] = ("wheeled", "manipulation", "crawl", "ladder")
    evaluation_tasks: tuple[str, ...] = ()


def _require(data: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if key not in data:
        raise ValueError(f"{where}: missing field '{key}'")
    value = data[key]
    if not isinstance(value, kind) or isinstance(value, bool) and bool not in _tuple(kind):
        names = "/".join(k.__name__ for k in _tuple(kind))
        raise ValueError(f"{where}.{key} must be {names}, got {value!r}")
    return value


def _tuple(kind: type | tuple[type, ...]) -> tuple[type, ...]:
    return kind if isinstance(kind, tuple) else (kind,)


def _vector(value: Any, n: int, where: str) -> tuple[float, ...]:
    ok = isinstance(value, list) and len(value) == n
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    if not ok or not all(math.isfinite(v) for v in value):
        raise ValueError(f"{where} must be a list of {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ValueError(f"{where} must be a list of non-empty strings, got {value!r}")
    return tuple(value)


def _candidates(data: Any, robot: RobotDescription, links: tuple[str, ...]) -> CandidateConfig:
    where = "candidates"
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be an object")
    unknown = sorted(set(data) - set(CANDIDATE_FIELDS))
    if unknown:
        raise ValueError(f"unknown {where} fields {unknown}; allowed: {sorted(CANDIDATE_FIELDS)}")
    faces = []
    for i, entry in enumerate(data.get("excluded_faces", [])):
        at = f"{where}.excluded_faces[{i}]"
        if not isinstance(entry, Mapping):
            raise ValueError(f"{at} must be an object with 'link' and 'face'")
        link = _require(entry, "link", str, at)
        face = _require(entry, "face", str, at)
        if face not in FACES:
            raise ValueError(f"{at}.face must be one of {FACES}, got {face!r}")
        faces.append((link, face))
    manual = []
    for i, entry in enumerate(data.get("manual", [])):
        at = f"{where}.manual[{i}]"
        if not isinstance(entry, Mapping):
            raise ValueError(f"{at} must be an object with 'link', 'position', 'normal'")
        normal = _vector(entry.get("normal"), 3, f"{at}.normal")
        if math.hypot(*normal) < 1e-9:
            raise ValueError(f"{at}.normal must be non-zero")
        position = _vector(entry.get("position"), 3, f"{at}.position")
        manual.append(ManualCandidate(_link(entry, at, links), position, normal))
    spacing = data.get("spacing", robot.candidate_spacing)
    if spacing is not None and not (_is_number(spacing) and spacing > 0):
        raise ValueError(f"{where}.spacing must be a positive number (m) or null, got {spacing!r}")
    clearance = data.get("clearance", 0.005)
    if not (_is_number(clearance) and 0 <= clearance < 0.1):
        raise ValueError(f"{where}.clearance must be a number in [0, 0.1) m, got {clearance!r}")
    return CandidateConfig(
        excluded_links=_strings(
            data.get("excluded_links", list(robot.excluded_links)), f"{where}.excluded_links"
        ),
        excluded_faces=tuple(faces),
        manual=tuple(manual),
        spacing=None if spacing is None else float(spacing),
        clearance=float(clearance),
    )


def _link(entry: Mapping[str, Any], where: str, links: tuple[str, ...]) -> str:
    """``entry["link"]``, a link of the robot's URDF; the error names the field and the links."""
    link = _require(entry, "link", str, where)
    if link not in links:
        raise ValueError(f"{where}.link: unknown link {link!r}; the robot's links: {list(links)}")
    return link


def robot_description(path: str | None) -> RobotDescription:
    """The description at ``path`` (a config's :attr:`PlacementConfig.robot`), else shipped."""
    return shipped_description() if path is None else load_description(path)


def config_from_dict(
    data: Any, folder: Path | None = None, robot: str | os.PathLike[str] | None = None
) -> PlacementConfig:
    """Validated :class:`PlacementConfig` from parsed JSON; errors name the bad field.

    ``folder`` resolves a relative ``robot`` field (default: the working directory); ``robot``
    (a description file) replaces the field.
    """
    if not isinstance(data, Mapping):
        raise ValueError("a placement config must be a JSON object")
    if robot is None and "robot" in data:
        if not isinstance(data["robot"], str) or not data["robot"]:
            raise ValueError(f"robot must be a robot description file, got {data['robot']!r}")
        robot = (folder or Path.cwd()) / data["robot"]
    robot_path = None if robot is None else str(Path(robot).resolve())
    description = robot_description(robot_path)
    links = read_urdf_tree(description.urdf).links
    # The file gives bounds in degrees as angle_bounds_deg; the radian field is not a file field
    # (accepting it would drop it silently, or take degrees for radians).
    known = (set(PlacementConfig.__dataclass_fields__) - {"angle_bounds"}) | {"angle_bounds_deg"}
    if "angle_bounds" in data:
        raise ValueError(
            "angle_bounds is not a config field: give angle_bounds_deg "
            '{"roll": [low, high], "pitch": [low, high], "yaw": [low, high]} in degrees'
        )
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"unknown config fields {unknown}; allowed: {sorted(known)}")
    bounds_deg = data.get(
        "angle_bounds_deg", {"roll": [0, 0], "pitch": [-65, 65], "yaw": [-10, 10]}
    )
    if not isinstance(bounds_deg, Mapping) or set(bounds_deg) != {"roll", "pitch", "yaw"}:
        raise ValueError("angle_bounds_deg must be an object with keys roll, pitch, yaw")
    bounds = []
    for name in ("roll", "pitch", "yaw"):
        low, high = _vector(bounds_deg[name], 2, f"angle_bounds_deg.{name}")
        if not -180 <= low <= high <= 180:
            raise ValueError(f"angle_bounds_deg.{name} must satisfy -180 <= low <= high <= 180")
        bounds.append((math.radians(low), math.radians(high)))
    planes = _strings(
        data.get("symmetry_planes", list(description.symmetry_planes)), "symmetry_planes"
    )
    for plane in planes:
        if plane not in PLANES:
            raise ValueError(f"symmetry_planes entries must be one of {PLANES}, got {plane!r}")
    posture = data.get("reference_posture", description.reference_posture)
    if not isinstance(posture, str) or posture not in description.postures:
        raise ValueError(
            f"reference_posture must be one of {sorted(description.postures)} (the postures of "
            f"{description.name}), got {posture!r}"
        )
    effectors = []
    entries = data.get(
        "end_effectors",
        [
            {"name": limb.name, "link": limb.end_effector, "point": list(limb.contact_point)}
            for limb in description.limbs
        ],
    )
    if not isinstance(entries, list):
        raise ValueError(f"end_effectors must be a list of objects, got {entries!r}")
    for i, entry in enumerate(entries):
        at = f"end_effectors[{i}]"
        if not isinstance(entry, Mapping):
            raise ValueError(f"{at} must be an object with 'name', 'link', 'point'")
        name = _require(entry, "name", str, at)
        if name in (e.name for e in effectors):
            raise ValueError(
                f"{at}.name {name!r} repeats an earlier end-effector; names must be unique"
            )
        effectors.append(
            EndEffector(
                name,
                _link(entry, at, links),
                _vector(entry.get("point"), 3, f"{at}.point"),
            )
        )
    numbers: dict[str, Any] = {
        "self_hit_tolerance": description.contact_tolerance,
        "symmetry_tolerance": description.symmetry_tolerance,
    }
    for key, kind, low in (
        ("sphere_points", int, 1),
        ("sphere_radius", (int, float), 1e-9),
        ("sphere_seed", int, 0),
        ("alpha", (int, float), 1.0),
        ("self_hit_tolerance", (int, float), 0.0),
        ("symmetry_tolerance", (int, float), 1e-9),
        ("move_tolerance", (int, float), 1e-9),
    ):
        if key in data:
            value = _require(data, key, kind, "config")
            if not _is_number(value):
                raise ValueError(f"config.{key} must be a finite number, got {value!r}")
            if not value >= low:
                raise ValueError(f"config.{key} must be >= {low}, got {value!r}")
            numbers[key] = value
    shipped_tasks = list(PlacementConfig.optimisation_tasks)
    default_tasks = (
        shipped_tasks if robot_path is None else [f"posture:{p}" for p in description.postures]
    )
    return PlacementConfig(
        robot=robot_path,
        candidates=_candidates(data.get("candidates", {}), description, links),
        angle_bounds=tuple(bounds),
        symmetry_planes=planes,
        reference_posture=posture,
        end_effectors=tuple(effectors),
        optimisation_tasks=_strings(
            data.get("optimisation_tasks", default_tasks),
            "optimisation_tasks",
        ),
        evaluation_tasks=_strings(data.get("evaluation_tasks", []), "evaluation_tasks"),
        **numbers,
    )


def load_config(
    path: str | os.PathLike[str] | None = None, robot: str | os.PathLike[str] | None = None
) -> PlacementConfig:
    """Read and validate a placement config for a robot.

    ``path`` defaults to the shipped config when no ``robot`` is given and to an empty config
    (everything from the description) when one is; ``robot`` (a description file) replaces the
    config's ``robot`` field.
    """
    if path is None and robot is not None:
        return config_from_dict({}, robot=robot)
    source = Path(path if path is not None else DEFAULT_CONFIG_PATH)
    return read_validated(source, lambda data: config_from_dict(data, source.parent, robot))
