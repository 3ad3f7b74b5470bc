"""Probabilistic occupancy sensor model shared by the map and the model-based schedulers.

All probabilities are occupancy probabilities in [0, 1]; log-odds are natural logarithms
``L(p) = ln(p / (1 - p))``; entropies are in bits. The functions are compiled with numba so the
map's insertion kernel and the planners' expected-entropy kernels evaluate exactly the same model,
and they also accept NumPy arrays when called from Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, vectorize

ENDPOINT_MODELS = ("gaussian", "fixed")


@njit(cache=True, inline="always")
def logit(p: float) -> float:
    """Log-odds ``ln(p / (1 - p))`` of a probability ``p`` in (0, 1)."""
    return math.log(p / (1.0 - p))


@njit(cache=True, inline="always")
def inverse_logit(log_odds: float) -> float:
    """Probability for a log-odds value."""
    return 1.0 / (1.0 + math.exp(-log_odds))


@vectorize(["float64(float64)", "float32(float32)"], cache=True)
def binary_entropy_bits(p):  # noqa: ANN001, ANN201 - numba ufunc signature
    """Shannon entropy ``-p log2 p - (1 - p) log2 (1 - p)`` in bits; 0 at p in {0, 1}."""
    if p <= 0.0 or p >= 1.0:
        return 0.0
    return -(p * math.log2(p) + (1.0 - p) * math.log2(1.0 - p))


@vectorize(["float64(float64)", "float32(float32)"], cache=True)
def log_odds_entropy_bits(log_odds):  # noqa: ANN001, ANN201 - numba ufunc signature
    """Entropy in bits of a voxel whose occupancy is given in log-odds.

    With ``a = |L|`` and ``e = exp(-a)``: ``H = ln(1 + e) + a·e / (1 + e)`` nats, which needs
    two transcendental calls instead of three and stays accurate for large ``|L|``.
    """
    a = abs(log_odds)
    e = math.exp(-a)
    return (math.log1p(e) + a * e / (1.0 + e)) / math.log(2.0)


@njit(cache=True, inline="always")
def gaussian_inside_probability(
    distance: float, resolution: float, axial_noise_coefficient: float
) -> float:
    """[P] eq. 6–7: probability that the surface lies inside the endpoint voxel.

    ``P_in = F(z + δ/2) − F(z − δ/2)`` for a normal error with ``σ = λ_a·z²``, i.e.
    ``erf(δ / (2√2 σ))``. ``distance`` (metres) is the range from the optical centre to the
    endpoint voxel; ``resolution`` δ in metres.
    """
    sigma = axial_noise_coefficient * distance * distance
    if sigma <= 0.0:
        return 1.0
    return math.erf(resolution / (2.0 * math.sqrt(2.0) * sigma))


@njit(cache=True)
def endpoint_hit_probability(
    distance: float,
    resolution: float,
    axial_noise_coefficient: float,
    gaussian: bool,
    fixed_hit_probability: float,
    clamp_max: float,
) -> float:
    """Inverse-sensor probability of the endpoint voxel (SPEC §3).

    Gaussian model: ``p_hit = 0.5 + 0.5·P_in``, always an occupied update, weaker with range,
    capped at the clamping maximum. Fixed model: OctoMap's constant ``p_hit``.
    """
    if not gaussian:
        return fixed_hit_probability
    p = 0.5 + 0.5 * gaussian_inside_probability(distance, resolution, axial_noise_coefficient)
    return min(p, clamp_max)


NUMERIC_FIELDS = (
    "resolution",
    "axial_noise_coefficient",
    "free_probability",
    "fixed_hit_probability",
    "clamp_min",
    "clamp_max",
    "occupied_threshold",
)


@dataclass(frozen=True)
class SensorModel:
    """Inverse sensor model of one depth camera inserted into an occupancy map.

    Attributes:
        resolution: voxel edge δ in metres.
        endpoint_model: ``"gaussian"`` ([P] eq. 6–7 as fixed by SPEC §3) or ``"fixed"``
            (OctoMap's constant hit probability, for cross-checks).
        axial_noise_coefficient: λ_a in 1/m; the axial noise std is ``λ_a·z²`` metres.
        free_probability: P_free of voxels traversed before the endpoint.
        fixed_hit_probability: p_hit of the ``"fixed"`` model.
        clamp_min, clamp_max: clamping thresholds in probability (OctoMap defaults).
        occupied_threshold: P_occ in [0.5, clamp_max]; a voxel with P ≥ P_occ counts as observed
            surface (at 0.5: P > 0.5, see :attr:`occupied_threshold_log_odds`).
    """

    resolution: float = 0.05
    endpoint_model: str = "gaussian"
    axial_noise_coefficient: float = 0.005
    free_probability: float = 0.4
    fixed_hit_probability: float = 0.7
    clamp_min: float = 0.1192
    clamp_max: float = 0.971
    occupied_threshold: float = 0.7

    def __post_init__(self) -> None:
        for name in NUMERIC_FIELDS:
            value = getattr(self, name)
            if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
                raise ValueError(f"{name} must be a number, got {value!r}")
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(
                f"resolution must be a positive number of metres, got {self.resolution}"
            )
        if self.endpoint_model not in ENDPOINT_MODELS:
            raise ValueError(
                f"endpoint_model must be one of {ENDPOINT_MODELS}, got {self.endpoint_model!r}"
            )
        if not 0 <= self.axial_noise_coefficient < math.inf:
            raise ValueError(
                "axial_noise_coefficient must be a finite number >= 0 (1/m), got "
                f"{self.axial_noise_coefficient}"
            )
        if not 0 < self.clamp_min < 0.5 < self.clamp_max < 1:
            raise ValueError(
                "clamping thresholds must satisfy 0 < clamp_min < 0.5 < clamp_max < 1, got "
                f"clamp_min={self.clamp_min}, clamp_max={self.clamp_max}"
            )
        if not 0 < self.free_probability < 0.5:
            raise ValueError(f"free_probability must be in (0, 0.5), got {self.free_probability}")
        if not 0.5 < self.fixed_hit_probability < 1:
            raise ValueError(
                f"fixed_hit_probability must be in (0.5, 1), got {self.fixed_hit_probability}"
            )
        if not 0.5 <= self.occupied_threshold <= self.clamp_max:
            # Above the clamp no voxel could ever count as surface.
            raise ValueError(
                f"occupied_threshold must be in [0.5, clamp_max = {self.clamp_max}], got "
                f"{self.occupied_threshold}"
            )

    @property
    def gaussian(self) -> bool:
        return self.endpoint_model == "gaussian"

    @property
    def free_log_odds(self) -> float:
        return logit(self.free_probability)

    @property
    def clamp_min_log_odds(self) -> float:
        return logit(self.clamp_min)

    @property
    def clamp_max_log_odds(self) -> float:
        return logit(self.clamp_max)

    @property
    def occupied_threshold_log_odds(self) -> float:
        """logit(P_occ); at OctoMap's default P_occ = 0.5 the smallest positive normal float32
        instead: a voxel still at the prior (L = 0) is unknown, not surface (OctoMap keeps no
        node for it), and every ``L ≥ threshold`` test of the grid (float32) then means L > 0.
        (OctoMap would count a node updated back to exactly L = 0; here it stays unknown.)"""
        return max(logit(self.occupied_threshold), float(np.finfo(np.float32).tiny))

    def hit_probability(self, distance: float | np.ndarray) -> float | np.ndarray:
        """Endpoint inverse-sensor probability at ``distance`` metres from the optical centre."""
        distances = np.asarray(distance, dtype=np.float64)
        out = np.array(
            [
                endpoint_hit_probability(
                    float(d),
                    self.resolution,
                    self.axial_noise_coefficient,
                    self.gaussian,
                    self.fixed_hit_probability,
                    self.clamp_max,
                )
                for d in distances.ravel()
            ]
        ).reshape(distances.shape)
        return float(out) if out.ndim == 0 else out
