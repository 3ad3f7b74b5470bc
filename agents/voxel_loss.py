"""Per-voxel expected entropy loss ([P] eqs. 10–13) and the tables that make it cheap.

:func:`expected_entropy_loss` is the direct formula; the planners' kernels use
:func:`known_voxel_loss` with the range-dependent terms tabulated every millimetre
(:func:`sensor_tables`) and H(L), σ(L) tabulated over the clamping range
(:func:`entropy_tables`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from envs.sensor_model import SensorModel, endpoint_hit_probability, log_odds_entropy_bits

__all__ = [
    "ENTROPY_TABLE_SIZE",
    "LossTables",
    "TABLE_RANGE",
    "TABLE_STEP",
    "entropy_tables",
    "exact_known_loss",
    "expected_entropy_loss",
    "known_voxel_loss",
    "loss_tables",
    "sensor_tables",
    "tabulated_entropy",
    "voxel_loss",
]


@njit(cache=True)
def expected_entropy_loss(
    log_odds: float,
    distance: float,
    resolution: float,
    axial_noise: float,
    gaussian: bool,
    fixed_hit: float,
    free_log_odds: float,
    clamp_min: float,
    clamp_max: float,
    clamp_max_probability: float,
) -> float:
    """[P] eq. 13 for one voxel at ``distance`` m with log-odds ``log_odds`` (bits).

    The expected posterior is clamped as the map clamps; a belief already beyond a clamping
    threshold (P = 0 or 1 exactly) is not pulled back by the clamp, so its loss is 0.
    """
    if not math.isfinite(log_odds):
        return 0.0
    p_hit = endpoint_hit_probability(
        distance, resolution, axial_noise, gaussian, fixed_hit, clamp_max_probability
    )
    hit_log_odds = math.log(p_hit / (1.0 - p_hit))
    return exact_known_loss(log_odds, hit_log_odds, free_log_odds, clamp_min, clamp_max)


@njit(cache=True)
def exact_known_loss(
    log_odds: float, hit_log_odds: float, free_log_odds: float, clamp_min: float, clamp_max: float
) -> float:
    """Eq. 13 in bits, without tables, for a finite belief ``log_odds`` whose endpoint hit would
    add ``hit_log_odds``. The expected posterior is clamped as the map clamps; a belief already
    beyond a threshold is not pulled back."""
    p = 1.0 / (1.0 + math.exp(-log_odds))
    expected = log_odds + p * hit_log_odds + (1.0 - p) * free_log_odds
    after = min(max(expected, min(clamp_min, log_odds)), max(clamp_max, log_odds))
    return log_odds_entropy_bits(log_odds) - log_odds_entropy_bits(after)


@njit(cache=True, inline="always")
def _interpolate(table: np.ndarray, first: float, inverse_step: float, x: float) -> float:
    """Linear interpolation in a table sampled every ``1 / inverse_step`` from ``first``."""
    u = (x - first) * inverse_step
    i = min(int(u), len(table) - 2)
    f = u - i
    return table[i] + f * (table[i + 1] - table[i])


class LossTables(NamedTuple):
    """What eq. 13 needs per voxel, as one argument of the compiled kernels.

    Attributes:
        free_log_odds, clamp_min, clamp_max: the sensor model's free update and clamping
            thresholds (log-odds).
        table_step: metres of range between entries of ``hit_log_odds`` and ``prior_loss``.
        hit_log_odds: endpoint hit log-odds by range (:func:`sensor_tables`).
        prior_loss: expected entropy loss of a voxel at the prior by range (bits).
        entropy, probability: H(L) (bits) and σ(L) over the clamping range
            (:func:`entropy_tables`).
    """

    free_log_odds: float
    clamp_min: float
    clamp_max: float
    table_step: float
    hit_log_odds: np.ndarray
    prior_loss: np.ndarray
    entropy: np.ndarray
    probability: np.ndarray


@njit(cache=True, inline="always")
def tabulated_entropy(log_odds: float, tables: LossTables) -> float:
    """H(L) in bits from the table, for L inside the clamping range."""
    inverse_step = (len(tables.entropy) - 1) / (tables.clamp_max - tables.clamp_min)
    return _interpolate(tables.entropy, tables.clamp_min, inverse_step, log_odds)


@njit(cache=True, inline="always")
def known_voxel_loss(log_odds: float, hit_log_odds: float, tables: LossTables) -> float:
    """[P] eq. 13 of a voxel with log-odds ``log_odds`` whose endpoint hit would add
    ``hit_log_odds``: ``H(L) − H(clamp(L + p·hit + (1 − p)·free))`` in bits.

    H and p = σ(L) come from :func:`entropy_tables` (interpolation error below 1e-8) for beliefs
    inside the clamping range, which is where a clamping map keeps every voxel; others are
    computed exactly (:func:`exact_known_loss`, not inlined, so the planners' loops compile as
    tight as without that case).
    """
    low, high = tables.clamp_min, tables.clamp_max
    if not low <= log_odds <= high:
        return exact_known_loss(log_odds, hit_log_odds, tables.free_log_odds, low, high)
    inverse_step = (len(tables.entropy) - 1) / (high - low)
    p = _interpolate(tables.probability, low, inverse_step, log_odds)
    before = _interpolate(tables.entropy, low, inverse_step, log_odds)
    after = min(max(log_odds + p * hit_log_odds + (1.0 - p) * tables.free_log_odds, low), high)
    return before - tabulated_entropy(after, tables)


@njit(cache=True, inline="always")
def voxel_loss(
    log_odds: np.float32,
    index: tuple[int, int, int],
    start: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    occluded_from: float,
    tables: LossTables,
) -> float:
    """Eq. 13 of voxel ``index`` (i, j, k) with log-odds ``log_odds`` seen from ``start`` (3,),
    at the range of its centre; 0 beyond ``occluded_from`` metres (the robot hides it)."""
    i, j, k = index
    dx = grid_origin[0] + (i + 0.5) * resolution - start[0]
    dy = grid_origin[1] + (j + 0.5) * resolution - start[1]
    dz = grid_origin[2] + (k + 0.5) * resolution - start[2]
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    if distance > occluded_from:
        return 0.0
    row = min(int(distance / tables.table_step), len(tables.hit_log_odds) - 1)
    if log_odds == 0.0:
        return tables.prior_loss[row]
    return known_voxel_loss(np.float64(log_odds), tables.hit_log_odds[row], tables)


TABLE_STEP = 0.001  # m of range between entries of the sensor tables
TABLE_RANGE = 12.0  # m covered by the sensor tables (beyond: the last entry)
ENTROPY_TABLE_SIZE = 16_385  # samples of H(L) and σ(L) over the clamping range
_TABLES: dict[SensorModel, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
_ENTROPY_TABLES: dict[SensorModel, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
_LOSS_TABLES: dict[SensorModel, LossTables] = {}


def entropy_tables(model: SensorModel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Entropy H(L) in bits and probability σ(L), sampled at ``ENTROPY_TABLE_SIZE`` points
    evenly over the clamping range ``[clamp_min, clamp_max]`` (log-odds).

    With a step of ~3e-4 in log-odds, linear interpolation is within 1e-8 of both functions,
    and keeps three transcendental calls per known voxel out of the planners' loops.
    """
    if model not in _ENTROPY_TABLES:
        grid = np.linspace(model.clamp_min_log_odds, model.clamp_max_log_odds, ENTROPY_TABLE_SIZE)
        _ENTROPY_TABLES[model] = (log_odds_entropy_bits(grid), 1.0 / (1.0 + np.exp(-grid)))
    return _ENTROPY_TABLES[model]


