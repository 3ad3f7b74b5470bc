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
def _root(parent: NDArray, a: int) -> int:
    while parent[a] != a:  # path halving
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True, nogil=True)
def _union(parent: NDArray, a: int, b: int) -> None:
    a, b = _root(parent, a), _root(parent, b)
    if a != b:
        parent[max(a, b)] = min(a, b)


@njit(cache=True, nogil=True)
def _labels(parent: NDArray) -> NDArray:
    """Component of each vertex, numbered from 0 in order of each component's first vertex
    (whatever order the unions came in)."""
    label = np.full(len(parent), -1, dtype=np.int64)
    count = 0
    for i in range(len(parent)):
        root = _root(parent, i)
        if label[root] < 0:
            label[root] = count
            count += 1
        label[i] = label[root]
    return label


@njit(cache=True, nogil=True)
def radius_components(points: NDArray, radius: float) -> NDArray:
    """Connected components (union-find, :func:`_labels`) of the points (n, 3) joined when at
    most ``radius`` apart (squared distance summed x, y, z against radius²). Pairs are found
    on a grid of cells a little larger than ``radius``, so that a point's neighbours lie in
    its 27 surrounding cells; each pair is tested once."""
    n = len(points)
    parent = np.arange(n)
    if n == 0:
        return _labels(parent)
    side = radius * (1.0 + 1e-9)
    cells = np.empty((n, 3), dtype=np.int64)
    for a in range(3):
        low = points[:, a].min()
        for i in range(n):
            cells[i, a] = int(math.floor((points[i, a] - low) / side))
    span_y, span_z = cells[:, 1].max() + 3, cells[:, 2].max() + 3
    key = ((cells[:, 0] + 1) * span_y + cells[:, 1] + 1) * span_z + cells[:, 2] + 1
    order = np.argsort(key)
    ordered = key[order]
    sorted_points = points[order]
    r2 = radius * radius
    lo = np.empty(9, dtype=np.int64)
    hi = np.empty(9, dtype=np.int64)
    r = 0
    while r < n:  # one occupied cell at a time: points ordered[r:end]
        k, end = ordered[r], r
        while end < n and ordered[end] == k:
            end += 1
        # The 9 neighbouring z-columns, 3 cells each, contiguous in key order.
        c = 0
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                column = k + (dx * span_y + dy) * span_z
                lo[c] = np.searchsorted(ordered, column - 1)
                hi[c] = np.searchsorted(ordered, column + 2)
                c += 1
        for q in range(r, end):
            x, y, z = sorted_points[q, 0], sorted_points[q, 1], sorted_points[q, 2]
            for c in range(9):
                for t in range(max(lo[c], q + 1), hi[c]):  # each pair once
                    ex = x - sorted_points[t, 0]
                    ey = y - sorted_points[t, 1]
                    ez = z - sorted_points[t, 2]
                    if ex * ex + ey * ey + ez * ez <= r2:
                        _union(parent, order[q], order[t])
        r = end
    return _labels(parent)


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


@njit(cache=True, nogil=True)
def weighted_picks(weights: NDArray, total: float, uniforms: NDArray) -> NDArray:
    """``rng.choice(len(weights), size, p=weights / total)`` given ``uniforms`` =
    ``rng.random(size)``, as numpy computes it (the cumulative sum of p scaled by its last
    value, searched on the right), without its checks of p."""
    cdf = np.empty(len(weights))
    acc = 0.0
    for i in range(len(weights)):
        acc += weights[i] / total
        cdf[i] = acc
    cdf /= cdf[-1]
    return np.searchsorted(cdf, uniforms, side="right")
