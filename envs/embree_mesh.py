"""Embree meshes and the compiled per-ray kernels around them (used by :mod:`envs.raycast`).

:class:`EmbreeMesh` is one committed Embree scene over a triangle mesh plus its float64
vertices; :func:`prepare_rays_into` turns a validated ray batch into Embree's float32 input in
one pass, and :meth:`EmbreeMesh.keep_closer` recomputes each Embree hit in float64 from the hit
triangle's plane. The kernels release the GIL, so :class:`envs.raycast.RayScene` runs them, with
Embree, on contiguous chunks of a batch in parallel threads (:mod:`envs.threads`).
"""

from __future__ import annotations

import numpy as np
from embreex import mesh_construction, rtcore_scene
from numba import njit
from numpy.typing import NDArray

__all__ = ["EmbreeMesh", "face_rows", "prepare_rays_into", "ray_buffers"]

FLOAT32_FAR = 1e30  # Embree's "no limit" in float32
_PRUNE_MARGIN = 1e-3  # m; float32 rounding of Embree distances is far below this


@njit(cache=True, nogil=True)
def prepare_rays_into(
    origins: NDArray[np.float64],
    directions: NDArray[np.float64],
    limit: NDArray[np.float64],
    eps: float,
    unit: NDArray[np.float64],
    start32: NDArray[np.float32],
    dir32: NDArray[np.float32],
    tfar: NDArray[np.float32],
) -> int:
    """Fill unit directions (N, 3), float32 origins moved ``eps`` along them, float32
    directions and float32 Embree ``tfar`` (N,); return a status: 0 ok, 1 non-finite input,
    2 zero direction, 3 bad limit (the largest over the rays). One fused pass into buffers the
    caller keeps, because this runs on every ray of the hot path."""
    status = 0
    for i in range(len(origins)):
        norm2 = directions[i, 0] ** 2 + directions[i, 1] ** 2 + directions[i, 2] ** 2
        finite = np.isfinite(norm2)
        for k in range(3):
            finite = finite and np.isfinite(origins[i, k])
        code = 0
        if not finite:
            code = 1
        elif norm2 < 1e-24:
            code = 2
        elif not limit[i] > 0:  # also catches NaN
            code = 3
        status = max(status, code)
        inv = 1.0 / np.sqrt(norm2) if code == 0 else 0.0
        for k in range(3):
            u = directions[i, k] * inv
            unit[i, k] = u
            dir32[i, k] = u
            start32[i, k] = origins[i, k] + eps * u
        tfar[i] = min(limit[i] - eps, FLOAT32_FAR)
    return status


