"""Compiled voxel kernels of the dense occupancy grid: point-cloud insertion and map reads.

Grid convention and the ray walk: :mod:`envs.voxel_walk`.

Insertion is the two-pass scheme of SPEC §3. Pass one marks voxels in a byte grid in parallel over
rays: first every traversed voxel as free, then every endpoint voxel as hit, so a hit always wins
and each voxel collects at most one mark per cloud. Pass two walks the touched box once, applies
each marked voxel's log-odds update with clamping, clears its mark and sums the metric changes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from envs.sensor_model import SensorModel, endpoint_hit_probability, log_odds_entropy_bits
from envs.voxel_walk import grid_coordinate, origin_key, traverse_segment

BLOCK_SHIFT = 2  # touched-block edge = 2**BLOCK_SHIFT voxels (see OccupancyMap.touched_blocks)
UNMARKED = np.uint8(0)
FREE = np.uint8(1)
HIT = np.uint8(2)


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


def update_parameters(model: SensorModel) -> tuple:
    """The (frozen) sensor model as :func:`apply_update` takes it, computed once per map:
    ``(free_log_odds, clamp_min, clamp_max, occupied_threshold,
    free_from_prior_entropy_change, gaussian, axial_noise_coefficient,
    fixed_hit_probability, clamp_max_probability, fixed_hit_log_odds,
    fixed_hit_from_prior_entropy_change)``, by the kernels' own functions so the constants equal
    what they would compute per voxel."""
    low, high = model.clamp_min_log_odds, model.clamp_max_log_odds
    if model.gaussian:
        fixed_hit_log_odds = fixed_hit_change = math.nan
    else:
        fixed_hit_log_odds = probability_log_odds(model.fixed_hit_probability)
        fixed_hit_change = from_prior_entropy_change(fixed_hit_log_odds, low, high)
    return (
        model.free_log_odds,
        low,
        high,
        model.occupied_threshold_log_odds,
        from_prior_entropy_change(model.free_log_odds, low, high),
        model.gaussian,
        model.axial_noise_coefficient,
        model.fixed_hit_probability,
        model.clamp_max,
        fixed_hit_log_odds,
        fixed_hit_change,
    )


@njit(cache=True, inline="always")
def apply_update(log_odds, blocks, block_shape, flat, index, increment, prior_change, update):  # noqa: ANN001, ANN201
    """Add ``increment`` to voxel ``flat`` at ``index`` (i, j, k) with clamping, flag its block,
    and return the ``(entropy change in bits, surface count change)``.

    ``update`` is the tuple ``(free_log_odds, clamp_min, clamp_max, occupied_threshold,
    free_from_prior_entropy_change, gaussian, axial_noise_coefficient, fixed_hit_probability,
    clamp_max_probability, fixed_hit_log_odds, fixed_hit_from_prior_entropy_change)``
    (log-odds for the first four and the tenth, bits for the fifth and last, NaN for the last
    two under the Gaussian model), built by
    :func:`update_parameters`. ``prior_change`` is this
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
