"""Geometry back ends of the SOM planner.

The planner asks two geometric questions: the winner of a region on a path ([S] Alg. 2 lines 1-7
with the nudge of the target inside the region) and which waypoints lie in which regions
(regeneration and reward evaluation). ``NumbaGeometry`` answers them with the compiled kernels in
``kernels.py``; ``ShapelyGeometry`` answers the same questions with shapely calls and serves as the
reference and as the benchmark baseline. Both work in world coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import shapely

from agents.som import kernels
from agents.som.problem import OBSERVE_TOL

__all__ = ["OBSERVE_TOL", "BACKENDS", "GeometryBackend", "Regions", "make_backend"]


#: Winner of a region on a path: (is_edge, index, zx, zy, xx, xy). ``is_edge`` selects the meaning
#: of ``index`` (a waypoint, or the edge from waypoint ``index`` to the next); (xx, xy) is the
#: winner's position before moving (the inserted point for an edge) and (zx, zy) the target inside
#: the region. A plain tuple because the planner unpacks it straight into a kernel call.
Winner = tuple[bool, int, float, float, float, float]


@dataclass(frozen=True)
class Regions:
    """Packed regions: ``verts`` (T, 2), ``offsets`` (N + 1,), ``bbox`` (N, 4), ``orient`` (N,).

    A region with one vertex is a point region; otherwise it is a simple polygon.
    """

    verts: np.ndarray
    offsets: np.ndarray
    bbox: np.ndarray
    orient: np.ndarray

    @classmethod
    def from_polygons(cls, polygons: list[np.ndarray]) -> Regions:
        if not polygons:
            raise ValueError("Regions need at least one polygon or point")
        arrays = [np.asarray(p, dtype=float).reshape(-1, 2) for p in polygons]
        for k, a in enumerate(arrays):
            if a.shape[0] == 2:
                raise ValueError(f"region {k} has 2 vertices; use 1 (point) or >= 3 (polygon)")
            # The kernels divide by edge lengths; Node drops repeats, raw arrays must not have any.
            if a.shape[0] >= 3 and np.any(np.all(a == np.roll(a, -1, axis=0), axis=1)):
                raise ValueError(
                    f"region {k} repeats a vertex consecutively (a zero-length edge); "
                    "build it through Node, which drops repeated vertices"
                )
        offsets = np.zeros(len(arrays) + 1, dtype=np.int64)
        offsets[1:] = np.cumsum([a.shape[0] for a in arrays])
        verts = np.ascontiguousarray(np.concatenate(arrays))
        bbox = np.array([[*a.min(axis=0), *a.max(axis=0)] for a in arrays])
        orient = np.array([1.0 if _signed_area(a) >= 0 else -1.0 for a in arrays])
        return cls(verts, offsets, bbox, orient)

    def __len__(self) -> int:
        return self.offsets.shape[0] - 1

    def polygon(self, k: int) -> np.ndarray:
        return self.verts[self.offsets[k] : self.offsets[k + 1]]


def _signed_area(a: np.ndarray) -> float:
    x, y = a[:, 0], a[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


class GeometryBackend(Protocol):
    """What the planner needs from geometry. ``eps`` is the inward nudge distance; ``tol`` (world
    units) is both the observation tolerance and the winner tie tolerance."""

    regions: Regions
    tol: float

    def winner(self, path: np.ndarray, closed: bool, k: int, eps: float) -> Winner:
        """Winner of region k on a path (M, 2), M >= 1."""
        ...

    def coverage(self, points: np.ndarray) -> np.ndarray:
        """Boolean (M, N): point m lies in region k (within ``tol``)."""
        ...

    def path_coverage(self, path: np.ndarray, closed: bool) -> np.ndarray:
        """Boolean (N,): some point of the path (M, 2) (waypoints and the segments between them,
        the closing one for a closed loop) lies in region k (within ``tol``)."""
        ...


class NumbaGeometry:
    """Compiled kernels; the default back end."""

    def __init__(self, regions: Regions, tol: float = OBSERVE_TOL) -> None:
        self.regions = regions
        self.tol = tol
        # Plain Python scalars: indexing numpy arrays per query costs more than the kernel.
        # spans[k] = (first vertex, end, orientation) of region k, as the kernels take them.
        self.spans = [
            (int(regions.offsets[k]), int(regions.offsets[k + 1]), float(regions.orient[k]))
            for k in range(len(regions))
        ]

    def winner(self, path: np.ndarray, closed: bool, k: int, eps: float) -> Winner:
        s, e, o = self.spans[k]
        return kernels.winner_query(path, closed, self.regions.verts, s, e, o, eps, self.tol)

    def coverage(self, points: np.ndarray) -> np.ndarray:
        r = self.regions
        pts = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return kernels.coverage_matrix(pts, r.verts, r.offsets, r.bbox, self.tol)

    def path_coverage(self, path: np.ndarray, closed: bool) -> np.ndarray:
        r = self.regions
        pts = np.ascontiguousarray(path, dtype=float).reshape(-1, 2)
        return kernels.path_coverage(pts, closed, r.verts, r.offsets, r.bbox, self.tol)


class ShapelyGeometry:
    """The same queries answered with shapely (one call per geometric query)."""

    def __init__(self, regions: Regions, tol: float = OBSERVE_TOL) -> None:
        self.regions = regions
        self.tol = tol
        self._geoms = []
        self._edges = []
        for k in range(len(regions)):
            v = regions.polygon(k)
            if v.shape[0] == 1:
                self._geoms.append(shapely.Point(v[0]))
                self._edges.append(None)
            else:
                self._geoms.append(shapely.Polygon(v))
                self._edges.append(shapely.linestrings(np.stack([v, np.roll(v, -1, axis=0)], 1)))
        self._geoms_arr = np.array(self._geoms, dtype=object)
        for g in self._geoms:
            shapely.prepare(g)

    def winner(self, path: np.ndarray, closed: bool, k: int, eps: float) -> Winner:
        geom = self._geoms[k]
        pts = shapely.points(path)
        dist = shapely.distance(pts, geom)
        iw = int(np.argmin(dist))
        dw = float(dist[iw])
        xw = (float(path[iw, 0]), float(path[iw, 1]))
        if dw == 0.0:
            return (False, iw, *xw, *xw)
        m = path.shape[0]
        if m >= 2:
            loop = closed and m >= 3  # as in kernels.winner_query
            nxt = np.roll(path, -1, axis=0) if loop else path[1:]
            start = path if loop else path[:-1]
            segs = shapely.linestrings(np.stack([start, nxt], axis=1))
            de_all = shapely.distance(segs, geom)
            ie = int(np.argmin(de_all))
            if de_all[ie] < dw - self.tol:
                line = np.asarray(shapely.shortest_line(segs[ie], geom).coords)
                z = self._nudge(line[1], k, eps)
                return (True, ie, *z, float(line[0, 0]), float(line[0, 1]))
        line = np.asarray(shapely.shortest_line(pts[iw], geom).coords)
        return (False, iw, *self._nudge(line[1], k, eps), *xw)

    def _nudge(self, z: np.ndarray, k: int, eps: float) -> tuple[float, float]:
        """Same rule as ``kernels.nudge_inside``: eps along the inward normal of the nearest
        edge (mean of both normals at a vertex), kept only if the result is inside."""
        edges = self._edges[k]
        zt = (float(z[0]), float(z[1]))
        if edges is None:
            return zt
        pt = shapely.Point(z)
        d = shapely.distance(edges, pt)
        i = int(np.argmin(d))
        geom = self._geoms[k]
        if d[i] > eps and geom.contains(pt):
            return zt
        v = self.regions.polygon(k)
        orient = self.regions.orient[k]
        n = v.shape[0]
        t = float(shapely.line_locate_point(edges[i], pt, normalized=True))
        q = v[i] + t * (v[(i + 1) % n] - v[i])

        def normal(a: int) -> np.ndarray:
            e = v[(a + 1) % n] - v[a]
            return orient * np.array([-e[1], e[0]]) / np.hypot(e[0], e[1])

        nv = normal(i)
        if t <= 1e-9:
            nv = nv + normal((i - 1) % n)
        elif t >= 1.0 - 1e-9:
            nv = nv + normal((i + 1) % n)
        ln = float(np.hypot(nv[0], nv[1]))
        if ln == 0.0:
            return zt
        c = q + eps * nv / ln
        if geom.contains(shapely.Point(c)):
            return (float(c[0]), float(c[1]))
        return zt

    def coverage(self, points: np.ndarray) -> np.ndarray:
        pts = shapely.points(np.asarray(points, dtype=float).reshape(-1, 2))
        return shapely.distance(pts[:, None], self._geoms_arr[None, :]) <= self.tol

    def path_coverage(self, path: np.ndarray, closed: bool) -> np.ndarray:
        pts = np.asarray(path, dtype=float).reshape(-1, 2)
        if pts.shape[0] == 0:
            return np.zeros(len(self._geoms), dtype=bool)
        if pts.shape[0] == 1:
            return self.coverage(pts)[0]
        ring = np.vstack([pts, pts[:1]]) if closed and pts.shape[0] >= 3 else pts
        return shapely.distance(shapely.LineString(ring), self._geoms_arr) <= self.tol


BACKENDS = {"numba": NumbaGeometry, "shapely": ShapelyGeometry}


def make_backend(name: str, regions: Regions, tol: float = OBSERVE_TOL) -> GeometryBackend:
    """Build a geometry back end by name (``numba`` or ``shapely``) with tolerance ``tol``."""
    try:
        cls = BACKENDS[name]
    except KeyError:
        raise ValueError(
            f"geometry backend must be one of {sorted(BACKENDS)}; got {name!r}"
        ) from None
    return cls(regions, tol)
