"""Per-ray information of candidate views, computed in the current occupancy map (numba).

Rays run from a camera's optical centre through sampled pixels up to the range limit. Metrics:

- ``entropy`` (Kriegel et al. 2015): entropy H(v) of each traversed voxel, the ray stopping at the
  first voxel believed occupied (P ≥ P_occ, included);
- ``expected_entropy_loss`` ([P] eqs. 10–13, SPEC §6): ``H(p_v) − H(L⁻¹(L_v + E[ΔL_v]))`` with
  ``E[ΔL_v] = p_v·logit(p_hit(d_v)) + (1 − p_v)·logit(P_free)``, clamped as the map clamps, times
  the self-occlusion indicator (0 beyond the robot along the ray); same stopping rule;
- the volumetric metrics of Isler et al. 2016 / Delmerico et al. 2018, which run the whole ray and
  weight each voxel by its visibility ``p_vis(v) = Π_{u before v} (1 − P(u))``:
  ``occlusion_aware`` (p_vis·H), ``unobserved_voxel`` (p_vis for unknown voxels),
  ``rear_side_voxel`` (p_vis for unknown voxels behind a voxel believed occupied),
  ``rear_side_entropy`` (p_vis·H behind such a voxel) and ``proximity_count`` (p_vis for unknown
  voxels with a face neighbour believed occupied).

Each ray returns the sum of its voxel values and its voxel count; :func:`camera_scores` turns them
into one score per camera.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from agents.voxel_loss import LossTables, loss_tables, tabulated_entropy, voxel_loss
from envs.occupancy import OccupancyMap
from envs.sensor_model import log_odds_entropy_bits
from envs.voxel_kernels import touched_value
from envs.voxel_walk import traverse_segment, walk_advance, walk_setup

METRICS = (
    "entropy",
    "expected_entropy_loss",
    "occlusion_aware",
    "unobserved_voxel",
    "rear_side_voxel",
    "rear_side_entropy",
    "proximity_count",
)
STOPPING_METRICS = ("entropy", "expected_entropy_loss")


@njit(cache=True, inline="always")
def _has_occupied_neighbour(
    log_odds: np.ndarray, flat: int, shape: np.ndarray, threshold: np.float32
) -> bool:
    nz = shape[2]
    nyz = shape[1] * nz
    i = flat // nyz
    j = (flat // nz) % shape[1]
    k = flat % nz
    if i > 0 and log_odds[flat - nyz] >= threshold:
        return True
    if i < shape[0] - 1 and log_odds[flat + nyz] >= threshold:
        return True
    if j > 0 and log_odds[flat - nz] >= threshold:
        return True
    if j < shape[1] - 1 and log_odds[flat + nz] >= threshold:
        return True
    if k > 0 and log_odds[flat - 1] >= threshold:
        return True
    return k < nz - 1 and log_odds[flat + 1] >= threshold


@njit(cache=True)
def _stopping_ray(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    occluded_from: float,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    expected_loss: bool,
    threshold32: np.float32,
    tables: LossTables,
) -> tuple[float, int]:
    """One ray of :func:`stopping_ray_information`: (sum, voxels visited).

    A function of its own because numba's parallel-loop analysis cannot see through the
    inlined walk state; the walk is fused with the evaluation, so nothing past the stopping
    voxel is traversed.
    """
    count, _, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    total = 0.0
    visited = 0
    for _ in range(count):
        value = touched_value(log_odds, blocks, block_shape, flat, index)
        visited += 1
        if expected_loss:
            total += voxel_loss(value, index, start, grid_origin, resolution, occluded_from, tables)
        else:
            total += 1.0 if value == 0.0 else tabulated_entropy(np.float64(value), tables)
        if value >= threshold32:
            break
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    return total, visited


@njit(cache=True, parallel=True)
def stopping_ray_information(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    occluded_from: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    expected_loss: bool,
    occupied_threshold: float,
    tables: LossTables,
) -> tuple[np.ndarray, np.ndarray]:
    """Per ray (R,): sum over its voxels of ``expected_entropy_loss`` (``expected_loss``) or of
    ``entropy``, and the number of voxels visited, each walk stopping after the first voxel
    believed occupied.

    ``blocks`` (flat) and ``block_shape`` (3,) are the map's touched blocks
    (:attr:`envs.occupancy.OccupancyMap.touched_blocks`): voxels of untouched blocks are known
    to be at the prior without reading the grid. ``occluded_from`` (R,) is the distance (m)
    along each ray beyond which the robot hides the voxels (inf if it does not); only the
    expected loss uses it. ``tables``: :func:`agents.voxel_loss.loss_tables`.
    """
    n = starts.shape[0]
    sums = np.zeros(n)
    counts = np.zeros(n, np.int64)
    threshold32 = np.float32(occupied_threshold)
    n_chunks = min(n, 32)
    for chunk in prange(n_chunks):
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            sums[r], counts[r] = _stopping_ray(
                log_odds,
                blocks,
                block_shape,
                starts[r],
                ends[r],
                occluded_from[r],
                grid_origin,
                resolution,
                shape,
                expected_loss,
                threshold32,
                tables,
            )
    return sums, counts


@njit(cache=True, parallel=True)
def volumetric_ray_information(
    log_odds: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    metric: int,
    occupied_threshold: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Per ray (R,): sum of the visibility-weighted voxel values of ``METRICS[metric]``
    (``metric`` ≥ 2, the volumetric metrics) along the whole ray, and its voxel count."""
    n = starts.shape[0]
    sums = np.zeros(n)
    counts = np.zeros(n, np.int64)
    threshold32 = np.float32(occupied_threshold)
    max_len = int(shape[0] + shape[1] + shape[2]) + 3
    n_chunks = min(n, 32)
    for chunk in prange(n_chunks):
        buf = np.empty(max_len, np.int64)
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            count, _ = traverse_segment(starts[r], ends[r], grid_origin, resolution, shape, buf)
            total = 0.0
            visibility = 1.0
            behind_surface = False
            for c in range(count):
                flat = buf[c]
                value = log_odds[flat]
                unknown = value == 0.0
                h = 1.0 if unknown else log_odds_entropy_bits(np.float64(value))
                if metric == 2:
                    total += visibility * h
                elif metric == 3:
                    total += visibility if unknown else 0.0
                elif metric == 4:
                    total += visibility if (unknown and behind_surface) else 0.0
                elif metric == 5:
                    total += visibility * h if behind_surface else 0.0
                elif unknown and _has_occupied_neighbour(log_odds, flat, shape, threshold32):
                    total += visibility
                visibility *= 1.0 - 1.0 / (1.0 + math.exp(-np.float64(value)))
                behind_surface = behind_surface or value >= threshold32
            sums[r] = total
            counts[r] = count
    return sums, counts


