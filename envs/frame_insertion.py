"""Compiled insertion of a depth camera's frame, voxel by voxel instead of ray by ray.

A frame's rays leave one optical centre through a pinhole pixel grid, so near the camera tens
of rays cross each voxel: walking every ray of a 224 × 171 frame at 2–4 m visits ~3 M voxels
for ~60 k distinct ones. Here each voxel of the camera's frustum is visited once instead
(:mod:`envs.frustum_voxels`), after one pass over the rays (:func:`trace_frame`) has stored
each pixel's segment, marked the endpoint voxels HIT and walked each ray's first voxels.

This is the free set of the ray walk of :func:`envs.voxel_kernels.mark_cloud`: the voxels a
segment (optical centre → point) passes through with positive length. The 6-connected walk
also steps through one side neighbour where a ray runs exactly through a voxel edge; nothing
else differs.

Voxels reaching within ``NEAR_DEPTH`` voxels of the image plane cannot be projected; they lie
within a few voxels of the optical centre, where each ray's first voxels are walked instead.

Grid units: positions are :func:`envs.voxel_walk.grid_coordinate` of world positions, so
voxel ``(i, j, k)`` is the box ``[i, i+1) × [j, j+1) × [k, k+1)``. Camera frame as
:mod:`envs.camera` (OpenCV optical).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from envs.frustum_voxels import (
    NEAR_DEPTH,
    PIXEL_TOLERANCE,
    TILE_SHIFT,
    apply_hit,
    free_frustum_voxels,
)
from envs.voxel_kernels import HIT, UNMARKED, apply_update
from envs.voxel_walk import grid_coordinate, origin_key

SETTLED = np.uint8(3)  # mark of a near voxel already updated by settle_near


class RayBuffers(NamedTuple):
    """Scratch of one frame's rays, kept between frames of the same size.

    Attributes:
        segments: (H·W, 3) per pixel its segment, point − optical centre (grid units).
        lengths: (H·W,) each pixel's segment length (grid units), -1 for a pixel without a
            point. Most of the voxel pass's tests need no more, so it is kept apart.
        hit_voxels: (H·W,) flat index of each point's voxel, -1 outside the grid (by point).
        tiles: (ceil(H/8), ceil(W/8)) longest segment per 8 × 8 pixel tile, -1 if none.
        bounds: (ceil(H/8), 2, 3) min/max world point per tile row of the image.
        near: (B, B, B) uint8 over the box of voxels centred on the optical centre's voxel
            (``B = 2·near_reach(...) + 1``): 1 where a ray's first voxels passed
            (:func:`trace_frame`); all 0 between frames.
    """

    segments: np.ndarray
    lengths: np.ndarray
    hit_voxels: np.ndarray
    tiles: np.ndarray
    bounds: np.ndarray
    near: np.ndarray

    @classmethod
    def allocate(cls, height: int, width: int, near_box: int) -> RayBuffers:
        tile_rows = -(-height // (1 << TILE_SHIFT))
        tile_columns = -(-width // (1 << TILE_SHIFT))
        return cls(
            np.empty((height * width, 3)),
            np.empty(height * width),
            np.empty(height * width, np.int64),
            np.empty((tile_rows, tile_columns)),
            np.empty((tile_rows, 2, 3)),
            np.zeros((near_box, near_box, near_box), np.uint8),
        )


def near_length(
    height: int, width: int, fx: float, fy: float, depth_extent: float = math.sqrt(3.0)
) -> float:
    """Grid units along its ray past which no point of a voxel reaching within ``NEAR_DEPTH``
    of the image plane lies: ``NEAR_DEPTH`` plus the voxel's ``depth_extent`` (its extent
    along the optical axis, ``Σ_a |R[a, 2]|`` for rotation R, at most √3), over the most
    oblique pixel ray, plus a margin for rounding."""
    slope_x = (width / 2 - 0.5) / fx
    slope_y = (height / 2 - 0.5) / fy
    return (NEAR_DEPTH + depth_extent) * math.hypot(1.0, slope_x, slope_y) + 0.01


def near_reach(length: float) -> int:
    """Voxels from the optical centre's voxel (per axis) that a walk of ``length`` grid units
    can reach; the near box is ``2·reach + 1`` voxels wide."""
    return math.ceil(length) + 2


@njit(cache=True, inline="always")
def grid_point(point: np.ndarray, keys: np.ndarray, resolution: float) -> np.ndarray:
    """(3,) grid units of the world point ``point`` (3,) (m); ``keys``: :func:`origin_keys`."""
    out = np.empty(3)
    for a in range(3):
        out[a] = grid_coordinate(point[a], keys[a], resolution)
    return out


@njit(cache=True, inline="always")
def origin_keys(grid_origin: np.ndarray, resolution: float) -> np.ndarray:
    """(3,) :func:`envs.voxel_walk.origin_key` of each axis, computed once per frame."""
    keys = np.empty(3)
    for a in range(3):
        keys[a] = origin_key(grid_origin[a], resolution)
    return keys


@njit(cache=True, inline="always")
def _voxel_of(start: np.ndarray) -> tuple[int, int, int]:
    """(i, j, k) of the voxel holding ``start`` (3,), grid units."""
    return int(math.floor(start[0])), int(math.floor(start[1])), int(math.floor(start[2]))


@njit(cache=True, parallel=True)
def trace_frame(
    grid: tuple,
    points: np.ndarray,
    pixels: np.ndarray,
    origin: np.ndarray,
    rotation: np.ndarray,
    focal: tuple[float, float],
    image_shape: tuple[int, int],
    near_length: float,
    buffers: RayBuffers,
) -> int:
    """Fill ``buffers`` for a frame's rays, mark every endpoint voxel in the grid HIT and, in
    ``buffers.near``, every voxel each ray passes through in its first ``near_length`` grid
    units (the whole ray when shorter).

    Args:
        grid: the map, as :func:`insert_frame` takes it.
        points: (N, 3) world points (m) of the valid pixels, in increasing pixel order.
        pixels: (N,) increasing flat pixel index ``row·W + column`` of each point.
        origin: (3,) optical centre (m), inside the grid; rotation: (3, 3) camera → world.
        focal: ``(fx, fy)`` in pixels; image_shape: ``(H, W)``.

    Returns:
        The first row whose point is not finite, does not project onto its pixel within
        ``PIXEL_TOLERANCE`` or lies behind the camera; -1 if none.

    Segments are computed as :func:`envs.voxel_walk.walk_setup` does. All rays leave the
    optical centre's voxel, whose near box lies inside the grid, so their first voxels are
    walked without clipping.
    Threads only ever store HIT into ``marks`` and 1 into ``buffers.near``, so overlapping
    stores agree.
    """
    _, marks, _, _, shape, grid_origin, resolution = grid
    n = points.shape[0]
    height, width = image_shape
    segments, lengths, hit_voxels, tiles, bounds, near = buffers
    tile = 1 << TILE_SHIFT
    n_tile_rows = tiles.shape[0]
    first_bad = np.full(n_tile_rows, n, np.int64)
    keys = origin_keys(grid_origin, resolution)
    start = grid_point(origin, keys, resolution)
    first = _voxel_of(start)
    reach = (near.shape[0] - 1) // 2
    # Each tile row of the image is one task: its points are contiguous and its tiles its own.
    ranges = np.searchsorted(pixels, np.arange(n_tile_rows + 1) * (tile * width))
    for tile_row in prange(n_tile_rows):
        for p in range(tile_row * tile * width, min(height, (tile_row + 1) * tile) * width):
            lengths[p] = -1.0
        tiles[tile_row] = -1.0
        low_x = low_y = low_z = np.inf
        high_x = high_y = high_z = -np.inf
        for r in range(ranges[tile_row], ranges[tile_row + 1]):
            if not (
                np.isfinite(points[r, 0])
                and np.isfinite(points[r, 1])
                and np.isfinite(points[r, 2])
            ):
                first_bad[tile_row] = min(first_bad[tile_row], r)
                hit_voxels[r] = -1
                continue
            p = pixels[r]
            flat = 0
            inside = True
            length2 = 0.0
            low_x, high_x = min(low_x, points[r, 0]), max(high_x, points[r, 0])
            low_y, high_y = min(low_y, points[r, 1]), max(high_y, points[r, 1])
            low_z, high_z = min(low_z, points[r, 2]), max(high_z, points[r, 2])
            for a in range(3):
                end = grid_coordinate(points[r, a], keys[a], resolution)
                d = end - start[a]
                segments[p, a] = d
                length2 += d * d
                g = np.floor(end)  # a float: a point far outside is beyond any int64
                inside = inside and 0.0 <= g < shape[a]
                flat = flat * shape[a] + int(g) if inside else 0
            hit_voxels[r] = flat if inside else -1
            if inside:
                marks[flat] = HIT  # threads may store the same HIT into one byte
            length = math.sqrt(length2)
            lengths[p] = length
            row, column = divmod(p, width)
            tiles[tile_row, column >> TILE_SHIFT] = max(
                tiles[tile_row, column >> TILE_SHIFT], length
            )
            px = points[r, 0] - origin[0]
            py = points[r, 1] - origin[1]
            pz = points[r, 2] - origin[2]
            cx = rotation[0, 0] * px + rotation[1, 0] * py + rotation[2, 0] * pz
            cy = rotation[0, 1] * px + rotation[1, 1] * py + rotation[2, 1] * pz
            cz = rotation[0, 2] * px + rotation[1, 2] * py + rotation[2, 2] * pz
            # |f·x/z + W/2 − 0.5 − column| <= tolerance, without dividing by z.
            slack = PIXEL_TOLERANCE * cz
            off_x = focal[0] * cx + (width / 2 - 0.5 - column) * cz
            off_y = focal[1] * cy + (height / 2 - 0.5 - row) * cz
            if not (cz > 0.0 and abs(off_x) <= slack and abs(off_y) <= slack):
                first_bad[tile_row] = min(first_bad[tile_row], r)
            stop = min(1.0, near_length / length) if length > 0.0 else 0.0
            _walk_first_voxels(near, reach, first, start, segments[p], stop, shape)
        bounds[tile_row, 0, 0], bounds[tile_row, 0, 1], bounds[tile_row, 0, 2] = low_x, low_y, low_z
        bounds[tile_row, 1, 0], bounds[tile_row, 1, 1], bounds[tile_row, 1, 2] = (
            high_x,
            high_y,
            high_z,
        )
    bad = first_bad.min() if n_tile_rows else n
    return -1 if bad >= n else bad


@njit(cache=True, inline="always")
def _walk_first_voxels(near, reach, first, start, segment, stop, shape) -> None:  # noqa: ANN001
    """Set ``near`` (the box of ``2·reach + 1`` voxels centred on voxel ``first``) to 1 at the
    voxels ``segment`` (3,) (grid units, from ``start``) passes through for parameters in
    ``[0, stop)`` (1 = its endpoint), starting in ``first`` (i, j, k) and leaving the walk
    when it leaves the grid."""
    i, j, k = first
    dx, dy, dz = segment[0], segment[1], segment[2]
    # Each crossing parameter is its own division (face − start) / d, not a running sum of
    # 1/d: a ray ending exactly on a face then crosses it at t = 1 exactly and stops there,
    # instead of stepping into the voxel beyond, which it only touches at its endpoint.
    tx = ((i + 1 if dx > 0.0 else i) - start[0]) / dx if dx != 0.0 else np.inf
    ty = ((j + 1 if dy > 0.0 else j) - start[1]) / dy if dy != 0.0 else np.inf
    tz = ((k + 1 if dz > 0.0 else k) - start[2]) / dz if dz != 0.0 else np.inf
    while True:
        a, b, c = i - first[0] + reach, j - first[1] + reach, k - first[2] + reach
        if near[a, b, c] == 0:
            near[a, b, c] = 1
        if tx <= ty and tx <= tz:
            if tx >= stop:
                return
            i += 1 if dx > 0.0 else -1
            tx = ((i + 1 if dx > 0.0 else i) - start[0]) / dx
            if i < 0 or i >= shape[0]:
                return
        elif ty <= tz:
            if ty >= stop:
                return
            j += 1 if dy > 0.0 else -1
            ty = ((j + 1 if dy > 0.0 else j) - start[1]) / dy
            if j < 0 or j >= shape[1]:
                return
        else:
            if tz >= stop:
                return
            k += 1 if dz > 0.0 else -1
            tz = ((k + 1 if dz > 0.0 else k) - start[2]) / dz
            if k < 0 or k >= shape[2]:
                return


@njit(cache=True)
def settle_near(
    grid: tuple,
    near: np.ndarray,
    start: np.ndarray,
    origin: np.ndarray,
    update: tuple,
    discard: bool,
) -> tuple[float, int, int, int]:
    """Update the voxels of the near box (``near``, centred on the voxel of ``start``, the
    optical centre in grid units) before :func:`free_frustum_voxels` runs: HIT voxels get the
    occupied update, voxels a ray's first steps passed the free update; both are marked
    SETTLED (:func:`clear_settled` clears them) and ``near`` is cleared. With ``discard``
    nothing is updated or marked: a rejected frame leaves no trace.

    ``grid`` as :func:`insert_frame` takes it. Returns ``(entropy_change_bits,
    surface_change, n_free, n_hit)``.
    """
    log_odds, marks, blocks, block_shape, shape, _, _ = grid
    reach = (near.shape[0] - 1) // 2
    first = _voxel_of(start)
    d_entropy = 0.0
    d_surface = 0
    n_free = 0
    n_hit = 0
    for a in range(near.shape[0]):
        i = first[0] - reach + a
        for b in range(near.shape[1]):
            j = first[1] - reach + b
            for c in range(near.shape[2]):
                k = first[2] - reach + c
                passed = near[a, b, c] == 1
                near[a, b, c] = 0
                if discard or not (0 <= i < shape[0] and 0 <= j < shape[1] and 0 <= k < shape[2]):
                    continue
                flat = (i * shape[1] + j) * shape[2] + k
                if marks[flat] == HIT:
                    de, ds = apply_hit(grid, flat, (i, j, k), origin, update)
                    n_hit += 1
                elif passed:
                    de, ds = apply_update(
                        log_odds, blocks, block_shape, flat, (i, j, k), update[0], update[4], update
                    )
                    n_free += 1
                else:
                    continue
                marks[flat] = SETTLED
                d_entropy += de
                d_surface += ds
    return d_entropy, d_surface, n_free, n_hit


@njit(cache=True)
def clear_settled(marks: np.ndarray, reach: int, start: np.ndarray, shape: np.ndarray) -> None:
    """Clear the SETTLED marks of the near box (``2·reach + 1`` voxels around ``start``)."""
    first = _voxel_of(start)
    for i in range(max(first[0] - reach, 0), min(first[0] + reach + 1, shape[0])):
        for j in range(max(first[1] - reach, 0), min(first[1] + reach + 1, shape[1])):
            for k in range(max(first[2] - reach, 0), min(first[2] + reach + 1, shape[2])):
                flat = (i * shape[1] + j) * shape[2] + k
                if marks[flat] == SETTLED:
                    marks[flat] = UNMARKED


@njit(cache=True)
def valid_pixels(depth: np.ndarray) -> np.ndarray:
    """Flat indices (row-major) of the finite pixels of a (H, W) depth image."""
    flat = depth.ravel()
    pixels = np.empty(flat.shape[0], np.int64)
    count = 0
    for p in range(flat.shape[0]):
        if np.isfinite(flat[p]):
            pixels[count] = p
            count += 1
    return pixels[:count]


@njit(cache=True)
def insert_frame(
    grid: tuple,
    points: np.ndarray,
    pixels: np.ndarray,
    origin: np.ndarray,
    rotation: np.ndarray,
    focal: tuple[float, float],
    image_shape: tuple[int, int],
    near_length: float,
    buffers: RayBuffers,
    update: tuple,
) -> tuple[int, float, int, int, int]:
    """Insert one frame: :func:`trace_frame`, :func:`settle_near`, :func:`free_frustum_voxels`,
    :func:`clear_settled`, in one call (each call from Python costs tens of microseconds).

    Args:
        grid: ``(log_odds, marks, blocks, block_shape, shape, grid_origin, resolution)`` of
            the map (flat arrays as in :mod:`envs.voxel_kernels`).
        points, pixels, origin, rotation, focal, image_shape, near_length: as
            :func:`trace_frame`; the near box around the optical centre's voxel must lie
            inside the grid.
        buffers: scratch for frames of this size; update: as
            :func:`envs.voxel_kernels.apply_update`.

    Returns:
        ``(bad_row, entropy_change_bits, surface_change, n_free_updates, n_hit_updates)``;
        with ``bad_row >= 0`` (see :func:`trace_frame`) the map is left as it was.
    """
    _, marks, _, _, shape, grid_origin, resolution = grid
    start = grid_point(origin, origin_keys(grid_origin, resolution), resolution)
    bad_row = trace_frame(
        grid, points, pixels, origin, rotation, focal, image_shape, near_length, buffers
    )
    near = settle_near(grid, buffers.near, start, origin, update, bad_row >= 0)
    if bad_row >= 0:
        for r in range(points.shape[0]):
            if buffers.hit_voxels[r] >= 0:
                marks[buffers.hit_voxels[r]] = UNMARKED
        return bad_row, 0.0, 0, 0, 0
    far = free_frustum_voxels(
        grid,
        start,
        rotation,
        focal,
        image_shape,
        buffers.segments,
        buffers.lengths,
        buffers.tiles,
        buffers.bounds,
        origin,
        update,
    )
    clear_settled(marks, (buffers.near.shape[0] - 1) // 2, start, shape)
    return -1, far[0] + near[0], far[1] + near[1], far[2] + near[2], far[3] + near[3]
