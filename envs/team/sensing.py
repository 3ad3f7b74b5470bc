"""The long-range sensor of the team world: which precomputed points a robot sees from where.

A point is revealed by an observation from the ground position (x, y), with the sensor at
``height``, when its 3-D distance from the sensor is at most ``max_range`` and the segment
from the sensor to it crosses no object face more than ``tolerance`` short of the point (the
point itself lies on a face, up to the lidar's range noise). The ground is the plane z = 0
and cannot occlude anything above it. The elevation field of a real spinning lidar is not
modelled (the precomputed cloud already holds only what a lidar returns). Trap: a sensor inside
an object sees through that object, as every ray cast from inside a closed mesh does.
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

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
        self._mesh = (
            EmbreeMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64))
            if len(mesh.faces)
            else None
        )
        self._tree = cKDTree(self.points)

    def origin(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([position[0], position[1], self.height], dtype=np.float64)

    def visible(
        self, position: NDArray[np.float64], candidates: NDArray[np.int64] | None = None
    ) -> NDArray[np.int64]:
        """Indices of the points seen from ground ``position`` (2,), among ``candidates``
        (all points when ``None``), sorted."""
        o = self.origin(position)
        near = np.asarray(self._tree.query_ball_point(o, self.max_range), dtype=np.int64)
        if candidates is not None:
            near = np.intersect1d(near, candidates, assume_unique=True)
        else:
            near.sort()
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
