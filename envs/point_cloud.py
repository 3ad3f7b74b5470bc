"""Labelled point clouds and their files (``.npz`` and binary ``.ply``).

A :class:`PointCloud` holds world-frame points (N, 3) in metres, a per-point integer label (the
index of the object a lidar ray hit, -1 for the ground; -2 where unknown) and the index of the scan
each point came from. ``.npz`` keeps all three exactly; ``.ply`` (binary little endian, the format
point-cloud viewers read) stores x, y, z as float32 with ``label`` and ``scan`` as int32
properties.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from envs.atomic_files import atomic_path

__all__ = ["UNKNOWN", "PointCloud"]

UNKNOWN = -2  # label of points whose source is not known (e.g. a cloud from elsewhere)
_PLY_FIELDS = [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("label", "<i4"), ("scan", "<i4")]
_PLY_TYPES = {"<f4": "float", "<i4": "int"}


@dataclass(frozen=True)
class PointCloud:
    """``points`` (N, 3) float64 m, ``labels`` (N,) int64, ``scans`` (N,) int64."""

    points: NDArray[np.float64]
    labels: NDArray[np.int64]
    scans: NDArray[np.int64]

    def __post_init__(self) -> None:
        pts = np.ascontiguousarray(self.points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"PointCloud.points must have shape (N, 3), got {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise ValueError("PointCloud.points must be finite")
        for name in ("labels", "scans"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.int64)
            if arr.shape != (len(pts),):
                raise ValueError(
                    f"PointCloud.{name} must have shape ({len(pts)},), got {arr.shape}"
                )
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "points", pts)

    @classmethod
    def unlabelled(cls, points: NDArray[np.float64]) -> PointCloud:
        """A cloud of ``points`` (N, 3) with unknown labels, all from scan 0."""
        n = len(points)
        return cls(points, np.full(n, UNKNOWN), np.zeros(n, dtype=np.int64))

    @classmethod
    def concatenate(cls, clouds: list[PointCloud]) -> PointCloud:
        if not clouds:
            return cls(np.zeros((0, 3)), np.zeros(0), np.zeros(0))
        return cls(
            np.concatenate([c.points for c in clouds]),
            np.concatenate([c.labels for c in clouds]),
            np.concatenate([c.scans for c in clouds]),
        )

    def __len__(self) -> int:
        return len(self.points)

    def select(self, mask: NDArray[np.bool_]) -> PointCloud:
        return PointCloud(self.points[mask], self.labels[mask], self.scans[mask])

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the cloud atomically as ``.npz`` or binary ``.ply`` (by the suffix)."""
        target = Path(path)
        if target.suffix not in (".npz", ".ply"):
            raise ValueError(f"point-cloud files end in .npz or .ply, got {target.name!r}")
        with atomic_path(target, suffix=target.suffix) as tmp:
            if target.suffix == ".npz":
                np.savez_compressed(tmp, points=self.points, labels=self.labels, scans=self.scans)
            else:
                _write_ply(tmp, self)
        return target

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> PointCloud:
        """Read a cloud written by :meth:`save` (``.ply`` files need x, y, z; label and scan
        are optional and default to unknown / 0)."""
        source = Path(path)
        if source.suffix == ".npz":
            with np.load(source) as data:
                missing = {"points", "labels", "scans"} - set(data.files)
                if missing:
                    raise ValueError(f"{source}: missing arrays {sorted(missing)}")
                return cls(data["points"], data["labels"], data["scans"])
        if source.suffix == ".ply":
            return _read_ply(source)
        raise ValueError(f"point-cloud files end in .npz or .ply, got {source.name!r}")


def _write_ply(path: Path, cloud: PointCloud) -> None:
    rows = np.empty(len(cloud), dtype=_PLY_FIELDS)
    for k, axis in enumerate("xyz"):
        rows[axis] = cloud.points[:, k]
    rows["label"], rows["scan"] = cloud.labels, cloud.scans
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(cloud)}"]
    header += [f"property {_PLY_TYPES[t]} {n}" for n, t in _PLY_FIELDS] + ["end_header", ""]
    with path.open("wb") as f:
        f.write("\n".join(header).encode("ascii"))
        f.write(rows.tobytes())


def _read_ply(path: Path) -> PointCloud:
    data = path.read_bytes()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise ValueError(f"{path}: not a PLY file")
    lines = data[:end].decode("ascii").splitlines()
    if "format binary_little_endian 1.0" not in lines:
        raise ValueError(f"{path}: only binary_little_endian PLY files are read")
    types = {"float": "<f4", "double": "<f8", "int": "<i4", "uint": "<u4", "uchar": "u1"}
    fields, count = [], None
    for line in lines:
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            count = int(words[2])
        elif words[:1] == ["property"] and count is not None:
            if words[1] not in types:
                raise ValueError(f"{path}: unsupported PLY property type {words[1]!r}")
            fields.append((words[2], types[words[1]]))
        elif words[:1] == ["element"]:
            break
    names = [n for n, _ in fields]
    if count is None or not {"x", "y", "z"} <= set(names):
        raise ValueError(f"{path}: PLY file needs a vertex element with x, y, z")
    rows = np.frombuffer(data, dtype=fields, count=count, offset=end + len(b"end_header\n"))
    points = np.stack([rows[a] for a in "xyz"], axis=1).astype(np.float64)
    labels = rows["label"] if "label" in names else np.full(count, UNKNOWN)
    scans = rows["scan"] if "scan" in names else np.zeros(count)
    return PointCloud(points, labels, scans)
