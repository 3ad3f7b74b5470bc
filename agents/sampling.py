"""Sampling for the scheduler: weighted cameras without replacement and orientation priors.

- :func:`a_expj_sample`: Efraimidis & Spirakis (2006) weighted random sampling without
  replacement by reservoir with exponential jumps (A-ExpJ): each item i gets the key
  ``u_i^(1 / w_i)`` (compared as ``ln(u_i) / w_i``) and the M largest keys win, which draws
  items one after another with probability proportional to weight among those not yet drawn.
- :class:`OrientationPrior`: a Gaussian mixture over viewing directions in the base frame
  ([P] eqs. 15–17). N_d unit directions are drawn from it; camera i's weight is
  ``Σ_k max(0, d_k · c_i)`` (its optical axis c_i in the base frame) plus a small floor.
- :func:`sample_camera_rays`: a uniform draw of each sampled camera's pixels, as world rays.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from envs.scheduling.model import SchedulingModel

PRIOR_NAMES = ("uniform", "ground", "bottom_front")
WEIGHT_FLOOR = 1e-3  # share of the mean weight every camera keeps, so none is never sampled


def a_expj_sample(weights: ArrayLike, m: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Indices of ``m`` items drawn without replacement with probability ∝ ``weights``.

    A-ExpJ: one pass over the items, drawing a random number only when the reservoir changes.
    Returns the chosen indices in decreasing key order (the order of a sequential draw).
    """
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 1 or np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("weights must be a 1-D array of positive finite numbers")
    if not 0 < m <= len(w):
        raise ValueError(f"m must be in [1, {len(w)}], got {m}")
    # (log key, index) min-heap of the current reservoir. Keys are compared as logarithms,
    # log(u) / w: u^(1/w) itself underflows to 0 or rounds to 1 for weights far from 1.
    w = w.tolist()  # Python floats: an overflowing product is -inf without a warning
    reservoir = [(_log(rng.random()) / w[i], i) for i in range(m)]
    heapq.heapify(reservoir)
    threshold = reservoir[0][0]
    jump = _log(rng.random()) / threshold
    for i in range(m, len(w)):
        jump -= w[i]
        if jump <= 0:
            low = math.exp(threshold * w[i])
            heapq.heapreplace(reservoir, (_log(rng.uniform(low, 1.0)) / w[i], i))
            threshold = reservoir[0][0]
            jump = _log(rng.random()) / threshold
    return np.array([i for _, i in sorted(reservoir, reverse=True)], dtype=np.int64)


def _log(u: float) -> float:
    """ln u for a uniform draw u in [0, 1); -inf for the (2^-53 likely) draw u = 0."""
    return math.log(u) if u > 0.0 else -math.inf


