"""Per-voxel expected entropy loss ([P] eqs. 10–13) and the tables that make it cheap.

:func:`expected_entropy_loss` is the direct formula; the planners' kernels use
:func:`known_voxel_loss` with the range-dependent terms tabulated every millimetre
(:func:`sensor_tables`) and H(L), σ(L) tabulated over the clamping range
(:func:`entropy_tables`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from envs.sensor_model import SensorModel, endpoint_hit_probability, log_odds_entropy_bits

__all__ = [
    "ENTROPY_TABLE_SIZE",
    "TABLE_RANGE",
    "TABLE_STEP",
    "entropy_tables",
    "expected_entropy_loss",
    "interpolate_table",
    "known_voxel_loss",
    "sensor_tables",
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
    p = 1.0 / (1.0 + math.exp(-log_odds))
    p_hit = endpoint_hit_probability(
        distance, resolution, axial_noise, gaussian, fixed_hit, clamp_max_probability
    )
    delta = p * math.log(p_hit / (1.0 - p_hit)) + (1.0 - p) * free_log_odds
    after = min(max(log_odds + delta, min(clamp_min, log_odds)), max(clamp_max, log_odds))
    return log_odds_entropy_bits(log_odds) - log_odds_entropy_bits(after)


@njit(cache=True, inline="always")
def interpolate_table(table: np.ndarray, first: float, inverse_step: float, x: float) -> float:
    """Linear interpolation in a table sampled every ``1 / inverse_step`` from ``first``."""
    u = (x - first) * inverse_step
    i = min(int(u), len(table) - 2)
    f = u - i
    return table[i] + f * (table[i + 1] - table[i])


@njit(cache=True, inline="always")
def known_voxel_loss(
    log_odds: float,
    hit_log_odds: float,
    free_log_odds: float,
    clamp_min: float,
    clamp_max: float,
    entropy_table: np.ndarray,
    probability_table: np.ndarray,
) -> float:
    """[P] eq. 13 of a voxel with log-odds ``log_odds`` whose endpoint hit would add
    ``hit_log_odds``: ``H(L) − H(clamp(L + p·hit + (1 − p)·free))`` in bits.

    H and p = σ(L) come from :func:`entropy_tables` (interpolation error below 1e-8) for beliefs
    inside the clamping range, which is where a clamping map keeps every voxel; others are
    computed exactly.
    """
    inverse_step = (len(entropy_table) - 1) / (clamp_max - clamp_min)
    if clamp_min <= log_odds <= clamp_max:
        p = interpolate_table(probability_table, clamp_min, inverse_step, log_odds)
        before = interpolate_table(entropy_table, clamp_min, inverse_step, log_odds)
    else:
        p = 1.0 / (1.0 + math.exp(-log_odds))
        before = log_odds_entropy_bits(log_odds)
    after = min(max(log_odds + p * hit_log_odds + (1.0 - p) * free_log_odds, clamp_min), clamp_max)
    return before - interpolate_table(entropy_table, clamp_min, inverse_step, after)


TABLE_STEP = 0.001  # m of range between entries of the sensor tables
TABLE_RANGE = 12.0  # m covered by the sensor tables (beyond: the last entry)
ENTROPY_TABLE_SIZE = 16_385  # samples of H(L) and σ(L) over the clamping range
_TABLES: dict[SensorModel, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
_ENTROPY_TABLES: dict[SensorModel, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}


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
