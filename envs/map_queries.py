"""Read-only queries of an :class:`~envs.occupancy.OccupancyMap` used by observations and agents.

- :func:`ray_entropy_summary`: mean entropy and unknown fraction of the voxels each ray crosses
  until it reaches a voxel believed occupied (P ≥ P_occ, included) or its end point;
- :func:`block_mean_entropy`: mean entropy of blocks of voxels around a point (a coarse,
  down-sampled entropy grid); voxels outside the map count as unknown (1 bit).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from envs.geometry import as_finite_array
from envs.occupancy import OccupancyMap
from envs.sensor_model import log_odds_entropy_bits
from envs.voxel_kernels import touched_value
from envs.voxel_walk import walk_advance, walk_setup


@njit(cache=True)
def _ray_summary(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    threshold32: np.float32,
) -> tuple[float, float, int]:
    """One ray of :func:`_ray_summaries`: (mean entropy, unknown fraction, voxels visited).

    The walk is fused with the summary and stops after the first voxel believed occupied;
    voxels of untouched blocks are at the prior without a read of the grid.
    """
    count, _, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    total = 0.0
    unknown = 0
    visited = 0
    for _ in range(count):
        value = touched_value(log_odds, blocks, block_shape, flat, index)
        visited += 1
        if value == 0.0:
            total += 1.0
            unknown += 1
        else:
            total += log_odds_entropy_bits(np.float64(value))
        if value >= threshold32:
            break
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    if visited == 0:
        return 0.0, 0.0, 0
    return total / visited, unknown / visited, visited


@njit(cache=True)
def _ray_summaries(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    occupied_threshold: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = starts.shape[0]
    mean_entropy = np.zeros(n)
    unknown_fraction = np.zeros(n)
    n_voxels = np.zeros(n, np.int64)
    threshold32 = np.float32(occupied_threshold)
    # One thread: an observation's few hundred rays take ~0.2 ms, about what waking the
    # thread pool for a parallel loop costs.
    for r in range(n):
        mean_entropy[r], unknown_fraction[r], n_voxels[r] = _ray_summary(
            log_odds,
            blocks,
            block_shape,
            starts[r],
            ends[r],
            grid_origin,
            resolution,
            shape,
            threshold32,
        )
    return mean_entropy, unknown_fraction, n_voxels


def ray_entropy_summary(
    grid: OccupancyMap, starts: ArrayLike, ends: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Per ray: mean entropy (bits), fraction of unknown voxels, and voxels crossed.

    Args:
        grid: the map.
        starts, ends: (R, 3) world segment end points, metres. Each ray stops at the first
            voxel with P ≥ P_occ (counted). Rays that miss the grid report zeros.
    """
    s = np.ascontiguousarray(as_finite_array(starts, (None, 3), "starts"))
    e = np.ascontiguousarray(as_finite_array(ends, (None, 3), "ends"))
    if s.shape != e.shape:
        raise ValueError(f"starts {s.shape} and ends {e.shape} must have the same shape")
    blocks = grid.touched_blocks
    return _ray_summaries(
        grid.log_odds.reshape(-1),
        blocks.reshape(-1),
        np.asarray(blocks.shape, dtype=np.int64),
        s,
        e,
        grid.grid_origin,
        grid.resolution,
        np.asarray(grid.shape, dtype=np.int64),
        grid.sensor_model.occupied_threshold_log_odds,
    )


@njit(cache=True)
def _block_entropy(
    log_odds: np.ndarray,
    shape: np.ndarray,
    first: np.ndarray,
    block: np.ndarray,
    cells: np.ndarray,
    stride: int,
) -> np.ndarray:
    out = np.empty((cells[0], cells[1], cells[2]))
    ny, nz = shape[1], shape[2]
    n_block = (
        ((block[0] + stride - 1) // stride)
        * ((block[1] + stride - 1) // stride)
        * ((block[2] + stride - 1) // stride)
    )
    for ci in range(cells[0]):
        for cj in range(cells[1]):
            for ck in range(cells[2]):
                total = 0.0
                for di in range(0, block[0], stride):
                    i = first[0] + ci * block[0] + di
                    for dj in range(0, block[1], stride):
                        j = first[1] + cj * block[1] + dj
                        for dk in range(0, block[2], stride):
                            k = first[2] + ck * block[2] + dk
                            if 0 <= i < shape[0] and 0 <= j < ny and 0 <= k < nz:
                                value = log_odds[(i * ny + j) * nz + k]
                                total += (
                                    1.0
                                    if value == 0.0
                                    else log_odds_entropy_bits(np.float64(value))
                                )
                            else:
                                total += 1.0
                out[ci, cj, ck] = total / n_block
    return out


def block_mean_entropy(
    grid: OccupancyMap,
    center: ArrayLike,
    cells: tuple[int, int, int],
    extent: ArrayLike,
    stride: int = 1,
) -> NDArray[np.float64]:
    """(cx, cy, cz) mean voxel entropy (bits) of a world-axis box of ``extent`` metres.

    The box is centred on ``center`` (3,) and split into ``cells`` blocks of whole voxels; each
    block's mean is taken over every ``stride``-th voxel along each axis.
    """
    if not _is_integer(stride) or stride < 1:
        raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
    cells_in = np.asarray(cells)
    if cells_in.shape != (3,) or not all(_is_integer(c) and c >= 1 for c in cells_in.tolist()):
        raise ValueError(f"cells must be 3 positive integers, got {cells!r}")
    cells_arr = cells_in.astype(np.int64)
    extent_arr = as_finite_array(extent, (3,), "extent")
    if np.any(extent_arr <= 0):
        raise ValueError(f"extent must be 3 sizes > 0 (m), got {extent_arr.tolist()}")
    center_arr = as_finite_array(center, (3,), "center")
    block = np.maximum(np.round(extent_arr / cells_arr / grid.resolution).astype(np.int64), 1)
    low_corner = center_arr - 0.5 * cells_arr * block * grid.resolution
    first = grid.voxel_keys(low_corner)[0].astype(np.int64)
    return _block_entropy(
        grid.log_odds.reshape(-1),
        np.asarray(grid.shape, dtype=np.int64),
        first,
        block,
        cells_arr,
        stride,
    )


def _is_integer(value: object) -> bool:
    """An integer (Python or NumPy), not a bool or a float with an integral value."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)
