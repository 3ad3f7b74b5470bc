"""Synthetic outdoor scenes ([S] §6): objects on flat ground in a square world, as JSON files.

A scene file holds::

    {
      "schema_version": 1,
      "name": "outdoor_high",
      "description": "...",
      "size": 40.0,
      "objects": [
        {"name": "table_0", "kind": "table", "position": [x, y], "yaw": 0.3,
         "geometry": [...world-frame primitives, see envs.scenes.geometry...]}
      ],
      "survey": [[x, y], ...]
    }

World frame: x east, y north, z up, metres, radians; the ground is the plane z = 0 over
``[0, size] x [0, size]``. ``survey`` is the path (waypoints, metres) the lidar robot drives to
observe the scene ([S] Fig. 7). Every field is validated; unknown keys are errors that name their
path. Shipped scenes live next to this module and load by name.
"""

from __future__ import annotations

import functools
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

from envs.atomic_files import write_text_atomic
from envs.json_files import read_validated
from envs.outdoor.objects import KINDS, build_object, footprint_radius, place
from envs.scenes.geometry import Primitive, scene_mesh

__all__ = [
    "GROUND",
    "OutdoorObject",
    "OutdoorScene",
    "generate_scene",
    "load_outdoor_scene",
    "shipped_outdoor_scenes",
    "survey_path",
]

SCHEMA_VERSION = 1
GROUND = -1  # label of ground points and faces
_SCENE_KEYS = {"schema_version", "name", "description", "size", "objects", "survey"}
_OBJECT_KEYS = {"name", "kind", "position", "yaw", "geometry"}
_PRIMITIVE_KEYS = {"kind", "size", "radius", "height", "position", "rpy", "label"}


def _unknown(entry: Mapping[str, Any], allowed: set[str], where: str) -> None:
    for key in entry:
        if key not in allowed:
            raise ValueError(f"{where}.{key}: unknown key (allowed: {sorted(allowed)})")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _xy(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ValueError(f"{where} must be a list [x, y] of 2 numbers, got {value!r}")
    return (_number(value[0], f"{where}[0]"), _number(value[1], f"{where}[1]"))


@dataclass(frozen=True)
class OutdoorObject:
    """One object: ``name`` (unique), ``kind`` (one of :data:`envs.outdoor.objects.KINDS`),
    ground position (x, y) and yaw of its frame (m, rad), and its world-frame primitives."""

    name: str
    kind: str
    position: tuple[float, float]
    yaw: float
    primitives: tuple[Primitive, ...]

    @functools.cached_property
    def radius(self) -> float:
        """Horizontal radius (m) of the object about its position."""
        return footprint_radius(self.primitives, self.position)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "position": list(self.position),
            "yaw": self.yaw,
            "geometry": [p.to_dict() for p in self.primitives],
        }

    @classmethod
    def from_dict(cls, entry: Any, where: str) -> OutdoorObject:
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where} must be an object")
        _unknown(entry, _OBJECT_KEYS, where)
        name = entry.get("name")
        if not isinstance(name, str) or not name:
            raise ValueError(f"{where}.name must be a non-empty string, got {name!r}")
        kind = entry.get("kind")
        if kind not in KINDS:
            raise ValueError(f"{where}.kind must be one of {sorted(KINDS)}, got {kind!r}")
        geometry = entry.get("geometry")
        if not isinstance(geometry, list) or not geometry:
            raise ValueError(f"{where}.geometry must be a non-empty list of primitives")
        prims = []
        for i, g in enumerate(geometry):
            at = f"{where}.geometry[{i}]"
            if isinstance(g, Mapping):
                _unknown(g, _PRIMITIVE_KEYS, at)
            prim = Primitive.from_dict(g, at)
            # Points are labelled by object, so a primitive cannot claim another object's name.
            prims.append(Primitive(prim.kind, prim.dimensions, prim.position, prim.rpy, name))
        return cls(
            name,
            kind,
            _xy(entry.get("position"), f"{where}.position"),
            _number(entry.get("yaw", 0.0), f"{where}.yaw"),
            tuple(prims),
        )


