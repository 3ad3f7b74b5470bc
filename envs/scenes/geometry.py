"""Static scene geometry from primitives, loaded from JSON scene files.

A scene file is a JSON object; its ``"geometry"`` list holds primitives in the world frame
(x forward, y left, z up; metres, radians)::

    {"kind": "box", "size": [sx, sy, sz], "position": [x, y, z], "rpy": [r, p, y],
     "label": "wall"}
    {"kind": "cylinder", "radius": r, "height": h, "position": [x, y, z], "label": "valve"}

A cylinder's axis is its local z axis; ``rpy`` is optional (default zero) and ``label`` names
the object so metrics can ask about it (e.g. when the valve was first seen). Any other key is an
error (a cylinder has no ``size``, a box no ``radius``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from envs.json_files import check_keys, require_object
from envs.scenes.validation import positive, vector

PRIMITIVE_KINDS = ("box", "cylinder")
# Fields each kind accepts (any other key is an error naming its path).
PRIMITIVE_KEYS = {
    "box": ("kind", "size", "position", "rpy", "label"),
    "cylinder": ("kind", "radius", "height", "position", "rpy", "label"),
}
CYLINDER_SECTIONS = 32


@dataclass(frozen=True)
class Primitive:
    """One solid of the static scene.

    Attributes:
        kind: ``"box"`` or ``"cylinder"``.
        dimensions: box edge lengths (sx, sy, sz) or cylinder (radius, height), metres.
        position: (3,) centre in the world frame, metres.
        rpy: (3,) roll, pitch, yaw of the solid in the world frame, radians.
        label: object name (several primitives may share one).
    """

    kind: str
    dimensions: tuple[float, ...]
    position: tuple[float, float, float]
    rpy: tuple[float, float, float]
    label: str

    @classmethod
    def from_dict(cls, entry: Any, where: str) -> Primitive:
        """Validated primitive from a scene-file entry; errors name ``where`` and the field."""
        entry = require_object(entry, where)
        kind = entry.get("kind")
        if kind not in PRIMITIVE_KINDS:
            raise ValueError(f"{where}.kind must be one of {PRIMITIVE_KINDS}, got {kind!r}")
        check_keys(entry, PRIMITIVE_KEYS[kind], where, required=("position",))
        if kind == "box":
            size = vector(entry, "size", where, 3)
            if not np.all(size > 0):
                raise ValueError(f"{where}.size must be positive, got {entry['size']!r}")
            dimensions = tuple(float(s) for s in size)
        else:
            dimensions = (positive(entry, "radius", where), positive(entry, "height", where))
        label = entry.get("label", kind)
        if not isinstance(label, str) or not label:
            raise ValueError(f"{where}.label must be a non-empty string, got {label!r}")
        position = vector(entry, "position", where, 3)
        rpy = vector(entry, "rpy", where, 3, default=(0.0, 0.0, 0.0))
        return cls(kind, dimensions, tuple(position), tuple(rpy), label)

    def to_dict(self) -> dict[str, Any]:
        """The scene-file entry of this primitive."""
        entry: dict[str, Any] = {"kind": self.kind}
        if self.kind == "box":
            entry["size"] = list(self.dimensions)
        else:
            entry["radius"], entry["height"] = self.dimensions
        entry.update(position=list(self.position), rpy=list(self.rpy), label=self.label)
        return entry

    def mesh(self) -> trimesh.Trimesh:
        """Watertight triangle mesh of the primitive in the world frame."""
        if self.kind == "box":
            mesh = trimesh.creation.box(extents=self.dimensions)
        else:
            radius, height = self.dimensions
            mesh = trimesh.creation.cylinder(radius, height, sections=CYLINDER_SECTIONS)
        transform = np.eye(4)
        transform[:3, :3] = Rotation.from_euler("xyz", self.rpy).as_matrix()
        transform[:3, 3] = self.position
        mesh.apply_transform(transform)
        return mesh


def parse_geometry(entries: Any, where: str = "geometry") -> tuple[Primitive, ...]:
    """Validated primitives of a scene file's ``geometry`` list."""
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{where} must be a non-empty list of primitives")
    return tuple(Primitive.from_dict(e, f"{where}[{i}]") for i, e in enumerate(entries))


def scene_mesh(primitives: Sequence[Primitive]) -> tuple[trimesh.Trimesh, NDArray[np.int64]]:
    """One mesh of all primitives and, per face, the index of the primitive it came from."""
    meshes = [p.mesh() for p in primitives]
    owner = np.concatenate([np.full(len(m.faces), i, dtype=np.int64) for i, m in enumerate(meshes)])
    return trimesh.util.concatenate(meshes), owner
