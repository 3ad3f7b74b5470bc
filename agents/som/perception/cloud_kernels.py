"""Compiled loops of the point-cloud segmentation (:mod:`agents.som.perception.segmentation`).

Each replaces a numpy or scipy formulation and gives bit-identical results: the same floating
point operations in the same order (``tests/som/test_perception_speed.py`` checks each against
the formulation it replaced). All release the GIL.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True, nogil=True)
def voxel_keys(points: NDArray, voxel: float) -> NDArray:
    """Flat voxel key (N,) of each point: (x * span_y + y) * span_z + z over the cells
    floor(p / voxel) counted from their minimum."""
    n = len(points)
    cells = np.empty((n, 3), dtype=np.int64)
    low = np.zeros(3, dtype=np.int64)
    high = np.zeros(3, dtype=np.int64)
    for i in range(n):
        for a in range(3):
            c = int(math.floor(points[i, a] / voxel))
            cells[i, a] = c
            if i == 0 or c < low[a]:
                low[a] = c
            if i == 0 or c > high[a]:
                high[a] = c
    span_y, span_z = high[1] - low[1] + 1, high[2] - low[2] + 1
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        keys[i] = ((cells[i, 0] - low[0]) * span_y + cells[i, 1] - low[1]) * span_z + (
            cells[i, 2] - low[2]
        )
    return keys


@njit(cache=True, nogil=True)
def voxel_groups(points: NDArray, keys: NDArray, order: NDArray):
    """Centroids, counts and each point's voxel from the keys (N,) and an order sorting them:
    voxels numbered in key order, sums in point order (as ``np.bincount`` adds)."""
    n = len(keys)
    inverse = np.empty(n, dtype=np.int64)
    voxels = -1
    for r in range(n):
        i = order[r]
        if r == 0 or keys[i] != keys[order[r - 1]]:
            voxels += 1
        inverse[i] = voxels
    voxels += 1
    counts = np.zeros(voxels, dtype=np.int64)
    sums = np.zeros((voxels, 3))
    for i in range(n):
        v = inverse[i]
        counts[v] += 1
        for a in range(3):
            sums[v, a] += points[i, a]
    for v in range(voxels):
        for a in range(3):
            sums[v, a] /= counts[v]
    return sums, counts, inverse


@njit(cache=True, nogil=True)
def components(n: int, pairs: NDArray) -> NDArray:
    """Connected components of n vertices joined by ``pairs`` (E, 2) (union-find), numbered
    from 0 in order of each component's first vertex."""
    parent = np.arange(n)
    for e in range(len(pairs)):
        a, b = pairs[e, 0], pairs[e, 1]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a != b:
            parent[max(a, b)] = min(a, b)
    label = np.full(n, -1, dtype=np.int64)
    count = 0
    for i in range(n):
        root = i
        while parent[root] != root:
            root = parent[root]
        if label[root] < 0:
            label[root] = count
            count += 1
        label[i] = label[root]
    return label


@njit(cache=True, nogil=True)
def nearest_centres(
    x: NDArray, y: NDArray, z: NDArray, centres: NDArray, label: NDArray, d2: NDArray
) -> None:
    """Each point's nearest centre into ``label`` (n,) (the first on ties) and its squared
    distance into ``d2`` (n,). One centre at a time over all points, a loop the compiler
    vectorises; the distances are summed x, y, z as before."""
    d2[:] = np.inf
    label[:] = 0
    for j in range(len(centres)):
        cx, cy, cz = centres[j, 0], centres[j, 1], centres[j, 2]
        for i in range(len(x)):
            dx, dy, dz = x[i] - cx, y[i] - cy, z[i] - cz
            d = dx * dx + dy * dy + dz * dz
            if d < d2[i]:
                d2[i] = d
                label[i] = j


@njit(cache=True, nogil=True)
def lloyd(points: NDArray, centres: NDArray, iterations: int) -> NDArray:
    """Lloyd iterations from ``centres`` (k, 3) (updated in place) until no label changes.

    The new clusters are summed in point order, as a separate summing pass would."""
    n, k = len(points), len(centres)
    x, y, z = points[:, 0].copy(), points[:, 1].copy(), points[:, 2].copy()
    labels = np.full(n, -1, dtype=np.int64)
    nearest = np.empty(n, dtype=np.int64)
    d2 = np.empty(n)
    sums = np.zeros((k, 3))
    size = np.zeros(k)
    for _ in range(iterations):
        nearest_centres(x, y, z, centres, nearest, d2)
        changed = False
        sums[:] = 0.0
        size[:] = 0.0
        for i in range(n):
            best = nearest[i]
            if best != labels[i]:
                labels[i] = best
                changed = True
            size[best] += 1.0
            sums[best, 0] += x[i]
            sums[best, 1] += y[i]
            sums[best, 2] += z[i]
        if not changed:
            break
        for j in range(k):
            if size[j] > 0:
                for a in range(3):
                    centres[j, a] = sums[j, a] / size[j]
            else:  # an emptied cluster restarts at the worst-fit point (the first of them)
                worst = 0
                for i in range(n):
                    if d2[i] > d2[worst]:
                        worst = i
                for a in range(3):
                    centres[j, a] = points[worst, a]
    return labels


@njit(cache=True, nogil=True)
def seed_distances(points: NDArray, picks: NDArray, d2: NDArray) -> NDArray:
    """min(d2, squared distance to each pick) (len(picks), n), summed x, y, z in that order as
    numpy's ``((a - b) ** 2).sum(axis=-1)`` does, without its (picks, n, 3) temporaries."""
    out = np.empty((len(picks), len(points)))
    for t in range(len(picks)):
        c = points[picks[t]]
        for i in range(len(points)):
            dx, dy, dz = points[i, 0] - c[0], points[i, 1] - c[1], points[i, 2] - c[2]
            out[t, i] = min(d2[i], dx * dx + dy * dy + dz * dz)
    return out
