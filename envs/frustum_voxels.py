"""The voxel pass of depth-frame insertion: every voxel of a camera's frustum, once.

For each voxel column of the box holding the frame's segments, the frustum planes give the
range of voxels a ray can enter. Each of those is tested against the ray of the pixel looking
at its centre first (it frees most voxels at once, by its length alone wherever that ray must
cross the voxel's inscribed ball: see :func:`centre_ray_depth`); if that ray misses, the box is
projected into the image and the pixels whose centres fall in the projection's bounding
rectangle are tested (only their rays can enter the box), tile by tile, skipping the 8 × 8
pixel tiles whose rays all stop short of the voxel (voxels behind surfaces). A voxel is free
when a segment (optical centre → point) passes through it with positive length; HIT voxels
get the occupied update instead. The rays come from :func:`envs.frame_insertion.trace_frame`.

Voxels reaching within ``NEAR_DEPTH`` voxels of the image plane cannot be projected; the
caller finds those by walking each ray's first voxels.

Grid units: positions are :func:`envs.voxel_walk.grid_coordinate` of world positions, so
voxel ``(i, j, k)`` is the box ``[i, i+1) × [j, j+1) × [k, k+1)``. Camera frame as
:mod:`envs.camera` (OpenCV optical).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from envs.voxel_kernels import HIT, UNMARKED, apply_update, hit_log_odds, ordered_sum
from envs.voxel_walk import grid_coordinate, origin_key

PIXEL_TOLERANCE = 1e-3  # pixels: how far a frame's point may project from its own pixel centre
NEAR_DEPTH = 0.1  # grid units: a voxel is projected when all its corners lie this far in front
TILE_SHIFT = 3  # ray-length tiles of 8 × 8 pixels
COLUMN_RUN = 16  # consecutive voxel columns per run of the pass
N_TASKS = 64  # parallel tasks of the pass; fixed, so sums add up in a fixed order
_SLACK = 1e-9  # keeps the per-column interval bounds conservative under rounding


@njit(cache=True, inline="always")
def _enters(start, segments, lengths, p, i, j, k) -> bool:  # noqa: ANN001
    """Whether the segment of pixel ``p`` (grid units, from ``start``) passes through voxel
    ``(i, j, k)`` with positive length; False for a pixel without a point."""
    if lengths[p] < 0.0:
        return False
    low, high = _span(start[0], segments[p, 0], i, 0.0, 1.0)
    low, high = _span(start[1], segments[p, 1], j, low, high)
    low, high = _span(start[2], segments[p, 2], k, low, high)
    return low < high


@njit(cache=True, inline="always")
def _span(s, d, index, low, high):  # noqa: ANN001, ANN202
    """Narrow the parameter interval ``[low, high)`` of a segment from ``s`` along ``d`` on one
    axis to where it lies in ``[index, index + 1)``."""
    if d == 0.0:
        return (low, high) if index <= s < index + 1 else (1.0, 0.0)
    # Each face by its own division: a segment ending exactly on a face (d = face − s, as
    # trace_frame computes it) then reaches it at t = 1 exactly, so the voxel beyond, which it
    # only touches at its endpoint, is not freed; (face − s)·(1/d) or t0 + 1/d can round
    # below 1 (they freed voxels behind grid-aligned walls).
    t0 = (index - s) / d
    t1 = (index + 1 - s) / d
    return max(low, min(t0, t1)), min(high, max(t0, t1))


@njit(cache=True, inline="always")
def _interval(value: float, slope: float, k_low: int, k_high: int) -> tuple[int, int]:
    """Narrow ``[k_low, k_high]`` to the k with ``value + slope·k >= 0`` (conservatively).

    The bound is compared as a float before it becomes an index: a nearly flat slope puts it
    far outside any int64 (converting such a float is undefined)."""
    if slope > 0.0:
        bound = np.ceil(-value / slope - _SLACK)
        if bound > k_high:
            return 1, 0
        return (int(bound) if bound > k_low else k_low), k_high
    if slope < 0.0:
        bound = np.floor(-value / slope + _SLACK)
        if bound < k_low:
            return 1, 0
        return k_low, (int(bound) if bound < k_high else k_high)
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
    units, inside the grid) and every point (``bounds`` of
    :class:`envs.frame_insertion.RayBuffers`), clipped to
    the grid: it holds every segment."""
    box_min = np.empty(3, np.int64)
    box_max = np.empty(3, np.int64)
    for a in range(3):
        low = start[a]
        high = start[a]
        key = origin_key(grid_origin[a], resolution)
        for row in range(bounds.shape[0]):
            low = min(low, grid_coordinate(bounds[row, 0, a], key, resolution))
            high = max(high, grid_coordinate(bounds[row, 1, a], key, resolution))
        # Clamped as floats: a point far outside the grid is beyond any int64.
        box_min[a] = int(min(max(np.floor(low), 0.0), shape[a] - 1.0))
        box_max[a] = int(min(max(np.floor(high), 0.0), shape[a] - 1.0))
    return box_min, box_max