def rays_information(
    grid: OccupancyMap,
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    metric: str,
    occluded_from: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Per-ray information of the world segments (R, 3) → (sums (R,), counts (R,)).

    ``occluded_from`` (R,) is used by ``expected_entropy_loss`` only (see
    :func:`stopping_ray_information`).
    """
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
    model = grid.sensor_model
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    ends = np.ascontiguousarray(ends, dtype=np.float64)
    shape = np.asarray(grid.shape, dtype=np.int64)
    if metric not in STOPPING_METRICS:
        return volumetric_ray_information(
            grid.log_odds.reshape(-1),
            starts,
            ends,
            grid.grid_origin,
            grid.resolution,
            shape,
            METRICS.index(metric),
            model.occupied_threshold_log_odds,
        )
    n = len(starts)
    occluded = np.full(n, np.inf) if occluded_from is None else np.asarray(occluded_from, float)
    blocks = grid.touched_blocks
    return stopping_ray_information(
        grid.log_odds.reshape(-1),
        blocks.reshape(-1),
        np.asarray(blocks.shape, dtype=np.int64),
        starts,
        ends,
        occluded,
        grid.grid_origin,
        grid.resolution,
        shape,
        metric == "expected_entropy_loss",
        model.occupied_threshold_log_odds,
        loss_tables(model),
    )


def camera_scores(
    sums: NDArray[np.float64], counts: NDArray[np.int64], rays_per_camera: int, metric: str
) -> NDArray[np.float64]:
    """One score per camera from per-ray results laid out camera after camera.

    ``expected_entropy_loss``: mean over rays of the per-ray mean over voxels ([P] eq. 9);
    ``entropy``: mean entropy over all voxels the camera's rays traverse (Kriegel et al.);
    volumetric metrics: mean over rays of the per-ray sum.
    """
    s = sums.reshape(-1, rays_per_camera)
    c = counts.reshape(-1, rays_per_camera)
    if metric == "expected_entropy_loss":
        return np.where(c > 0, s / np.maximum(c, 1), 0.0).mean(axis=1)
    if metric == "entropy":
        total = c.sum(axis=1)
        return np.where(total > 0, s.sum(axis=1) / np.maximum(total, 1), 0.0)
    return s.mean(axis=1)