@dataclass(frozen=True)
class OrientationPrior:
    """Gaussian mixture over directions in the base frame (x forward, y left, z up).

    Attributes:
        means: (N_g, 3) component means.
        sigma: isotropic standard deviation of every component.
        weights: (N_g,) mixture weights (normalised on use).
        n_directions: N_d directions drawn per episode.
    """

    means: tuple[tuple[float, float, float], ...]
    sigma: float = 1.0
    weights: tuple[float, ...] | None = None
    n_directions: int = 200

    @classmethod
    def named(cls, name: str) -> OrientationPrior:
        """The priors of [P] Fig. 16: uniform, ground-biased, bottom-front-biased."""
        if name == "uniform":
            return cls(means=((0.0, 0.0, 0.0),))
        if name == "ground":
            return cls(means=((0.0, 0.0, -1.5),))
        if name == "bottom_front":
            return cls(means=((0.0, 0.0, -1.5), (1.5, 0.0, 0.0)))
        raise ValueError(f"prior must be one of {PRIOR_NAMES}, got {name!r}")

    def sample_directions(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """(N_d, 3) unit directions drawn from the mixture ([P] eq. 16)."""
        means = np.asarray(self.means, dtype=np.float64)
        mix = np.ones(len(means)) if self.weights is None else np.asarray(self.weights, float)
        component = rng.choice(len(means), size=self.n_directions, p=mix / mix.sum())
        v = means[component] + self.sigma * rng.standard_normal((self.n_directions, 3))
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    @staticmethod
    def camera_weights(directions: ArrayLike, axes: ArrayLike) -> NDArray[np.float64]:
        """(K,) sampling weights of cameras with optical axes (K, 3) in the base frame."""
        score = np.maximum(0.0, np.asarray(axes) @ np.asarray(directions).T).sum(axis=1)
        return score + WEIGHT_FLOOR * max(score.mean(), 1e-12)


@njit(cache=True)
def _floyd_subsets(n: int, draws: NDArray[np.int64]) -> NDArray[np.int64]:
    """Floyd's algorithm: row s of ``draws`` (S, k), entry q uniform in [0, n − k + q], gives a
    uniformly random k-subset of range(n) as row s of the result (S, k)."""
    n_sets, k = draws.shape
    out = np.empty((n_sets, k), np.int64)
    taken = np.zeros(n, np.bool_)
    for s in range(n_sets):
        for q in range(k):
            t = draws[s, q]
            if taken[t]:
                t = n - k + q
            taken[t] = True
            out[s, q] = t
        for q in range(k):
            taken[out[s, q]] = False
    return out


def sample_pixel_sets(
    n_pixels: int, fraction: float, n_sets: int, rng: np.random.Generator
) -> NDArray[np.int64]:
    """(n_sets, count) flat pixel indices: each row ``count = max(1, round(fraction · n_pixels))``
    distinct pixels drawn uniformly, independently of the other rows.

    Floyd's algorithm costs O(count) per row, where a permutation would cost O(n_pixels).
    """
    if not 0 < fraction <= 1:
        raise ValueError(f"pixel fraction F must be in (0, 1], got {fraction}")
    count = max(1, round(fraction * n_pixels))
    highs = np.arange(n_pixels - count, n_pixels) + 1  # exclusive bounds of Floyd's draws
    return _floyd_subsets(n_pixels, rng.integers(0, highs, size=(n_sets, count)))


@dataclass(frozen=True)
class CameraRays:
    """Sampled pixel rays of M cameras, laid out camera after camera (R = M · per_camera).

    Attributes:
        pixels: (M, per_camera) row-major flat pixel indices.
        origins, ends: (R, 3) world segments from each optical centre to the range limit (m).
        directions: (R, 3) unit world directions.
        lengths: (R,) segment lengths (m): the range limit in axial depth.
        occluded_from: (R,) distance (m) at which the robot's body blocks each ray (inf if it
            does not), or None when self-occlusion is off.
    """

    pixels: NDArray[np.int64]
    origins: NDArray[np.float64]
    ends: NDArray[np.float64]
    directions: NDArray[np.float64]
    lengths: NDArray[np.float64]
    occluded_from: NDArray[np.float64] | None

    @property
    def per_camera(self) -> int:
        return self.pixels.shape[1]


def sample_camera_rays(
    model: SchedulingModel,
    cameras: NDArray[np.int64],
    fraction: float,
    self_occlusion: bool,
    rng: np.random.Generator,
) -> CameraRays:
    """F·N_p uniformly drawn pixel rays of each of ``cameras`` at their current poses
    (:func:`sample_pixel_sets`), with the robot's self-occlusion distances if asked."""
    positions, rotations = model.camera_poses()
    pixel_directions = model.pixel_directions().reshape(-1, 3)
    pixels = sample_pixel_sets(len(pixel_directions), fraction, len(cameras), rng)
    local = pixel_directions[pixels]  # (M, n_rays, 3)
    directions = (local @ rotations[cameras].transpose(0, 2, 1)).reshape(-1, 3)
    lengths = (model.intrinsics.max_range / local[:, :, 2]).reshape(-1)
    origins = np.repeat(positions[cameras], pixels.shape[1], axis=0)
    ends = origins + directions * lengths[:, None]
    occluded_from = None
    if self_occlusion:
        occluded_from = model.robot_first_hit(origins, directions, lengths).distance
    return CameraRays(pixels, origins, ends, directions, lengths, occluded_from)