@dataclass(frozen=True)
class OutdoorScene:
    """Objects on the ground plane of a ``size`` x ``size`` m world and the survey path (M, 2)."""

    name: str
    description: str
    size: float
    objects: tuple[OutdoorObject, ...]
    survey: NDArray[np.float64]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the world, metres."""
        return (0.0, 0.0, self.size, self.size)

    def mesh(self, ground_margin: float = 10.0) -> tuple[trimesh.Trimesh, NDArray[np.int64]]:
        """World mesh of the objects and a ground slab (top face at z = 0, reaching
        ``ground_margin`` m beyond the world) and each face's object index (:data:`GROUND` for
        the ground)."""
        if not self.objects:
            raise ValueError("the scene has no objects")
        prims = [p for o in self.objects for p in o.primitives]
        owner_of = np.concatenate(
            [np.full(len(o.primitives), i) for i, o in enumerate(self.objects)]
        )
        side = self.size + 2 * ground_margin
        centre = (self.size / 2, self.size / 2, -0.05)
        ground = Primitive("box", (side, side, 0.1), centre, (0.0, 0.0, 0.0), "ground")
        mesh, owner = scene_mesh([*prims, ground])
        labels = np.where(owner < len(prims), owner_of[np.minimum(owner, len(prims) - 1)], GROUND)
        return mesh, labels.astype(np.int64)

    def subset(self, n_objects: int, name: str | None = None) -> OutdoorScene:
        """The scene with only its first ``n_objects`` objects and their survey path."""
        if not 1 <= n_objects <= len(self.objects):
            raise ValueError(f"n_objects must be in 1..{len(self.objects)}, got {n_objects}")
        objects = self.objects[:n_objects]
        return OutdoorScene(
            name or f"{self.name}_{n_objects}",
            f"first {n_objects} objects of {self.name}",
            self.size,
            objects,
            survey_path(objects, self.size),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.name,
            "description": self.description,
            "size": self.size,
            "objects": [o.to_dict() for o in self.objects],
            "survey": self.survey.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Any) -> OutdoorScene:
        if not isinstance(data, Mapping):
            raise ValueError("an outdoor scene must be a JSON object")
        _unknown(data, _SCENE_KEYS, "scene")
        if data.get("schema_version") != SCHEMA_VERSION:
            got = data.get("schema_version")
            raise ValueError(f"scene.schema_version must be {SCHEMA_VERSION}, got {got!r}")
        name = data.get("name")
        if not isinstance(name, str) or not name:
            raise ValueError(f"scene.name must be a non-empty string, got {name!r}")
        size = _number(data.get("size"), "scene.size")
        if size <= 0:
            raise ValueError(f"scene.size must be > 0 metres, got {size}")
        entries = data.get("objects")
        if not isinstance(entries, list) or not entries:
            raise ValueError("scene.objects must be a non-empty list")
        objects = tuple(
            OutdoorObject.from_dict(e, f"scene.objects[{i}]") for i, e in enumerate(entries)
        )
        names = [o.name for o in objects]
        if len(set(names)) != len(names):
            raise ValueError(f"scene.objects: object names must be unique, got {names}")
        survey = data.get("survey")
        if not isinstance(survey, list) or not survey:
            raise ValueError("scene.survey must be a non-empty list of [x, y] waypoints")
        path = np.array([_xy(p, f"scene.survey[{i}]") for i, p in enumerate(survey)])
        return cls(name, str(data.get("description", "")), size, objects, path)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the scene file (JSON) atomically."""
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1) + "\n")


# Kinds a campus scene draws from; every kind appears once before any repeats.
DEFAULT_MIX = ("table", "chair", "bench", "bin", "tree", "pole", "bike", "motorbike", "box")


