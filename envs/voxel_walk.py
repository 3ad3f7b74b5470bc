"""Compiled voxel walk of the dense occupancy grid: Amanatides–Woo traversal of a segment.

Grid convention: voxel ``(i, j, k)`` covers ``origin + res·[i, i+1) × [j, j+1) × [k, k+1)`` metres
in the world frame; arrays are C-ordered with shape ``(nx, ny, nz)`` and the kernels work on their
flat views, ``flat = (i·ny + j)·nz + k``. The grid origin is a whole number of voxels
(``origin = key·res``), and a point's voxel is ``floor(p / res) − key`` (OctoMap's keys), so it
does not depend on where the grid starts (:func:`grid_coordinate`).

:func:`walk_setup` and :func:`walk_advance` are the walk's two steps, shared by insertion
(:mod:`envs.voxel_kernels`), map queries and the schedulers' ray kernels; :func:`traverse_segment`
lists a segment's voxels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Largest fraction of a voxel a grid coordinate keeps: its floor is then its voxel's index
# whatever the rounding of index + fraction (for indices below 2^22 in magnitude).
FRACTION_BELOW_ONE = 1.0 - 2.0**-30


@njit(cache=True, inline="always")
def origin_key(origin: float, resolution: float) -> float:
    """The whole number of voxels (a float) of a grid origin coordinate ``origin`` (m)."""
    return np.floor(origin / resolution + 0.5)


@njit(cache=True, inline="always")
def grid_coordinate(value: float, key: float, resolution: float) -> float:
    """Grid units of the world coordinate ``value`` (m) on an axis whose grid starts at voxel
    ``key`` (:func:`origin_key`): the voxel index ``floor(value/res) − key`` plus the fraction
    of the voxel. Computing ``(value − origin)/res`` instead would round the subtraction
    first, so a point on a voxel face could land in either voxel depending on the grid's
    origin."""
    u = value / resolution
    k = np.floor(u)  # a float: a point far outside is beyond any int64
    return (k - key) + min(u - k, FRACTION_BELOW_ONE)


@njit(cache=True, inline="always")
def _clip_axis(p0: float, d: float, size: float, t0: float, t1: float) -> tuple[float, float]:
    """Slab clipping of ``p0 + t·d`` to ``[0, size]`` on one axis; returns the new (t0, t1)."""
    if d == 0.0:
        if p0 < 0.0 or p0 > size:
            return 1.0, 0.0
        return t0, t1
    ta = (0.0 - p0) / d
    tb = (size - p0) / d
    if ta > tb:
        ta, tb = tb, ta
    return max(t0, ta), min(t1, tb)


@njit(cache=True, inline="always")
def _axis_setup(s: float, e: float, first: int, last: int) -> tuple[int, float, float]:
    """Steps left, first crossing parameter and crossing spacing on one axis (grid units).

    An axis with no steps left gets an infinite crossing parameter, so it is never chosen.
    """
    n = abs(last - first)
    d = abs(e - s)
    if n == 0:
        return 0, np.inf, np.inf
    if d == 0.0:
        # Rounding put the end voxel one off along an axis the segment does not move on:
        # step it after every real crossing.
        return n, 1e300, 0.0
    boundary = first + 1.0 - s if last > first else s - first
    return n, boundary / d, 1.0 / d


@njit(cache=True, inline="always")
def walk_setup(
    start: np.ndarray,
    end: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
):  # noqa: ANN201 - a numba tuple; see the docstring
    """Start state of the Amanatides–Woo walk of the world segment ``start → end`` (metres).

    Returns ``(count, end_inside, flat, index, crossing, spacing, left, stride, direction)``:
    voxels on the walk (0 if the segment misses the grid), whether ``end`` lies in the grid,
    the flat index of the first voxel, its ``(i, j, k)``, per axis the next crossing parameter,
    the crossing spacing and the steps left, the flat-index stride of a step and its sign.
    Advance with :func:`walk_advance`.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    kx = origin_key(grid_origin[0], resolution)
    ky = origin_key(grid_origin[1], resolution)
    kz = origin_key(grid_origin[2], resolution)
    x0 = grid_coordinate(start[0], kx, resolution)
    y0 = grid_coordinate(start[1], ky, resolution)
    z0 = grid_coordinate(start[2], kz, resolution)
    x1 = grid_coordinate(end[0], kx, resolution)
    y1 = grid_coordinate(end[1], ky, resolution)
    z1 = grid_coordinate(end[2], kz, resolution)
    end_inside = 0.0 <= x1 < nx and 0.0 <= y1 < ny and 0.0 <= z1 < nz
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    t0, t1 = _clip_axis(x0, dx, nx, 0.0, 1.0)
    t0, t1 = _clip_axis(y0, dy, ny, t0, t1)
    t0, t1 = _clip_axis(z0, dz, nz, t0, t1)
    # Unclipped ends are used as given: x0 + 1.0 * (x1 - x0) can round to just below x1.
    sx, sy, sz = (x0, y0, z0) if t0 == 0.0 else (x0 + t0 * dx, y0 + t0 * dy, z0 + t0 * dz)
    ex, ey, ez = (x1, y1, z1) if t1 == 1.0 else (x0 + t1 * dx, y0 + t1 * dy, z0 + t1 * dz)
    ix = min(max(int(math.floor(sx)), 0), nx - 1)
    iy = min(max(int(math.floor(sy)), 0), ny - 1)
    iz = min(max(int(math.floor(sz)), 0), nz - 1)
    lx = min(max(int(math.floor(ex)), 0), nx - 1)
    ly = min(max(int(math.floor(ey)), 0), ny - 1)
    lz = min(max(int(math.floor(ez)), 0), nz - 1)
    rx, tx, dtx = _axis_setup(sx, ex, ix, lx)
    ry, ty, dty = _axis_setup(sy, ey, iy, ly)
    rz, tz, dtz = _axis_setup(sz, ez, iz, lz)
    gx = 1 if lx >= ix else -1
    gy = 1 if ly >= iy else -1
    gz = 1 if lz >= iz else -1
    count = 0 if t0 > t1 else rx + ry + rz + 1
    return (
        count,
        end_inside and t0 <= t1,
        (ix * ny + iy) * nz + iz,
        (ix, iy, iz),
        (tx, ty, tz),
        (dtx, dty, dtz),
        (rx, ry, rz),
        (gx * ny * nz, gy * nz, gz),
        (gx, gy, gz),
    )


