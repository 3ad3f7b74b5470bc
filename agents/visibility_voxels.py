"""Which voxels each ray's calibrated prediction comes from, and how much each contributes.

:func:`agents.visibility_gain.ray_gains` reduces each ray to one expected entropy loss (bits);
a planner over several acquisitions (:mod:`agents.calibrated_lookahead`) must not credit one
voxel to two views, so it needs the loss voxel by voxel. :func:`ray_visibility_voxels` walks the
same rays with the same kernel (the walk of :func:`ray_gains`, run twice: count, then fill) and
returns each visited voxel's share of its ray's loss, in compressed-row form; per ray the
shares sum to :func:`ray_gains`' loss.

With visibility, voxel j's share is ``(p_vis(j+1) − p_vis(end))·ΔH_free(j) +
h_j·p_vis(j)·ΔH_hit(j)`` (the terms of the module docstring of :mod:`agents.visibility_gain`
that belong to voxel j); without, it is [P] eq. 13 of the voxel up to the first voxel believed
occupied. Both are weighted by the footprint share when a pixel solid angle is given.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from agents.ray_voxels import RayVoxelGains
from agents.visibility_gain import kernel_arguments, ray_walks, walk_ray
from agents.voxel_loss import LossTables
from envs.occupancy import OccupancyMap


@njit(cache=True, parallel=True)
def _fill_entries(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    occluded_from: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    visibility: bool,
    unknown_hazard: float,
    footprint: float,
    occupied_threshold: float,
    tables: LossTables,
    returns: np.ndarray,
    visited: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Second walk of each ray, writing its voxels' entries (offsets, ids, shares) after the
    first (:func:`agents.visibility_gain.ray_walks`) gave the return probabilities and counts."""
    n = starts.shape[0]
    threshold32 = np.float32(occupied_threshold)
    offsets = np.zeros(n + 1, np.int64)
    offsets[1:] = np.cumsum(visited)
    ids = np.empty(offsets[-1], np.int64)
    shares = np.zeros(offsets[-1])
    free = np.zeros(offsets[-1])
    n_chunks = min(n, 32)
    args = (log_odds, blocks, block_shape, starts, ends, occluded_from, grid_origin, resolution)
    for chunk in prange(n_chunks):
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            walk_ray(
                r, *args, shape, visibility, unknown_hazard, footprint, threshold32, tables,
                ids, shares, free, offsets[r],
            )  # fmt: skip
            unseen = 1.0 - returns[r]  # p_vis at the end of the ray
            for e in range(offsets[r], offsets[r + 1]):
                shares[e] -= unseen * free[e]
    return offsets, ids, shares


def ray_visibility_voxels(
    grid: OccupancyMap,
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    occluded_from: NDArray[np.float64] | None = None,
    visibility: bool = True,
    unknown_hazard: float = 0.05,
    pixel_solid_angle: float | None = None,
) -> RayVoxelGains:
    """Per ray the visited voxels (flat map indices) and their shares of the ray's expected
    entropy loss (bits), for the arguments of :func:`agents.visibility_gain.ray_gains` (same
    meaning, same units); ``gains`` summed per ray equals its loss."""
    args = kernel_arguments(
        grid, starts, ends, occluded_from, visibility, unknown_hazard, pixel_solid_angle
    )
    _, returns, visited = ray_walks(*args)
    offsets, ids, shares = _fill_entries(*args, returns, visited)
    return RayVoxelGains(visited, offsets, ids, shares)
