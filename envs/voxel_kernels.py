"""Compiled voxel kernels of the dense occupancy grid: ray traversal and point-cloud insertion.

Grid convention: voxel ``(i, j, k)`` covers ``origin + res·[i, i+1) × [j, j+1) × [k, k+1)`` metres
in the world frame; arrays are C-ordered with shape ``(nx, ny, nz)`` and the kernels work on their
flat views, ``flat = (i·ny + j)·nz + k``. The grid origin is a whole number of voxels
(``origin = key·res``), and a point's voxel is ``floor(p / res) − key`` (OctoMap's keys), so it
does not depend on where the grid starts (:func:`grid_coordinate`).

Insertion is the two-pass scheme of SPEC §3. Pass one marks voxels in a byte grid in parallel over
rays: first every traversed voxel as free, then every endpoint voxel as hit, so a hit always wins
and each voxel collects at most one mark per cloud. Pass two walks the touched box once, applies
each marked voxel's log-odds update with clamping, clears its mark and sums the metric changes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from envs.sensor_model import endpoint_hit_probability, log_odds_entropy_bits

BLOCK_SHIFT = 2  # touched-block edge = 2**BLOCK_SHIFT voxels (see OccupancyMap.touched_blocks)
UNMARKED = np.uint8(0)
FREE = np.uint8(1)
HIT = np.uint8(2)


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


@njit(cache=True, inline="always")
def touched_value(log_odds, blocks, block_shape, flat, index):  # noqa: ANN001, ANN201
    """Log-odds of voxel ``flat`` at ``index`` (i, j, k), read only if its block is touched
    (``blocks``/``block_shape``: :attr:`envs.occupancy.OccupancyMap.touched_blocks`); the
    prior 0 otherwise. A block byte stays in cache where the float32 grid does not."""
    i, j, k = index
    block = ((i >> BLOCK_SHIFT) * block_shape[1] + (j >> BLOCK_SHIFT)) * block_shape[2] + (
        k >> BLOCK_SHIFT
    )
    return log_odds[flat] if blocks[block] else np.float32(0.0)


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


@njit(cache=True)
def finite_bounds(points: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """Rows of ``points`` (N, 3) with a NaN/inf coordinate, and the min/max (3,) of the others.

    One pass instead of NumPy's several, because it runs on every inserted cloud.
    """
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    n_bad = 0
    for r in range(points.shape[0]):
        x, y, z = points[r, 0], points[r, 1], points[r, 2]
        if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z)):
            n_bad += 1
            continue
        lo[0], hi[0] = min(lo[0], x), max(hi[0], x)
        lo[1], hi[1] = min(lo[1], y), max(hi[1], y)
        lo[2], hi[2] = min(lo[2], z), max(hi[2], z)
    return n_bad, lo, hi


@njit(cache=True, inline="always")
def _voxel_of(point: np.ndarray, grid_origin: np.ndarray, resolution: float, shape: np.ndarray):
    """Flat index of the voxel containing ``point`` or -1 when it lies outside the grid."""
    flat = 0
    for a in range(3):
        g = np.floor(grid_coordinate(point[a], origin_key(grid_origin[a], resolution), resolution))
        if g < 0 or g >= shape[a]:
            return -1
        flat = flat * shape[a] + int(g)
    return flat


@njit(cache=True, parallel=True)
def mark_cloud(
    marks: np.ndarray,
    origin: np.ndarray,
    points: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
) -> None:
    """Pass one: mark the free and hit voxels of one cloud in ``marks`` (flat uint8 grid).

    Every voxel a ray crosses before its endpoint voxel is marked FREE (the origin's voxel
    included, as OctoMap does); then every endpoint voxel inside the grid is marked HIT,
    overriding FREE. Points with NaN/inf coordinates must have been removed by the caller.
    """
    n = points.shape[0]
    max_len = int(shape[0] + shape[1] + shape[2]) + 3
    n_chunks = min(n, 64)
    for chunk in prange(n_chunks):
        buf = np.empty(max_len, np.int64)
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            count, end_inside = traverse_segment(
                origin, points[r], grid_origin, resolution, shape, buf
            )
            n_free = count - 1 if end_inside else count
            for v in range(n_free):
                flat = buf[v]
                # Reading first keeps cache lines shared between threads near the origin,
                # where almost every ray passes through the same voxels.
                if marks[flat] == UNMARKED:
                    marks[flat] = FREE
    for r in prange(n):
        flat = _voxel_of(points[r], grid_origin, resolution, shape)
        if flat >= 0:
            marks[flat] = HIT


@njit(cache=True)
def ordered_sum(values: np.ndarray) -> float:
    """Sum in index order: inside a parallel kernel ``np.sum`` becomes a reduction whose order
    depends on how the threads split it, which would break determinism."""
    total = 0.0
    for v in values:
        total += v
    return total


@njit(cache=True, inline="always")
def hit_log_odds(index, origin, grid_origin, resolution, update):  # noqa: ANN001, ANN201
    """Log-odds increment of an endpoint voxel at ``index`` (i, j, k): the inverse-sensor
    probability at its centre's range from ``origin`` (world, metres); ``update`` as in
    :func:`apply_update`."""
    if not update[5]:  # the fixed model's constant
        return update[9]
    cx = grid_origin[0] + (index[0] + 0.5) * resolution - origin[0]
    cy = grid_origin[1] + (index[1] + 0.5) * resolution - origin[1]
    cz = grid_origin[2] + (index[2] + 0.5) * resolution - origin[2]
    distance = math.sqrt(cx * cx + cy * cy + cz * cz)
    return probability_log_odds(
        endpoint_hit_probability(distance, resolution, update[6], True, update[7], update[8])
    )


@njit(cache=True, inline="always")
def probability_log_odds(p: float) -> float:
    """``ln(p / (1 − p))``."""
    return math.log(p / (1.0 - p))


@njit(cache=True)
def from_prior_entropy_change(increment: float, clamp_min: float, clamp_max: float) -> float:
    """Entropy change (bits) of adding ``increment`` (log-odds) to a voxel at the prior P = 0.5,
    computed as :func:`apply_update` computes it."""
    stored = np.float32(min(max(increment, clamp_min), clamp_max))
    return log_odds_entropy_bits(np.float64(stored)) - 1.0


@njit(cache=True, inline="always")
def apply_update(log_odds, blocks, block_shape, flat, index, increment, prior_change, update):  # noqa: ANN001, ANN201
    """Add ``increment`` to voxel ``flat`` at ``index`` (i, j, k) with clamping, flag its block,
    and return the ``(entropy change in bits, surface count change)``.

    ``update`` is the tuple ``(free_log_odds, clamp_min, clamp_max, occupied_threshold,
    free_from_prior_entropy_change, gaussian, axial_noise_coefficient, fixed_hit_probability,
    clamp_max_probability, fixed_hit_log_odds, fixed_hit_from_prior_entropy_change)``
    (log-odds for the first four and the tenth, bits for the fifth and last, NaN for the last
    two under the Gaussian model), built by
    :meth:`envs.occupancy.OccupancyMap._compute_update_parameters`. ``prior_change`` is this
    update's entropy change on a voxel at the prior if known (the commonest case, with no
    transcendental call then), else NaN.
    """
    old32 = log_odds[flat]
    stored = np.float32(min(max(np.float64(old32) + increment, update[1]), update[2]))
    log_odds[flat] = stored
    i, j, k = index
    block = ((i >> BLOCK_SHIFT) * block_shape[1] + (j >> BLOCK_SHIFT)) * block_shape[2] + (
        k >> BLOCK_SHIFT
    )
    # Reading first: threads updating neighbouring voxels would otherwise keep stealing the
    # cache line of a block byte that is already set.
    if blocks[block] == 0:
        blocks[block] = 1
    if old32 == 0.0 and not math.isnan(prior_change):
        d_entropy = prior_change
    else:
        old_entropy = 1.0 if old32 == 0.0 else log_odds_entropy_bits(np.float64(old32))
        d_entropy = log_odds_entropy_bits(np.float64(stored)) - old_entropy
    # Compared in float32, the precision the grid stores, so P = P_occ exactly counts.
    threshold32 = np.float32(update[3])
    return d_entropy, int(stored >= threshold32) - int(old32 >= threshold32)


@njit(cache=True, parallel=True)
def apply_marks(
    log_odds: np.ndarray,
    marks: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    box_min: np.ndarray,
    box_max: np.ndarray,
    shape: np.ndarray,
    origin: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    update: tuple,
) -> tuple[float, int, int, int]:
    """Pass two: apply each marked voxel's update once, clear its mark and flag its block.

    ``blocks`` is the flat uint8 grid of blocks of ``2**BLOCK_SHIFT`` voxels per axis, shape
    ``block_shape`` (3,); every block holding an updated voxel is set to 1.

    ``box_min``/``box_max`` (inclusive voxel indices) bound every marked voxel. A hit voxel's
    inverse-sensor probability is evaluated at its centre's range from ``origin``; ``update``
    as in :func:`apply_update`.

    Returns:
        ``(entropy_change_bits, surface_change, n_free_updates, n_hit_updates)``.
    """
    # One partial entropy sum per x-slab, added up in slab order afterwards (ordered_sum).
    slab_entropy = np.zeros(box_max[0] - box_min[0] + 1)
    d_surface = 0
    n_free = 0
    n_hit = 0
    stride_y = shape[2]
    stride_x = shape[1] * shape[2]
    for i in prange(box_min[0], box_max[0] + 1):
        d_entropy = 0.0
        for j in range(box_min[1], box_max[1] + 1):
            row = i * stride_x + j * stride_y
            for k in range(box_min[2], box_max[2] + 1):
                flat = row + k
                mark = marks[flat]
                if mark == UNMARKED:
                    continue
                marks[flat] = UNMARKED
                if mark == HIT:
                    increment = hit_log_odds((i, j, k), origin, grid_origin, resolution, update)
                    n_hit += 1
                else:
                    increment = update[0]
                    n_free += 1
                prior_change = update[4] if mark == FREE else update[10]
                de, ds = apply_update(
                    log_odds, blocks, block_shape, flat, (i, j, k), increment, prior_change, update
                )
                d_entropy += de
                d_surface += ds
        slab_entropy[i - box_min[0]] = d_entropy
    return ordered_sum(slab_entropy), d_surface, n_free, n_hit