@njit(cache=True, inline="always")
def walk_advance(crossing, spacing, left, index, direction):  # noqa: ANN001, ANN201 - tuples
    """One step of the walk: ``(axis, crossing, left, index)`` after crossing the nearest
    boundary, ``index`` being the new voxel's ``(i, j, k)``.

    Each axis steps exactly as often as its index differs between the segment's first and last
    voxels, so the walk ends in the end voxel whatever the rounding.
    """
    tx, ty, tz = crossing
    rx, ry, rz = left
    i, j, k = index
    if tx <= ty and tx <= tz:
        rx -= 1
        return (
            0,
            (tx + spacing[0] if rx > 0 else np.inf, ty, tz),
            (rx, ry, rz),
            (i + direction[0], j, k),
        )
    if ty <= tz:
        ry -= 1
        return (
            1,
            (tx, ty + spacing[1] if ry > 0 else np.inf, tz),
            (rx, ry, rz),
            (i, j + direction[1], k),
        )
    rz -= 1
    return (
        2,
        (tx, ty, tz + spacing[2] if rz > 0 else np.inf),
        (rx, ry, rz),
        (i, j, k + direction[2]),
    )


@njit(cache=True)
def traverse_segment(
    start: np.ndarray,
    end: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    out: np.ndarray,
) -> tuple[int, bool]:
    """Flat indices of the voxels crossed by the world segment ``start → end``, in order.

    Amanatides–Woo traversal, 6-connected, from the voxel containing the clipped start to the
    voxel containing the clipped end (:func:`walk_setup`, :func:`walk_advance`).

    Args:
        start, end: (3,) world points in metres.
        grid_origin: (3,) world position of the grid's minimum corner, metres.
        resolution: voxel edge in metres.
        shape: (3,) int64 voxel counts ``(nx, ny, nz)``.
        out: (M,) int64 buffer for flat voxel indices ``(i·ny + j)·nz + k``; the walk stops
            when it is full (``M ≥ nx + ny + nz`` always suffices).

    Returns:
        ``(count, end_inside)``: number of voxels written to ``out`` and whether ``end`` lies in
        the grid (then the last voxel written is the one containing ``end``).
    """
    count, end_inside, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    count = min(count, out.shape[0])
    for c in range(count):
        out[c] = flat
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    return count, end_inside