@njit(cache=True)
def centre_ray_depth(fx: float, fy: float) -> float:
    """Depth (grid units, along the optical axis) up to which the ray of the pixel nearest a
    voxel centre's projection passes through the voxel's inscribed ball (radius 0.5).

    Through each image axis that ray's point projects within half a pixel plus
    ``PIXEL_TOLERANCE`` (checked by :func:`envs.frame_insertion.trace_frame`) of the centre's
    projection, so at depth z the ray passes within ``z·(0.5 + tolerance)·hypot(1/fx, 1/fy)``
    of the centre; both bounds are rounded the safe way.
    """
    return (0.5 - 1e-6) / ((0.5 + 2 * PIXEL_TOLERANCE) * math.hypot(1.0 / fx, 1.0 / fy))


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


@njit(cache=True, inline="always")
def _nearest_distance(start, i, j, k) -> float:  # noqa: ANN001
    """Distance (grid units) from ``start`` to the nearest point of voxel ``(i, j, k)``: a
    segment must be longer to enter it."""
    gap_x = max(i - start[0], start[0] - i - 1.0, 0.0)
    gap_y = max(j - start[1], start[1] - j - 1.0, 0.0)
    gap_z = max(k - start[2], start[2] - k - 1.0, 0.0)
    return math.sqrt(gap_x * gap_x + gap_y * gap_y + gap_z * gap_z)


@njit(cache=True, inline="always")
def _any_ray_enters(start, segments, lengths, tiles, width, rect, nearest, i, j, k) -> bool:  # noqa: ANN001
    """Whether a ray of a pixel in ``rect`` (first/last column, first/last row) passes through
    voxel ``(i, j, k)``, ``nearest`` (:func:`_nearest_distance`) away. Only rays long enough
    to reach the voxel can, so tiles whose longest ray falls short are skipped whole, and so
    are short rays in the others (by their lengths, without reading their segments)."""
    col0, col1, row0, row1 = rect
    size = 1 << TILE_SHIFT
    for ty in range(row0 >> TILE_SHIFT, (row1 >> TILE_SHIFT) + 1):
        for tx in range(col0 >> TILE_SHIFT, (col1 >> TILE_SHIFT) + 1):
            if tiles[ty, tx] < nearest:
                continue
            for row in range(max(row0, ty * size), min(row1, ty * size + size - 1) + 1):
                for col in range(max(col0, tx * size), min(col1, tx * size + size - 1) + 1):
                    p = row * width + col
                    if lengths[p] >= nearest and _enters(start, segments, lengths, p, i, j, k):
                        return True
    return False


