"""Ray fingerprints for the return model (numba).

:func:`ray_fingerprints` supports the return model (:mod:`agents.return_model`): the sum of
the log-odds of a ray's voxels beyond a near distance, and whether the ray meets a voxel
believed occupied within range. Comparing a ray's fingerprint before and after its camera's
frame was inserted says whether the frame changed the map along that ray, i.e. whether that
part of the image returned points.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from agents.visibility_gain import centre_distance, grid_arguments
from envs.occupancy import OccupancyMap
from envs.voxel_kernels import touched_value
from envs.voxel_walk import walk_advance, walk_setup


@njit(cache=True)
def _fingerprint_ray(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    near: float,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    threshold32: np.float32,
) -> tuple[float, bool]:
    """One ray of :func:`ray_fingerprints` (a function of its own: numba's parallel-loop
    analysis cannot see through the inlined walk state)."""
    count, _, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    total = 0.0
    for _ in range(count):
        value = touched_value(log_odds, blocks, block_shape, flat, index)
        if centre_distance(index, start, grid_origin, resolution) >= near:
            total += np.float64(value)
            if value >= threshold32:
                return total, True
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    return total, False


@njit(cache=True, parallel=True)
def _fingerprints(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    near: float,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    occupied_threshold: float,
) -> tuple[np.ndarray, np.ndarray]:
    n = starts.shape[0]
    sums = np.zeros(n)
    surface = np.zeros(n, np.bool_)
    threshold32 = np.float32(occupied_threshold)
    for r in prange(n):
        sums[r], surface[r] = _fingerprint_ray(
            log_odds,
            blocks,
            block_shape,
            starts[r],
            ends[r],
            near,
            grid_origin,
            resolution,
            shape,
            threshold32,
        )
    return sums, surface


def ray_fingerprints(
    grid: OccupancyMap, starts: NDArray[np.float64], ends: NDArray[np.float64], near: float
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Per ray (R,): the sum of the log-odds of its voxels whose centres lie at least ``near``
    metres from the start, up to and including the first voxel believed occupied, and whether
    there is such a voxel. Voxels nearer than ``near`` are skipped because every ray of a
    camera shares them, so their change says nothing about which pixels returned."""
    return _fingerprints(
        *grid_arguments(grid),
        np.ascontiguousarray(starts, dtype=np.float64),
        np.ascontiguousarray(ends, dtype=np.float64),
        float(near),
        grid.grid_origin,
        grid.resolution,
        np.asarray(grid.shape, dtype=np.int64),
        grid.sensor_model.occupied_threshold_log_odds,
    )