def sensor_tables(model: SensorModel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Endpoint hit log-odds and prior-voxel expected entropy loss every ``TABLE_STEP`` m.

    Tabulating the range-dependent parts keeps the error function and three logarithms out of
    the per-voxel loop; a table step of 1 mm is far below the voxel size.
    """
    if model not in _TABLES:
        distances = np.arange(0.0, TABLE_RANGE, TABLE_STEP) + 0.5 * TABLE_STEP
        args = (
            model.resolution,
            model.axial_noise_coefficient,
            model.gaussian,
            model.fixed_hit_probability,
        )
        hit = np.array([endpoint_hit_probability(d, *args, model.clamp_max) for d in distances])
        prior_loss = np.array(
            [
                expected_entropy_loss(
                    0.0,
                    d,
                    *args,
                    model.free_log_odds,
                    model.clamp_min_log_odds,
                    model.clamp_max_log_odds,
                    model.clamp_max,
                )
                for d in distances
            ]
        )
        _TABLES[model] = (np.log(hit / (1.0 - hit)), prior_loss)
    return _TABLES[model]


def loss_tables(model: SensorModel) -> LossTables:
    """The :class:`LossTables` of ``model`` (built once per sensor model)."""
    if model not in _LOSS_TABLES:
        _LOSS_TABLES[model] = LossTables(
            model.free_log_odds,
            model.clamp_min_log_odds,
            model.clamp_max_log_odds,
            TABLE_STEP,
            *sensor_tables(model),
            *entropy_tables(model),
        )
    return _LOSS_TABLES[model]
