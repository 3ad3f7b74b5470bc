"""Conversion of :class:`~envs.occupancy.OccupancyMap` to OctoMap trees and ``.bt`` files.

The dense grid's voxels coincide with OctoMap's leaf voxels at the same resolution (the grid's
corner is snapped to a multiple of it), so each known voxel maps to exactly one OctoMap leaf.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import octomap

from envs.atomic_files import atomic_path
from envs.occupancy import OccupancyMap

KEY_HALF_RANGE = 32768  # OctoMap's keys are 16 bits, centred on the world origin (voxels)


def to_octree(grid: OccupancyMap) -> octomap.OcTree:
    """OctoMap tree holding every known voxel (L ≠ 0) of ``grid`` with its exact log-odds.

    The tree uses the grid's resolution, clamping thresholds and hit/miss probabilities; unknown
    voxels stay absent from the tree, as in OctoMap.
    """
    model = grid.sensor_model
    tree = octomap.OcTree(grid.resolution)
    tree.setClampingThresMin(model.clamp_min)
    tree.setClampingThresMax(model.clamp_max)
    tree.setProbHit(model.fixed_hit_probability)
    tree.setProbMiss(model.free_probability)
    known = np.argwhere(grid.known_mask())
    _check_key_range(grid, known)
    values = grid.log_odds[tuple(known.T)].astype(np.float64)
    for centre, value in zip(grid.index_to_world(known), values, strict=True):
        tree.updateNode(centre, float(value), lazy_eval=True)
    tree.updateInnerOccupancy()
    return tree


def _check_key_range(grid: OccupancyMap, known: np.ndarray) -> None:
    """Refuse known voxels beyond OctoMap's 16-bit keys, which it would drop without a word."""
    if not len(known):
        return
    corner = np.rint(grid.grid_origin / grid.resolution).astype(np.int64)
    low, high = corner + known.min(axis=0), corner + known.max(axis=0)
    if np.any(low < -KEY_HALF_RANGE) or np.any(high >= KEY_HALF_RANGE):
        limit = KEY_HALF_RANGE * grid.resolution
        span = [np.round(v * grid.resolution, 6).tolist() for v in (low, high + 1)]
        raise ValueError(
            f"known voxels span {span[0]} to {span[1]} m; OctoMap at resolution "
            f"{grid.resolution} m holds only [-{limit:g}, {limit:g}) m per axis"
        )


def write_bt(grid: OccupancyMap, path: str | os.PathLike[str]) -> Path:
    """Write ``grid`` as an OctoMap binary ``.bt`` file (occupied = P > 0.5, as OctoMap reads it).

    The file is written to a temporary name and renamed, so a reader never sees half a file.
    """
    target = Path(path)
    if target.suffix != ".bt":
        raise ValueError(f"path must end in '.bt', got {str(target)!r}")
    tree = to_octree(grid)
    with atomic_path(target, suffix=".bt") as tmp:
        if not tree.writeBinary(str(tmp).encode()):
            raise OSError(f"OctoMap could not write {tmp}")
    return target


def read_bt(path: str | os.PathLike[str]) -> octomap.OcTree:
    """Read an OctoMap binary ``.bt`` file."""
    source = Path(path)
    if not source.is_file():
        raise FileNotFoundError(f"no such .bt file: {source}")
    tree = octomap.OcTree(0.1)
    if not tree.readBinary(str(source).encode()):
        raise ValueError(f"{source} is not a readable OctoMap binary (.bt) file")
    return tree
