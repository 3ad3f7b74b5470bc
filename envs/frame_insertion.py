"""Compiled insertion of a depth camera's frame, voxel by voxel instead of ray by ray.

A frame's rays leave one optical centre through a pinhole pixel grid, so near the camera tens
of rays cross each voxel: walking every ray of a 224 × 171 frame at 2–4 m visits ~3 M voxels
for ~60 k distinct ones. Here each voxel of the camera's frustum is visited once instead. The
ray of the pixel looking at the voxel's centre is tested first; if it does not pass through
the voxel, the voxel's box is projected into the image and every pixel whose centre falls in
the projection's bounding rectangle is tested (only these rays can enter the box), unless a
tile of per-pixel ray lengths shows none of them reaches the box (voxels behind surfaces).

This is the free set of the ray walk of :func:`envs.voxel_kernels.mark_cloud`: the voxels a
segment (optical centre → point) passes through with positive length. The 6-connected walk
also steps through one side neighbour where a ray runs exactly through a voxel edge; nothing
else differs.

Voxels reaching within ``NEAR_DEPTH`` voxels of the image plane cannot be projected; they lie
within a few voxels of the optical centre, where each ray's first voxels are walked instead.

Grid units: positions are ``(world − grid_origin) / resolution``, so voxel ``(i, j, k)`` is the
box ``[i, i+1) × [j, j+1) × [k, k+1)``. Camera frame as :mod:`envs.camera` (OpenCV optical).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from envs.voxel_kernels import HIT, UNMARKED, apply_update, hit_log_odds

NEAR_DEPTH = 0.1  # grid units: a voxel is projected when all its corners lie this far in front
TILE_SHIFT = 3  # ray-length tiles of 8 × 8 pixels
PIXEL_TOLERANCE = 1e-3  # pixels: how far a point may project from its own pixel centre
COLUMN_RUN = 16  # consecutive voxel columns per run of the frustum pass
N_TASKS = 64  # parallel tasks of the frustum pass; fixed, so sums add up in a fixed order
RAY_RECORD = 8  # floats per pixel in RayBuffers.rays
LENGTH = 6  # where a record keeps the segment length
SETTLED = np.uint8(3)  # mark of a near voxel already updated by settle_near
_SLACK = 1e-9  # keeps the per-column interval bounds conservative under rounding


class RayBuffers(NamedTuple):
    """Scratch of one frame's rays, kept between frames of the same size.

    Attributes:
        rays: (H·W, 8) per pixel: its segment (point − optical centre, grid units, 3), the
            segment's componentwise inverse (3, inf for a zero component), its length (grid
            units; -1 for a pixel without a point) and padding, so that one pixel's record is
            one 64-byte cache line.
        hit_voxels: (H·W,) flat index of each point's voxel, -1 outside the grid (by point).
        tiles: (ceil(H/8), ceil(W/8)) longest segment per 8 × 8 pixel tile, -1 if none.
        bounds: (ceil(H/8), 2, 3) min/max world point per tile row of the image.
        near: (B, B, B) uint8 over the box of voxels centred on the optical centre's voxel
            (``B = 2·near_reach(...) + 1``): 1 where a ray's first voxels passed
            (:func:`trace_frame`); all 0 between frames.
    """

    rays: np.ndarray
    hit_voxels: np.ndarray
    tiles: np.ndarray
    bounds: np.ndarray
    near: np.ndarray

    @classmethod
    def allocate(cls, height: int, width: int, near_box: int) -> RayBuffers:
        tile_rows = -(-height // (1 << TILE_SHIFT))
        tile_columns = -(-width // (1 << TILE_SHIFT))
        return cls(
            np.empty((height * width, RAY_RECORD)),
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


@njit(cache=True, parallel=True)
def trace_frame(
    marks: np.ndarray,
    points: np.ndarray,
    pixels: np.ndarray,
    origin: np.ndarray,
    rotation: np.ndarray,
    focal: tuple[float, float],
    image_shape: tuple[int, int],
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    near_length: float,
    buffers: RayBuffers,
) -> int:
    """Fill ``buffers`` for a frame's rays, mark every endpoint voxel in the grid HIT and, in
    ``buffers.near``, every voxel each ray passes through in its first ``near_length`` grid
    units (the whole ray when shorter).

    Args:
        marks: the map's flat uint8 mark grid.
        points: (N, 3) world points (m) of the valid pixels, in increasing pixel order.
        pixels: (N,) increasing flat pixel index ``row·W + column`` of each point.
        origin: (3,) optical centre (m), inside the grid; rotation: (3, 3) camera → world.
        focal: ``(fx, fy)`` in pixels; image_shape: ``(H, W)``.

    Returns:
        The first row whose point is not finite, does not project onto its pixel within
        ``PIXEL_TOLERANCE`` or lies behind the camera; -1 if none.

    Segments are computed as :func:`envs.voxel_kernels.walk_setup` does. All rays leave the
    optical centre's voxel, so their first voxels are walked without clipping or division.
    Threads only ever store HIT into ``marks`` and 1 into ``buffers.near``, so overlapping
    stores agree.
    """
    n = points.shape[0]
    height, width = image_shape
    rays, hit_voxels, tiles, bounds, near = buffers
    tile = 1 << TILE_SHIFT
    n_tile_rows = tiles.shape[0]
    first_bad = np.full(n_tile_rows, n, np.int64)
    start = (origin - grid_origin) / resolution
    first = (int(math.floor(start[0])), int(math.floor(start[1])), int(math.floor(start[2])))
    reach = (near.shape[0] - 1) // 2
    # Each tile row of the image is one task: its points are contiguous and its tiles its own.
    ranges = np.searchsorted(pixels, np.arange(n_tile_rows + 1) * (tile * width))
    for tile_row in prange(n_tile_rows):
        for p in range(tile_row * tile * width, min(height, (tile_row + 1) * tile) * width):
            rays[p, LENGTH] = -1.0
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
                end = (points[r, a] - grid_origin[a]) / resolution
                d = end - start[a]
                rays[p, a] = d
                rays[p, 3 + a] = 1.0 / d if d != 0.0 else np.inf
                length2 += d * d
                g = math.floor(end)
                inside = inside and 0 <= g < shape[a]
                flat = flat * shape[a] + int(g) if inside else 0
            hit_voxels[r] = flat if inside else -1
            if inside:
                marks[flat] = HIT  # threads may store the same HIT into one byte
            length = math.sqrt(length2)
            rays[p, LENGTH] = length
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
            _walk_first_voxels(near, reach, first, start, rays, p, stop, shape)
        bounds[tile_row, 0, 0], bounds[tile_row, 0, 1], bounds[tile_row, 0, 2] = low_x, low_y, low_z
        bounds[tile_row, 1, 0], bounds[tile_row, 1, 1], bounds[tile_row, 1, 2] = (
            high_x,
            high_y,
            high_z,
        )
    bad = first_bad.min() if n_tile_rows else n
    return -1 if bad >= n else bad


@njit(cache=True, inline="always")
def _walk_first_voxels(near, reach, first, start, rays, p, stop, shape) -> None:  # noqa: ANN001
    """Set ``near`` (the box of ``2·reach + 1`` voxels centred on voxel ``first``) to 1 at the
    voxels the segment of pixel ``p`` passes through for parameters in ``[0, stop)`` (1 = its
    endpoint), starting in ``first`` (i, j, k) and leaving the walk when it leaves the grid."""
    i, j, k = first
    tx = ty = tz = np.inf
    if rays[p, 0] != 0.0:
        tx = ((i + 1 if rays[p, 0] > 0.0 else i) - start[0]) * rays[p, 3]
    if rays[p, 1] != 0.0:
        ty = ((j + 1 if rays[p, 1] > 0.0 else j) - start[1]) * rays[p, 4]
    if rays[p, 2] != 0.0:
        tz = ((k + 1 if rays[p, 2] > 0.0 else k) - start[2]) * rays[p, 5]
    while True:
        a, b, c = i - first[0] + reach, j - first[1] + reach, k - first[2] + reach
        if near[a, b, c] == 0:
            near[a, b, c] = 1
        if tx <= ty and tx <= tz:
            if tx >= stop:
                return
            i += 1 if rays[p, 0] > 0.0 else -1
            tx += abs(rays[p, 3])
            if i < 0 or i >= shape[0]:
                return
        elif ty <= tz:
            if ty >= stop:
                return
            j += 1 if rays[p, 1] > 0.0 else -1
            ty += abs(rays[p, 4])
            if j < 0 or j >= shape[1]:
                return
        else:
            if tz >= stop:
                return
            k += 1 if rays[p, 2] > 0.0 else -1
            tz += abs(rays[p, 5])
            if k < 0 or k >= shape[2]:
                return


@njit(cache=True, inline="always")
def _enters(start, rays, p, i, j, k) -> bool:  # noqa: ANN001
    """Whether the segment of pixel ``p`` (grid units, from ``start``) passes through voxel
    ``(i, j, k)`` with positive length; False for a pixel without a point."""
    if rays[p, LENGTH] < 0.0:
        return False
    low, high = _span(start[0], rays[p, 0], rays[p, 3], i, 0.0, 1.0)
    low, high = _span(start[1], rays[p, 1], rays[p, 4], j, low, high)
    low, high = _span(start[2], rays[p, 2], rays[p, 5], k, low, high)
    return low < high


@njit(cache=True, inline="always")
def _span(s, d, inv, index, low, high):  # noqa: ANN001, ANN202
    """Narrow the parameter interval ``[low, high)`` of a segment from ``s`` along ``d``
    (inverse ``inv``) on one axis to where it lies in ``[index, index + 1)``."""
    if d == 0.0:
        return (low, high) if index <= s < index + 1 else (1.0, 0.0)
    t0 = (index - s) * inv
    t1 = t0 + inv
    return max(low, min(t0, t1)), min(high, max(t0, t1))


@njit(cache=True, inline="always")
def _interval(value: float, slope: float, k_low: int, k_high: int) -> tuple[int, int]:
    """Narrow ``[k_low, k_high]`` to the k with ``value + slope·k >= 0`` (conservatively)."""
    if slope > 0.0:
        return max(k_low, math.ceil(-value / slope - _SLACK)), k_high
    if slope < 0.0:
        return k_low, min(k_high, math.floor(-value / slope + _SLACK))
    return (k_low, k_high) if value >= -_SLACK else (1, 0)


@njit(cache=True, inline="always")
def _box_extent(axes: np.ndarray, coefficient: np.ndarray) -> float:
    """Half the spread of ``coefficient · c`` over a voxel's corners, ``c`` its camera-frame
    coordinates (rows of ``axes`` (3, 3): the world grid axes in the camera frame)."""
    return 0.5 * (
        abs(coefficient[0] * axes[0, 0] + coefficient[1] * axes[0, 1] + coefficient[2] * axes[0, 2])
        + abs(
            coefficient[0] * axes[1, 0] + coefficient[1] * axes[1, 1] + coefficient[2] * axes[1, 2]
        )
        + abs(
            coefficient[0] * axes[2, 0] + coefficient[1] * axes[2, 1] + coefficient[2] * axes[2, 2]
        )
    )


@njit(cache=True, inline="always")
def _pixel_range(low, high, inv_near, inv_far, focal, centre, size):  # noqa: ANN001, ANN201
    """Inclusive pixel index range whose centres can see a box spanning ``[low, high]`` across
    and ``[near, far]`` (> 0, given as ``1/near``, ``1/far``) along the optical axis (camera
    frame, any common unit)."""
    first = low * (inv_far if low >= 0.0 else inv_near)
    last = high * (inv_near if high >= 0.0 else inv_far)
    return (
        max(0, math.ceil(focal * first + centre - 1e-6)),
        min(size - 1, math.floor(focal * last + centre + 1e-6)),
    )


@njit(cache=True)
def _segment_box(bounds, start, grid_origin, resolution, shape):  # noqa: ANN001, ANN202
    """Inclusive voxel-index box (two (3,) arrays) of the optical centre (``start``, grid
    units, inside the grid) and every point (``bounds`` of :class:`RayBuffers`), clipped to
    the grid: it holds every segment."""
    box_min = np.empty(3, np.int64)
    box_max = np.empty(3, np.int64)
    for a in range(3):
        low = start[a]
        high = start[a]
        for row in range(bounds.shape[0]):
            low = min(low, (bounds[row, 0, a] - grid_origin[a]) / resolution)
            high = max(high, (bounds[row, 1, a] - grid_origin[a]) / resolution)
        box_min[a] = min(max(int(math.floor(low)), 0), shape[a] - 1)
        box_max[a] = min(max(int(math.floor(high)), 0), shape[a] - 1)
    return box_min, box_max


@njit(cache=True)
def _dealt_columns(task: int, n_tasks: int, n_columns: int) -> np.ndarray:
    """Column indices of ``task``: runs of ``COLUMN_RUN`` consecutive columns, every
    ``n_tasks``-th run."""
    columns = np.empty(n_columns // n_tasks + COLUMN_RUN, np.int64)
    count = 0
    for run_start in range(task * COLUMN_RUN, n_columns, n_tasks * COLUMN_RUN):
        for c in range(run_start, min(run_start + COLUMN_RUN, n_columns)):
            columns[count] = c
            count += 1
    return columns[:count]


@njit(cache=True)
def _longest(tiles: np.ndarray) -> float:
    """The longest segment of the frame (its tiles' maximum), serially."""
    longest = -1.0
    for value in tiles.ravel():
        longest = max(longest, value)
    return longest


@njit(cache=True)
def ordered_sum(values: np.ndarray) -> float:
    """Sum in index order: inside a parallel kernel np.sum becomes a reduction whose order
    depends on how the threads split it."""
    total = 0.0
    for v in values:
        total += v
    return total


@njit(cache=True, inline="always")
def _any_ray_enters(start, rays, tiles, width, rect, i, j, k) -> bool:  # noqa: ANN001
    """Whether a ray of a pixel in ``rect`` (first/last column, first/last row) passes through
    voxel ``(i, j, k)``. Only rays long enough to reach the voxel can, so tiles whose longest
    ray falls short are skipped whole, and so are short rays in the others."""
    col0, col1, row0, row1 = rect
    gap_x = max(i - start[0], start[0] - i - 1.0, 0.0)
    gap_y = max(j - start[1], start[1] - j - 1.0, 0.0)
    gap_z = max(k - start[2], start[2] - k - 1.0, 0.0)
    nearest = math.sqrt(gap_x * gap_x + gap_y * gap_y + gap_z * gap_z)
    size = 1 << TILE_SHIFT
    for ty in range(row0 >> TILE_SHIFT, (row1 >> TILE_SHIFT) + 1):
        for tx in range(col0 >> TILE_SHIFT, (col1 >> TILE_SHIFT) + 1):
            if tiles[ty, tx] < nearest:
                continue
            for row in range(max(row0, ty * size), min(row1, ty * size + size - 1) + 1):
                for col in range(max(col0, tx * size), min(col1, tx * size + size - 1) + 1):
                    p = row * width + col
                    if rays[p, LENGTH] >= nearest and _enters(start, rays, p, i, j, k):
                        return True
    return False


@njit(cache=True, parallel=True)
def free_frustum_voxels(
    grid: tuple,
    start: np.ndarray,
    rotation: np.ndarray,
    focal: tuple[float, float],
    image_shape: tuple[int, int],
    buffers: RayBuffers,
    origin: np.ndarray,
    update: tuple,
) -> tuple[float, int, int, int]:
    """Apply the occupied update to every HIT voxel and the free update to every unmarked
    voxel that a frame's ray enters, among the voxels whose corners all lie at least
    ``NEAR_DEPTH`` in front of the camera; SETTLED voxels (:func:`settle_near`) are skipped.

    Args:
        grid: the map, as :func:`insert_frame` takes it.
        start: (3,) optical centre in grid units; rotation: (3, 3) camera → world.
        buffers: filled by :func:`trace_frame` for the frame.
        origin: (3,) optical centre (m).
        update: as :func:`envs.voxel_kernels.apply_update`.

    Returns:
        ``(entropy_change_bits, surface_change, n_free_updates, n_hit_updates)``.
    """
    log_odds, marks, blocks, block_shape, shape, grid_origin, resolution = grid
    rays, tiles = buffers.rays, buffers.tiles
    height, width = image_shape
    fx, fy = focal
    centre_x = width / 2 - 0.5
    centre_y = height / 2 - 0.5
    axes = np.ascontiguousarray(rotation)  # row a of R is R^T e_a, grid axis a in camera frame
    half_x = (width / 2 - 0.5) / fx  # |x/z| of the outermost pixel centres
    half_y = (height / 2 - 0.5) / fy
    planes = np.array(
        [[1.0, 0.0, half_x], [-1.0, 0.0, half_x], [0.0, 1.0, half_y], [0.0, -1.0, half_y]]
    )
    plane_extent = np.empty(4)
    plane_slope = np.empty(4)
    for p in range(4):
        plane_extent[p] = _box_extent(axes, planes[p])
        plane_slope[p] = planes[p] @ axes[2]
    extent_x = _box_extent(axes, np.array([1.0, 0.0, 0.0]))
    extent_y = _box_extent(axes, np.array([0.0, 1.0, 0.0]))
    extent_z = _box_extent(axes, np.array([0.0, 0.0, 1.0]))
    max_length = _longest(tiles)
    half_diagonal = 0.5 * (axes[0] + axes[1] + axes[2])
    box_min, box_max = _segment_box(buffers.bounds, start, grid_origin, resolution, shape)
    n_y = box_max[1] - box_min[1] + 1
    n_columns = (box_max[0] - box_min[0] + 1) * n_y
    # Runs of columns are dealt out round-robin to a fixed number of tasks: the frustum widens
    # with depth, so contiguous ranges of columns would give one thread most of the work, and
    # single columns would defeat the prefetcher (each column is a few cache lines).
    n_tasks = min(n_columns, N_TASKS)
    task_entropy = np.zeros(n_tasks)
    task_surface = np.zeros(n_tasks, np.int64)
    task_free = np.zeros(n_tasks, np.int64)
    task_hit = np.zeros(n_tasks, np.int64)
    for task in prange(n_tasks):
        d_entropy = 0.0
        d_surface = 0
        n_free = 0
        n_hit = 0
        for c in _dealt_columns(task, n_tasks, n_columns):
            i = box_min[0] + c // n_y
            j = box_min[1] + c % n_y
            # Camera coordinates of the centre of voxel (i, j, 0); each k adds axes[2].
            mx0 = (i - start[0]) * axes[0, 0] + (j - start[1]) * axes[1, 0] - start[2] * axes[2, 0]
            my0 = (i - start[0]) * axes[0, 1] + (j - start[1]) * axes[1, 1] - start[2] * axes[2, 1]
            mz0 = (i - start[0]) * axes[0, 2] + (j - start[1]) * axes[1, 2] - start[2] * axes[2, 2]
            mx0 += half_diagonal[0]
            my0 += half_diagonal[1]
            mz0 += half_diagonal[2]
            k_low, k_high = box_min[2], box_max[2]
            for p in range(4):  # the box reaches the inner side of each frustum plane
                value = planes[p, 0] * mx0 + planes[p, 1] * my0 + planes[p, 2] * mz0
                k_low, k_high = _interval(value + plane_extent[p], plane_slope[p], k_low, k_high)
            # Every corner at least NEAR_DEPTH in front, the nearest no deeper than any ray.
            k_low, k_high = _interval(
                mz0 - extent_z - NEAR_DEPTH - _SLACK, axes[2, 2], k_low, k_high
            )
            k_low, k_high = _interval(max_length - mz0 + extent_z, -axes[2, 2], k_low, k_high)
            row_offset = (i * shape[1] + j) * shape[2]
            for k in range(k_low, k_high + 1):
                flat = row_offset + k
                mark = marks[flat]
                if mark == HIT:
                    de, ds = _apply_hit(grid, flat, (i, j, k), origin, update)
                    d_entropy += de
                    d_surface += ds
                    n_hit += 1
                    continue
                if mark != UNMARKED:  # SETTLED
                    continue
                mx = mx0 + k * axes[2, 0]
                my = my0 + k * axes[2, 1]
                mz = mz0 + k * axes[2, 2]
                near = mz - extent_z
                if near <= NEAR_DEPTH:
                    continue
                # The ray of the pixel looking at the voxel's centre first: it frees most
                # voxels at once.
                inv_mid = 1.0 / mz
                mid_col = min(
                    max(int(math.floor(fx * mx * inv_mid + centre_x + 0.5)), 0), width - 1
                )
                mid_row = min(
                    max(int(math.floor(fy * my * inv_mid + centre_y + 0.5)), 0), height - 1
                )
                free = _enters(start, rays, mid_row * width + mid_col, i, j, k)
                if not free:
                    inv_near = 1.0 / near
                    inv_far = 1.0 / (mz + extent_z)
                    col0, col1 = _pixel_range(
                        mx - extent_x, mx + extent_x, inv_near, inv_far, fx, centre_x, width
                    )
                    row0, row1 = _pixel_range(
                        my - extent_y, my + extent_y, inv_near, inv_far, fy, centre_y, height
                    )
                    free = (
                        col0 <= col1
                        and row0 <= row1
                        and _any_ray_enters(
                            start,
                            rays,
                            tiles,
                            width,
                            (col0, col1, row0, row1),
                            i,
                            j,
                            k,
                        )
                    )
                if free:
                    de, ds = apply_update(
                        log_odds, blocks, block_shape, flat, (i, j, k), update[0], True, update
                    )
                    d_entropy += de
                    d_surface += ds
                    n_free += 1
        task_entropy[task] = d_entropy
        task_surface[task] = d_surface
        task_free[task] = n_free
        task_hit[task] = n_hit
    return ordered_sum(task_entropy), task_surface.sum(), task_free.sum(), task_hit.sum()


@njit(cache=True)
def _apply_hit(grid, flat, index, origin, update):  # noqa: ANN001, ANN202
    """Apply the occupied update to HIT voxel ``flat`` at ``index`` of ``grid`` (as
    :func:`insert_frame` takes it) and clear its mark."""
    log_odds, marks, blocks, block_shape, _, grid_origin, resolution = grid
    marks[flat] = UNMARKED
    increment = hit_log_odds(index, origin, grid_origin, resolution, update)
    return apply_update(log_odds, blocks, block_shape, flat, index, increment, False, update)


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
    first = (int(math.floor(start[0])), int(math.floor(start[1])), int(math.floor(start[2])))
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
                    de, ds = _apply_hit(grid, flat, (i, j, k), origin, update)
                    n_hit += 1
                elif passed:
                    de, ds = apply_update(
                        log_odds, blocks, block_shape, flat, (i, j, k), update[0], True, update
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
    first = (int(math.floor(start[0])), int(math.floor(start[1])), int(math.floor(start[2])))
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
            :func:`trace_frame`; the optical centre must lie inside the grid.
        buffers: scratch for frames of this size; update: as
            :func:`envs.voxel_kernels.apply_update`.

    Returns:
        ``(bad_row, entropy_change_bits, surface_change, n_free_updates, n_hit_updates)``;
        with ``bad_row >= 0`` (see :func:`trace_frame`) the map is left as it was.
    """
    log_odds, marks, blocks, block_shape, shape, grid_origin, resolution = grid
    start = (origin - grid_origin) / resolution
    bad_row = trace_frame(
        marks,
        points,
        pixels,
        origin,
        rotation,
        focal,
        image_shape,
        grid_origin,
        resolution,
        shape,
        near_length,
        buffers,
    )
    near = settle_near(grid, buffers.near, start, origin, update, bad_row >= 0)
    if bad_row >= 0:
        for r in range(points.shape[0]):
            if buffers.hit_voxels[r] >= 0:
                marks[buffers.hit_voxels[r]] = UNMARKED
        return bad_row, 0.0, 0, 0, 0
    far = free_frustum_voxels(grid, start, rotation, focal, image_shape, buffers, origin, update)
    clear_settled(marks, (buffers.near.shape[0] - 1) // 2, start, shape)
    return -1, far[0] + near[0], far[1] + near[1], far[2] + near[2], far[3] + near[3]