@njit(cache=True, parallel=True)
def free_frustum_voxels(
    grid: tuple,
    start: np.ndarray,
    rotation: np.ndarray,
    focal: tuple[float, float],
    image_shape: tuple[int, int],
    segments: np.ndarray,
    lengths: np.ndarray,
    tiles: np.ndarray,
    bounds: np.ndarray,
    origin: np.ndarray,
    update: tuple,
) -> tuple[float, int, int, int]:
    """Apply the occupied update to every HIT voxel and the free update to every unmarked
    voxel that a frame's ray enters, among the voxels whose corners all lie at least
    ``NEAR_DEPTH`` in front of the camera; voxels with other marks (the near voxels that
    :func:`envs.frame_insertion.settle_near` updated) are skipped.

    Args:
        grid: the map, as :func:`envs.frame_insertion.insert_frame` takes it.
        start: (3,) optical centre in grid units; rotation: (3, 3) camera → world.
        segments, lengths, tiles, bounds: the frame's, as
            :class:`envs.frame_insertion.RayBuffers` holds them.
        origin: (3,) optical centre (m).
        update: as :func:`envs.voxel_kernels.apply_update`.

    Returns:
        ``(entropy_change_bits, surface_change, n_free_updates, n_hit_updates)``.
    """
    log_odds, marks, blocks, block_shape, shape, grid_origin, resolution = grid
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
    # Rows of an identity, not np.array literals: numba fails to compile those in this
    # function when it is called directly from Python.
    unit = np.eye(3)
    extent_x = _box_extent(axes, unit[0])
    extent_y = _box_extent(axes, unit[1])
    extent_z = _box_extent(axes, unit[2])
    max_length = _longest(tiles)
    through_depth = centre_ray_depth(fx, fy)
    half_diagonal = 0.5 * (axes[0] + axes[1] + axes[2])
    box_min, box_max = _segment_box(bounds, start, grid_origin, resolution, shape)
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
                    de, ds = apply_hit(grid, flat, (i, j, k), origin, update)
                    d_entropy += de
                    d_surface += ds
                    n_hit += 1
                    continue
                if mark != UNMARKED:  # settled near voxel
                    continue
                mx = mx0 + k * axes[2, 0]
                my = my0 + k * axes[2, 1]
                mz = mz0 + k * axes[2, 2]
                near = mz - extent_z
                if near <= NEAR_DEPTH:
                    continue
                # The ray of the pixel looking at the voxel's centre first: it frees most
                # voxels at once. Up to ``through_depth`` that ray passes through the voxel's
                # inscribed ball, so it enters the voxel if it reaches the centre's distance.
                inv_mid = 1.0 / mz
                mid_col = int(math.floor(fx * mx * inv_mid + centre_x + 0.5))
                mid_row = int(math.floor(fy * my * inv_mid + centre_y + 0.5))
                inside = 0 <= mid_col < width and 0 <= mid_row < height
                mid_col = min(max(mid_col, 0), width - 1)
                mid_row = min(max(mid_row, 0), height - 1)
                p = mid_row * width + mid_col
                reach = lengths[p]
                free = (
                    inside
                    and mz <= through_depth
                    and reach > 0.0
                    and reach * reach >= mx * mx + my * my + mz * mz + _SLACK
                )
                if not free:
                    # Behind a surface, most often: a ray too short to reach the voxel's
                    # nearest point cannot enter it.
                    nearest = _nearest_distance(start, i, j, k)
                    free = reach >= nearest and _enters(start, segments, lengths, p, i, j, k)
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
                            segments,
                            lengths,
                            tiles,
                            width,
                            (col0, col1, row0, row1),
                            nearest,
                            i,
                            j,
                            k,
                        )
                    )
                if free:
                    de, ds = apply_update(
                        log_odds, blocks, block_shape, flat, (i, j, k), update[0], update[4], update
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
def apply_hit(grid, flat, index, origin, update):  # noqa: ANN001, ANN202
    """Apply the occupied update to HIT voxel ``flat`` at ``index`` of ``grid`` (as
    :func:`envs.frame_insertion.insert_frame` takes it) and clear its mark. Not inlined:
    inlined, numba dropped its stores to one array of the unpacked tuple."""
    log_odds, marks, blocks, block_shape, _, grid_origin, resolution = grid
    marks[flat] = UNMARKED
    increment = hit_log_odds(index, origin, grid_origin, resolution, update)
    return apply_update(log_odds, blocks, block_shape, flat, index, increment, update[10], update)
