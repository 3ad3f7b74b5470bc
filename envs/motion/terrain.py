"""Ground height under the robot: flat, a height function, or scene geometry by ray casting.

A terrain answers ``height(xy)``: world z (m) of the ground at world points (N, 2). The gait
generator fits its support plane to these heights, so slope and steps follow from them alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from envs.raycast import RayScene


class Terrain(Protocol):
    def height(self, xy: ArrayLike) -> NDArray[np.float64]:
        """Ground z (N,) at world points (N, 2), metres."""
        ...


def _points(xy: ArrayLike) -> NDArray[np.float64]:
    points = np.asarray(xy, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or not np.all(np.isfinite(points)):
        raise ValueError(f"terrain queries must be finite (N, 2) points, got shape {points.shape}")
    return points


@dataclass(frozen=True)
class HeightFunction:
    """Ground given by ``function(x, y) -> z`` on arrays (N,), e.g. ``lambda x, y: 0.1 * x``."""

    function: Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike]

    def height(self, xy: ArrayLike) -> NDArray[np.float64]:
        points = _points(xy)
        z = np.broadcast_to(
            np.asarray(self.function(points[:, 0], points[:, 1]), dtype=np.float64),
            (len(points),),
        )
        if not np.all(np.isfinite(z)):
            raise ValueError("terrain height function returned a non-finite height")
        return np.array(z)


def flat(z: float = 0.0) -> HeightFunction:
    """Horizontal ground at height ``z`` (m)."""
    return HeightFunction(lambda x, y: np.full(np.shape(x), z))


def slope(angle: float, z0: float = 0.0) -> HeightFunction:
    """A plane rising along world +x at ``angle`` (rad), height ``z0`` at x = 0."""
    gradient = math.tan(angle)
    return HeightFunction(lambda x, y: z0 + gradient * np.asarray(x))


def stairs(start: float, rise: float, run: float, steps: int) -> HeightFunction:
    """A staircase up along +x: the first riser at x = ``start``, ``steps`` treads of ``run``."""
    return HeightFunction(
        lambda x, y: rise * np.clip(np.floor((np.asarray(x) - start) / run) + 1, 0, steps)
    )


class MeshTerrain:
    """Ground from a triangle mesh: the highest surface below ``ceiling`` at each (x, y).

    Rays are cast straight down from ``ceiling`` (default: 1 m above the mesh) with
    :class:`envs.raycast.RayScene`; the first surface hit is the ground, so overhangs above the
    ceiling (beams the robot walks under) are not. A ray starting inside a shape would not see
    that shape: keep the ceiling above the ground's solids. A point with no surface below raises
    ``ValueError`` naming it.
    """

    def __init__(self, mesh: trimesh.Trimesh, ceiling: float | None = None) -> None:
        top = float(mesh.bounds[1, 2]) + 1.0
        self.ceiling = top if ceiling is None else float(ceiling)
        self._rays = RayScene(mesh, threads=1)

    def height(self, xy: ArrayLike) -> NDArray[np.float64]:
        points = _points(xy)
        origins = np.column_stack([points, np.full(len(points), self.ceiling)])
        directions = np.tile((0.0, 0.0, -1.0), (len(points), 1))
        hits = self._rays.first_hit(origins, directions, target="scene")
        z = self.ceiling - hits.distance
        if not np.all(np.isfinite(z)):
            missing = points[~np.isfinite(z)][0]
            raise ValueError(f"no ground below ({missing[0]:.3f}, {missing[1]:.3f}) in the mesh")
        return z
