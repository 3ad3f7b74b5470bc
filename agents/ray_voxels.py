"""Which voxels each candidate ray would inform, and by how much (numba).

:func:`agents.info_gain.stopping_ray_information` reduces each ray to one sum; a planner that
reasons about several acquisitions in a row needs to know *which* voxels a view informs, so that two
views of the same voxels are not credited twice. :func:`ray_voxel_gains` walks the same rays
with the same stopping rule (first voxel believed occupied, included) and returns, per ray, the
flat indices of the voxels it visits and their expected entropy losses ([P] eq. 13, the kernel
:func:`agents.voxel_loss.expected_entropy_loss`; 0 where the robot hides the voxel), in
compressed-row form; a ray's entry count is the denominator of [P] eq. 9.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from agents.voxel_loss import LossTables, loss_tables, voxel_loss
from envs.occupancy import OccupancyMap
from envs.voxel_walk import traverse_segment


@njit(cache=True, parallel=True)
def _ray_voxel_gains(
    log_odds: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    occluded_from: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    occupied_threshold: float,
    tables: LossTables,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = starts.shape[0]
    visited = np.zeros(n, np.int64)
    threshold32 = np.float32(occupied_threshold)
    max_len = int(shape[0] + shape[1] + shape[2]) + 3
    ny, nz = shape[1], shape[2]
    n_chunks = min(n, 32)
    # Two passes over the same deterministic walks: count, then fill the exact-size output.
    for chunk in prange(n_chunks):
        buf = np.empty(max_len, np.int64)
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            count, _ = traverse_segment(starts[r], ends[r], grid_origin, resolution, shape, buf)
            for c in range(count):
                visited[r] += 1
                if log_odds[buf[c]] >= threshold32:
                    break
    offsets = np.zeros(n + 1, np.int64)
    offsets[1:] = np.cumsum(visited)
    ids = np.empty(offsets[-1], np.int64)
    gains = np.zeros(offsets[-1])
    for chunk in prange(n_chunks):
        buf = np.empty(max_len, np.int64)
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            traverse_segment(starts[r], ends[r], grid_origin, resolution, shape, buf)
            for c in range(visited[r]):
                flat = buf[c]
                ids[offsets[r] + c] = flat
                index = (flat // (ny * nz), (flat // nz) % ny, flat % nz)
                # [P] eq. 13 with the same tables as agents.info_gain
                gains[offsets[r] + c] = voxel_loss(
                    log_odds[flat],
                    index,
                    starts[r],
                    grid_origin,
                    resolution,
                    occluded_from[r],
                    tables,
                )
    return visited, offsets, ids, gains


@dataclass(frozen=True)
class RayVoxelGains:
    """Per-ray voxel information of R rays in compressed-row form.

    Attributes:
        visited: (R,) voxels each ray visits before stopping (eq. 9's per-ray denominator).
        offsets: (R + 1,) ray r's entries are ``ids[offsets[r]:offsets[r + 1]]``.
        ids: (N,) flat map indices of the visited voxels, in ray order.
        gains: (N,) expected entropy loss of each entry, bits (0 where the robot hides it).
    """

    visited: NDArray[np.int64]
    offsets: NDArray[np.int64]
    ids: NDArray[np.int64]
    gains: NDArray[np.float64]

    def ray_of_entry(self) -> NDArray[np.int64]:
        """(N,) index of the ray each entry belongs to."""
        return np.repeat(np.arange(len(self.visited)), self.visited)


def ray_voxel_gains(
    grid: OccupancyMap,
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    occluded_from: NDArray[np.float64] | None = None,
) -> RayVoxelGains:
    """Voxels and expected entropy losses of the world segments ``starts → ends`` (R, 3), m.

    ``occluded_from`` (R,) is the distance (m) along each ray beyond which the robot hides the
    voxels (inf or None: never). ``visited`` equals the counts of
    :func:`agents.info_gain.rays_information` with ``metric="expected_entropy_loss"``, and the
    per-ray sums of ``gains`` its sums (same tables, summed in another order).
    """
    model = grid.sensor_model
    n = len(starts)
    occluded = np.full(n, np.inf) if occluded_from is None else np.asarray(occluded_from, float)
    visited, offsets, ids, gains = _ray_voxel_gains(
        grid.log_odds.reshape(-1),
        np.ascontiguousarray(starts, dtype=np.float64),
        np.ascontiguousarray(ends, dtype=np.float64),
        occluded,
        grid.grid_origin,
        grid.resolution,
        np.asarray(grid.shape, dtype=np.int64),
        model.occupied_threshold_log_odds,
        loss_tables(model),
    )
    return RayVoxelGains(visited, offsets, ids, gains)