def generate_scene(
    n_objects: int,
    seed: int,
    size: float = 40.0,
    gap: float = 1.5,
    margin: float = 3.0,
    kinds: tuple[str, ...] = DEFAULT_MIX,
    name: str | None = None,
) -> OutdoorScene:
    """A seeded scene of ``n_objects`` objects placed uniformly at random without overlap.

    Kinds cycle through a seeded shuffle of ``kinds``. Objects keep ``gap`` m between their
    footprints (horizontal radii) and ``margin`` m from the world's edge; the survey path is
    :func:`survey_path`. The same arguments always give the same scene.
    """
    if n_objects < 1:
        raise ValueError(f"n_objects must be >= 1, got {n_objects}")
    if not (np.isfinite(size) and size > 0):
        raise ValueError(f"size must be finite and > 0 metres, got {size!r}")
    for field, value in (("gap", gap), ("margin", margin)):
        if not (np.isfinite(value) and value >= 0):
            raise ValueError(f"{field} must be finite and >= 0 metres, got {value!r}")
    if 2 * margin >= size:
        raise ValueError(f"margin {margin} leaves no room in a {size} m world")
    if not kinds or any(k not in KINDS for k in kinds):
        raise ValueError(f"kinds must be a non-empty subset of {sorted(KINDS)}, got {kinds!r}")
    rng = np.random.default_rng(seed)
    order = [kinds[i] for i in rng.permutation(len(kinds))]
    objects: list[OutdoorObject] = []
    for k in range(n_objects):
        kind = order[k % len(order)]
        parts = build_object(kind, rng)
        for _ in range(10_000):
            x, y = rng.uniform(margin, size - margin, size=2)
            yaw = float(rng.uniform(-np.pi, np.pi))
            obj = OutdoorObject(
                f"{kind}_{k}",
                kind,
                (float(x), float(y)),
                yaw,
                place(parts, x, y, yaw, f"{kind}_{k}"),
            )
            r = obj.radius
            if all(
                np.hypot(x - o.position[0], y - o.position[1]) >= r + o.radius + gap
                for o in objects
            ):
                objects.append(obj)
                break
        else:
            raise ValueError(f"could not place {n_objects} objects in {size} m with gap {gap} m")
    survey = survey_path(objects, size)
    desc = f"{n_objects} objects, seed {seed}, generated by envs.outdoor.generate_scene"
    return OutdoorScene(name or f"outdoor_{n_objects}_s{seed}", desc, size, tuple(objects), survey)


def survey_path(
    objects: list[OutdoorObject] | tuple[OutdoorObject, ...],
    size: float,
    lanes: int = 5,
    step: float = 3.0,
    clearance: float = 0.6,
) -> NDArray[np.float64]:
    """Serpentine survey path (M, 2): ``lanes`` east-west lanes across the world, a waypoint every
    ``step`` m, leaving out waypoints within ``clearance`` m of an object's footprint (so the
    lidar never starts inside an object)."""
    ys = (np.arange(lanes) + 0.5) * size / lanes
    xs = np.arange(step / 2, size, step)
    pts = []
    for i, y in enumerate(ys):
        for x in xs if i % 2 == 0 else xs[::-1]:
            if all(
                np.hypot(x - o.position[0], y - o.position[1]) > o.radius + clearance
                for o in objects
            ):
                pts.append((x, y))
    return np.array(pts, dtype=np.float64)


def shipped_outdoor_scenes() -> tuple[str, ...]:
    """Names of the outdoor scene files shipped in this package."""
    folder = importlib.resources.files("envs.outdoor")
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json")))


def load_outdoor_scene(name_or_path: str | os.PathLike[str]) -> OutdoorScene:
    """A shipped outdoor scene by name, or a scene file by path; errors name file and field."""
    candidate = Path(name_or_path)
    if candidate.suffix != ".json":
        names = shipped_outdoor_scenes()
        if str(name_or_path) not in names:
            raise ValueError(f"unknown outdoor scene {str(name_or_path)!r}; shipped: {names}")
        candidate = Path(str(importlib.resources.files("envs.outdoor") / f"{name_or_path}.json"))
    return read_validated(candidate, OutdoorScene.from_dict)
