"""The long-range sensor of the team world: which precomputed points a robot sees from where.

A point is revealed by an observation from the ground position (x, y), with the sensor at
``height``, when its 3-D distance from the sensor is at most ``max_range`` and the segment
from the sensor to it crosses no object face more than ``tolerance`` short of the point (the
point itself lies on a face, up to the lidar's range noise). The ground is the plane z = 0
and cannot occlude anything above it. The elevation field of a real spinning lidar is not
modelled (the precomputed cloud already holds only what a lidar returns). Trap: a sensor inside
an object sees through that object, as every ray cast from inside a closed mesh does.

Range queries use a grid of the points' (x, y) in square cells (CSR, row-major), not a k-d
tree: a query gathers the cells of the disc's bounding box (a slice per row), drops the points
that are not candidates, and only then tests the 3-D distance, so the cost follows the
candidates left (most points near a robot are revealed already), not every point in range.
The distance test is the k-d tree's: ((dx^2 + dy^2) + dz^2) <= r^2.
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray

from envs.embree_mesh import EmbreeMesh
from envs.raycast import prepare_rays

__all__ = ["LongRangeSensor"]


class LongRangeSensor:
    """Reveals points (N, 3) of a static cloud seen from ground positions over ``mesh``."""

    def __init__(
        self,
        mesh: trimesh.Trimesh,
        points: NDArray[np.float64],
        max_range: float,
        height: float,
        tolerance: float = 0.1,
    ) -> None:
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        self.max_range = float(max_range)
        self.height = float(height)
        self.tolerance = float(tolerance)
        self._r2 = self.max_range**2
        self._mesh = (
            EmbreeMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64))
            if len(mesh.faces)
            else None
        )
        self._grid = _CellGrid(self.points[:, :2], cell=max(self.max_range / 8, 1e-3))

    def origin(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([position[0], position[1], self.height], dtype=np.float64)

    def in_range(
        self, position: NDArray[np.float64], among: NDArray[np.bool_] | None = None
    ) -> NDArray[np.int64]:
        """Sorted indices of the points within ``max_range`` (3-D) of the sensor at ground
        ``position`` (2,), among the points where the (N,) mask ``among`` is True (all when
        ``None``)."""
        o = self.origin(position)
        idx = self._grid.box(o[0], o[1], self.max_range)
        if among is not None:
            idx = idx[among[idx]]
        d = self.points[idx] - o
        near = idx[(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2] <= self._r2]
        near.sort()
        return near

    def visible(
        self, position: NDArray[np.float64], among: NDArray[np.bool_] | None = None
    ) -> NDArray[np.int64]:
        """Sorted indices of the points seen from ground ``position`` (2,), among the points
        where the (N,) mask ``among`` is True (all when ``None``)."""
        o = self.origin(position)
        near = self.in_range(position, among)
        if near.size == 0 or self._mesh is None:
            return near
        delta = self.points[near] - o
        dist = np.linalg.norm(delta, axis=1)
        ok = dist > self.tolerance  # points at the sensor itself are trivially seen
        seen = ~ok
        idx = np.flatnonzero(ok)
        if idx.size:
            rays = prepare_rays(
                np.broadcast_to(o, (idx.size, 3)), delta[idx], dist[idx] - self.tolerance, 1e-6
            )
            _, _, start32, dir32, tfar, _ = rays
            seen[idx] = ~self._mesh.occluded(start32, dir32, tfar)
        return near[seen]


class _CellGrid:
    """Points (N, 2) bucketed into square cells of ``cell`` m: ``order`` lists the point indices
    cell by cell (row-major: y rows, then x), ``starts[c]`` where cell c begins in it."""

    MAX_CELLS = 1 << 20  # a tiny range on a large world coarsens the grid, not memory

    def __init__(self, xy: NDArray[np.float64], cell: float) -> None:
        self.lo = xy.min(axis=0) if len(xy) else np.zeros(2)
        extent = (xy.max(axis=0) - self.lo) if len(xy) else np.zeros(2)
        self.cell = max(float(cell), float(np.sqrt(np.prod(extent + cell) / self.MAX_CELLS)))
        ij = np.floor((xy - self.lo) / self.cell).astype(np.int64)
        self.nx, self.ny = (ij.max(axis=0) + 1) if len(xy) else (1, 1)
        key = ij[:, 1] * self.nx + ij[:, 0]
        self.order = np.argsort(key, kind="stable")
        self.starts = np.searchsorted(key[self.order], np.arange(self.nx * self.ny + 1))

    def box(self, x: float, y: float, r: float) -> NDArray[np.int64]:
        """Indices of every point in the cells that meet the square [x +- r] x [y +- r] (a
        superset of the points within r; one cell of margin absorbs rounding at the edges)."""
        i0, j0 = np.floor((np.array([x - r, y - r]) - self.lo) / self.cell).astype(int) - 1
        i1, j1 = np.floor((np.array([x + r, y + r]) - self.lo) / self.cell).astype(int) + 1
        i0, i1 = max(i0, 0), min(i1, self.nx - 1)
        j0, j1 = max(j0, 0), min(j1, self.ny - 1)
        if i0 > i1 or j0 > j1:
            return np.zeros(0, dtype=np.int64)
        rows = np.arange(j0, j1 + 1) * self.nx
        starts, ends = self.starts[rows + i0], self.starts[rows + i1 + 1]
        return np.concatenate([self.order[a:b] for a, b in zip(starts, ends, strict=True)])