def ray_buffers(n: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Uninitialised unit (n, 3), start32 (n, 3), dir32 (n, 3) and tfar (n,) arrays."""
    return (
        np.empty((n, 3)),
        np.empty((n, 3), dtype=np.float32),
        np.empty((n, 3), dtype=np.float32),
        np.empty(n, dtype=np.float32),
    )


@njit(cache=True, nogil=True)
def _keep_closer(
    primitive: NDArray[np.int32],
    origins: NDArray[np.float64],
    unit: NDArray[np.float64],
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    triangle_label: NDArray[np.int64],
    limit: NDArray[np.float64],
    distance: NDArray[np.float64],
    label: NDArray[np.int64],
    tfar: NDArray[np.float32],
    eps: float,
) -> None:
    """Recompute Embree's hits in float64 and keep those closer than ``distance``.

    Where ray i hit triangle ``p = primitive[i]`` (of ``faces`` over the float64 ``vertices``),
    its distance comes from that triangle's plane; if within ``limit[i]`` and below
    ``distance[i]``, it is stored there, ``label[i]`` becomes ``triangle_label[p]`` and
    ``tfar[i]`` shrinks so later meshes skip what lies behind.
    """
    e1 = np.empty(3)
    e2 = np.empty(3)
    normal = np.empty(3)
    for i in range(len(primitive)):
        p = primitive[i]
        if p < 0:
            continue
        a, b, c = faces[p, 0], faces[p, 1], faces[p, 2]
        for k in range(3):
            e1[k] = vertices[b, k] - vertices[a, k]
            e2[k] = vertices[c, k] - vertices[a, k]
        normal[0] = e1[1] * e2[2] - e1[2] * e2[1]
        normal[1] = e1[2] * e2[0] - e1[0] * e2[2]
        normal[2] = e1[0] * e2[1] - e1[1] * e2[0]
        denom = 0.0
        along = 0.0
        nn = 0.0
        for k in range(3):
            denom += normal[k] * unit[i, k]
            along += normal[k] * (vertices[a, k] - origins[i, k])
            nn += normal[k] ** 2
        if abs(denom) > 1e-9 * np.sqrt(nn):
            t = along / denom
        else:
            # A grazing ray has no stable plane intersection; the centroid's depth is within a
            # triangle size of the truth.
            t = 0.0
            for k in range(3):
                centroid = (vertices[a, k] + vertices[b, k] + vertices[c, k]) / 3.0
                t += (centroid - origins[i, k]) * unit[i, k]
        t = max(t, 0.0)
        if t <= limit[i] and t < distance[i]:
            distance[i] = t
            label[i] = triangle_label[p]
            tfar[i] = min(tfar[i], t - eps + _PRUNE_MARGIN)


def face_rows(faces: NDArray[np.int64]) -> NDArray[np.object_]:
    """(F,) object array holding each face (F, 3) as a tuple of Python ints.

    ``embreex`` copies a mesh into Embree element by element through Python indexing; a row
    of an int array costs a view and three scalar conversions there, a tuple row a plain
    lookup (2.3 → 0.8 ms for the shipped robot's 2,956 faces). Build once per topology.
    """
    rows = np.empty(len(faces), dtype=object)
    for i, face in enumerate(np.asarray(faces, dtype=np.int64).tolist()):
        rows[i] = tuple(face)
    return rows


class EmbreeMesh:
    """One Embree scene over a triangle mesh plus its float64 vertices for exact distances.

    ``rows`` may pass :func:`face_rows` of ``faces``, shared between meshes of one topology
    (the poses of one robot). Embree copies vertices and faces into buffers of its own.
    """

    def __init__(
        self,
        vertices: NDArray[np.float64],
        faces: NDArray[np.int64],
        rows: NDArray[np.object_] | None = None,
    ) -> None:
        self.scene = rtcore_scene.EmbreeScene()
        self.vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        self.faces = np.ascontiguousarray(faces, dtype=np.int64)
        # float64 coordinates are rounded to float32 by the copy, as astype(float32) would.
        mesh_construction.TriangleMesh(
            self.scene, self.vertices, face_rows(self.faces) if rows is None else rows
        )
        # Build the BVH now: embreex commits lazily inside the first query, and two threads
        # querying a fresh scene at once would both commit it.
        one = np.ones((1, 3), dtype=np.float32)
        self.scene.run(one, one, dists=np.ones(1, dtype=np.float32), query="OCCLUDED")

    def keep_closer(
        self,
        rays: tuple[NDArray, NDArray, NDArray, NDArray, NDArray, NDArray],
        triangle_label: NDArray[np.int64],
        distance: NDArray[np.float64],
        label: NDArray[np.int64],
        eps: float,
    ) -> None:
        """Cast ``rays`` (as :func:`envs.raycast.prepare_rays` returns them); see
        :func:`_keep_closer` for the updates."""
        o, unit, start32, dir32, tfar, limit = rays
        primitive = self.scene.run(start32, dir32, dists=tfar)
        _keep_closer(
            primitive,
            o,
            unit,
            self.vertices,
            self.faces,
            triangle_label,
            limit,
            distance,
            label,
            tfar,
            eps,
        )

    def occluded(
        self, start32: NDArray[np.float32], dir32: NDArray[np.float32], tfar: NDArray[np.float32]
    ) -> NDArray[np.bool_]:
        """(N,) bool: does the mesh intersect each ray before ``tfar``?"""
        return self.scene.run(start32, dir32, dists=tfar, query="OCCLUDED") != -1
