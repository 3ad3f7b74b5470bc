"""Visibility-weighted expected entropy loss of candidate rays, and their return probes (numba).

A ray from a camera's optical centre towards the range limit stops at the first surface it
meets. Each voxel ``v_j`` along it has a stopping probability (hazard) ``h_j``:

- a voxel leaning occupied (log-odds L > 0): its occupancy ``σ(L)``;
- a voxel leaning free (L < 0): 0 — the map has seen rays pass through it;
- an unknown voxel (L = 0 exactly, never updated): ``unknown_hazard``, a per-voxel stopping
  probability standing for the unseen surfaces (Isler et al.'s metrics take σ(0) = 0.5);
- beyond the robot's body along the ray (self-occlusion): 1 at the body.

The visibility of voxel j is ``p_vis(j) = Π_{i<j} (1 − h_i)``, the probability that the ray
reaches it. The ray returns a point within range with probability ``1 − p_vis(end)``; if it
returns at voxel j, the voxels before j get the free update and voxel j the hit update of the
sensor model. The expected entropy loss of the ray (bits) is therefore

    Σ_j (p_vis(j+1) − p_vis(end))·ΔH_free(j) + Σ_j h_j·p_vis(j)·ΔH_hit(j)

with ``ΔH = H(L) − H(clamp(L + update))`` ([P] eq. 13's entropy difference, but of each
outcome instead of the expected log-odds). A ray through known-free space to the range limit
has ``p_vis(end) = 1``: it returns nothing and gains nothing.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from agents.voxel_loss import LossTables, loss_tables, tabulated_entropy, voxel_loss
from envs.occupancy import OccupancyMap
from envs.voxel_kernels import touched_value
from envs.voxel_walk import walk_advance, walk_setup

VISIBILITY_FLOOR = 1e-4  # a ray whose visibility fell below this adds nothing measurable


@njit(cache=True, inline="always")
def _update_loss(log_odds: float, increment: float, tables: LossTables) -> float:
    """H(L) − H(clamp(L + increment)) in bits, for L inside the clamping range."""
    after = min(max(log_odds + increment, tables.clamp_min), tables.clamp_max)
    return tabulated_entropy(log_odds, tables) - tabulated_entropy(after, tables)


@njit(cache=True, inline="always")
def centre_distance(
    index: tuple[int, int, int], start: np.ndarray, grid_origin: np.ndarray, resolution: float
) -> float:
    """Distance (m) from ``start`` (3,) to the centre of voxel ``index`` (i, j, k)."""
    i, j, k = index
    dx = grid_origin[0] + (i + 0.5) * resolution - start[0]
    dy = grid_origin[1] + (j + 0.5) * resolution - start[1]
    dz = grid_origin[2] + (k + 0.5) * resolution - start[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
def _walk_footprint(start: np.ndarray, end: np.ndarray, footprint: float) -> float:
    """``footprint`` (ω / δ², 1/m²) per voxel the walk visits: a walk visits ``L1 / δ`` voxels
    per metre along a unit direction of L1 norm ``L1`` where the ray's cone holds
    ``d²·ω / δ³`` voxels per metre, so each visited voxel stands for ``d²·ω / (δ²·L1)``."""
    dx, dy, dz = end[0] - start[0], end[1] - start[1], end[2] - start[2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    if footprint == math.inf or length == 0.0:
        return math.inf
    return footprint * length / (abs(dx) + abs(dy) + abs(dz))


@njit(cache=True, inline="always")
def _share(footprint: float, distance: float) -> float:
    """Share of a visited voxel at ``distance`` m that one ray stands for (1 without footprint)."""
    return 1.0 if footprint == math.inf else min(1.0, footprint * distance * distance)


@njit(cache=True)
def _visibility_ray(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    occluded_from: float,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    unknown_hazard: float,
    footprint: float,
    tables: LossTables,
    out_ids: np.ndarray,
    out_a: np.ndarray,
    out_b: np.ndarray,
    offset: int,
) -> tuple[float, float, int]:
    """(expected loss in bits, return probability, voxels visited) of one ray; see the module
    docstring. With non-empty ``out_*`` arrays, visited voxel i's flat index goes to
    ``out_ids[offset + i]`` and its share of the loss is ``out_a − (1 − return probability) ·
    out_b`` (:mod:`agents.visibility_voxels`)."""
    count, _, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    footprint = _walk_footprint(start, end, footprint)
    visible = 1.0  # p_vis of the current voxel
    reached = 0.0  # Σ_j p_vis(j+1)·ΔH_free(j)
    free_total = 0.0  # Σ_j ΔH_free(j)
    hit_total = 0.0  # Σ_j h_j·p_vis(j)·ΔH_hit(j)
    write = out_ids.shape[0] > 0
    visited = 0
    for _ in range(count):
        value = np.float64(touched_value(log_odds, blocks, block_shape, flat, index))
        distance = centre_distance(index, start, grid_origin, resolution)
        if distance > occluded_from:
            hazard = 1.0
        elif value == 0.0:
            hazard = unknown_hazard
        elif value > 0.0:
            hazard = 1.0 / (1.0 + math.exp(-value))
        else:
            hazard = 0.0
        row = min(int(distance / tables.table_step), len(tables.hit_log_odds) - 1)
        hit_term = 0.0
        if distance <= occluded_from:
            share = _share(footprint, distance)
            free_loss = share * _update_loss(value, tables.free_log_odds, tables)
            hit_loss = share * _update_loss(value, tables.hit_log_odds[row], tables)
            hit_term = hazard * visible * hit_loss
            hit_total += hit_term
        else:
            free_loss = 0.0  # the robot's own surface: not the scene's information
        visible *= 1.0 - hazard
        reached += visible * free_loss
        free_total += free_loss
        if write:
            out_ids[offset + visited] = flat
            out_a[offset + visited] = visible * free_loss + hit_term
            out_b[offset + visited] = free_loss
        visited += 1
        if visible < VISIBILITY_FLOOR:
            break
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    return reached - visible * free_total + hit_total, 1.0 - visible, visited


@njit(cache=True)
def _stopping_ray_sum(
    log_odds: np.ndarray,
    blocks: np.ndarray,
    block_shape: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    occluded_from: float,
    grid_origin: np.ndarray,
    resolution: float,
    shape: np.ndarray,
    threshold32: np.float32,
    footprint: float,
    tables: LossTables,
    out_ids: np.ndarray,
    out_loss: np.ndarray,
    offset: int,
) -> tuple[float, int]:
    """(sum, voxels visited): the sum (not [P] eq. 9's mean) of eq. 13 over the voxels up to
    the first one believed occupied, each times its footprint share: the expected loss without
    visibility weighting (the ablation). With non-empty ``out_*`` arrays, visited voxel i's
    flat index and loss go to ``out_ids[offset + i]`` and ``out_loss[offset + i]``."""
    count, _, flat, index, crossing, spacing, left, stride, direction = walk_setup(
        start, end, grid_origin, resolution, shape
    )
    footprint = _walk_footprint(start, end, footprint)
    total = 0.0
    write = out_ids.shape[0] > 0
    visited = 0
    for _ in range(count):
        value = touched_value(log_odds, blocks, block_shape, flat, index)
        loss = voxel_loss(value, index, start, grid_origin, resolution, occluded_from, tables)
        if footprint < math.inf:
            loss *= _share(footprint, centre_distance(index, start, grid_origin, resolution))
        total += loss
        if write:
            out_ids[offset + visited] = flat
            out_loss[offset + visited] = loss
        visited += 1
        if value >= threshold32:
            break
        axis, crossing, left, index = walk_advance(crossing, spacing, left, index, direction)
        flat += stride[axis]
    return total, visited


@njit(cache=True)
def walk_ray(
    r: int,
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
    threshold32: np.float32,
    tables: LossTables,
    out_ids: np.ndarray,
    out_a: np.ndarray,
    out_b: np.ndarray,
    offset: int,
) -> tuple[float, float, int]:
    """(expected loss in bits, return probability, voxels visited) of ray ``r``, with or
    without ``visibility`` (without: return probability 1); non-empty ``out_*`` arrays get the
    per-voxel entries of :func:`_visibility_ray` or :func:`_stopping_ray_sum` from ``offset``
    (``out_b`` stays 0 without visibility)."""
    if visibility:
        return _visibility_ray(
            log_odds,
            blocks,
            block_shape,
            starts[r],
            ends[r],
            occluded_from[r],
            grid_origin,
            resolution,
            shape,
            unknown_hazard,
            footprint,
            tables,
            out_ids,
            out_a,
            out_b,
            offset,
        )
    total, visited = _stopping_ray_sum(
        log_odds,
        blocks,
        block_shape,
        starts[r],
        ends[r],
        occluded_from[r],
        grid_origin,
        resolution,
        shape,
        threshold32,
        footprint,
        tables,
        out_ids,
        out_a,
        offset,
    )
    return total, 1.0, visited


@njit(cache=True, parallel=True)
def ray_walks(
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
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per ray (R,): :func:`walk_ray`'s expected loss (bits), return probability and voxels
    visited, for the arguments :func:`kernel_arguments` builds."""
    n = starts.shape[0]
    gains = np.zeros(n)
    returns = np.ones(n)
    visited = np.zeros(n, np.int64)
    threshold32 = np.float32(occupied_threshold)
    no_ids, no_values = np.empty(0, np.int64), np.empty(0)  # no per-voxel output
    n_chunks = min(n, 32)
    args = (log_odds, blocks, block_shape, starts, ends, occluded_from, grid_origin, resolution)
    for chunk in prange(n_chunks):
        for r in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            gains[r], returns[r], visited[r] = walk_ray(
                r, *args, shape, visibility, unknown_hazard, footprint, threshold32, tables,
                no_ids, no_values, no_values, 0,
            )  # fmt: skip
    return gains, returns, visited


def grid_arguments(grid: OccupancyMap) -> tuple:
    """The map's flat log-odds, flat touched-block flags and the block grid's shape (3,)."""
    blocks = grid.touched_blocks
    return (
        grid.log_odds.reshape(-1),
        blocks.reshape(-1),
        np.asarray(blocks.shape, dtype=np.int64),
    )


def kernel_arguments(
    grid: OccupancyMap,
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    occluded_from: NDArray[np.float64] | None,
    visibility: bool,
    unknown_hazard: float,
    pixel_solid_angle: float | None,
) -> tuple:
    """The positional arguments of the ray kernels (:func:`ray_walks` and
    :func:`agents.visibility_voxels.ray_visibility_voxels`'s) for :func:`ray_gains`' inputs."""
    occluded = (
        np.full(len(starts), np.inf) if occluded_from is None else np.asarray(occluded_from, float)
    )
    return (
        *grid_arguments(grid),
        np.ascontiguousarray(starts, dtype=np.float64),
        np.ascontiguousarray(ends, dtype=np.float64),
        occluded,
        grid.grid_origin,
        grid.resolution,
        np.asarray(grid.shape, dtype=np.int64),
        visibility,
        float(unknown_hazard),
        math.inf if pixel_solid_angle is None else pixel_solid_angle / grid.resolution**2,
        grid.sensor_model.occupied_threshold_log_odds,
        loss_tables(grid.sensor_model),
    )


def ray_gains(
    grid: OccupancyMap,
    starts: NDArray[np.float64],
    ends: NDArray[np.float64],
    occluded_from: NDArray[np.float64] | None = None,
    visibility: bool = True,
    unknown_hazard: float = 0.05,
    pixel_solid_angle: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per ray (R,): expected entropy loss (bits) and the map's return probability.

    ``pixel_solid_angle`` (sr): with it, each voxel's loss is weighted by the share of it that
    one pixel's ray stands for, ``min(1, d²·ω / δ²)`` at distance d: a frame updates a voxel
    once however many of its rays cross it, so a ray's loss times the pixel count then
    estimates the frame's loss (divided by the L1 norm of the ray's direction, since the walk
    visits more voxels per metre along oblique rays). None: every voxel counts fully.

    ``starts``/``ends`` (R, 3) are world segments (m) from the optical centre to the range
    limit; ``occluded_from`` (R,) the distance (m) at which the robot's body blocks each ray
    (inf or None: never). With ``visibility`` the loss is the module docstring's; without, it
    is the sum of [P] eq. 13 up to the first voxel believed occupied (return probability 1).
    """
    gains, returns, _ = ray_walks(
        *kernel_arguments(
            grid, starts, ends, occluded_from, visibility, unknown_hazard, pixel_solid_angle
        )
    )
    return gains, returns
