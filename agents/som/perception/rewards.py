"""Part rewards from discriminability in descriptor space ([S] §6.1).

A part's discriminability is the exponential of the sum of its Mahalanobis distances to every
other part of the scene; rewards are discriminabilities normalised to sum to 10 per object (each
object equally important) and rounded to integers, at least 1.

Mahalanobis distances use one covariance of all the scene's descriptors. Descriptors have more
bins (320) than a scene has parts (60-90), so the sample covariance is singular; the
Ledoit-Wolf shrinkage estimate is used instead (:class:`MahalanobisMetric`).

Measured deviation from [S]'s literal formula: the summed distance over ~90 parts spreads by tens
of units between the parts of one object, so exp(sum) gives one part per object the whole reward
10 and every other part 0 (rounded up to 1). [S] reports rewards of 1-10 with 1 or 2 the most
common, which needs a milder spread; the sum is therefore divided by a temperature, by default
the number of other parts (the exponential of the *mean* distance). ``temperature=1`` gives the
literal formula.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.special import logsumexp
from sklearn.covariance import ledoit_wolf_shrinkage

__all__ = ["MahalanobisMetric", "part_rewards"]


class MahalanobisMetric:
    """Mahalanobis distance under the Ledoit-Wolf covariance of ``samples`` (n, D), n >= 2.

    The shrunk covariance is (1 - a) S + a mu I, with S the sample covariance, mu its mean
    eigenvalue and a the Ledoit-Wolf shrinkage (``sklearn.covariance.ledoit_wolf_shrinkage``).
    Its inverse is applied in closed form from the SVD of the n centred samples, so no D x D
    matrix is formed: along S's eigenvectors v_i the variance is (1 - a) l_i + a mu, everywhere
    else a mu.
    """

    def __init__(self, samples: NDArray[np.float64]) -> None:
        x = np.asarray(samples, dtype=np.float64)
        if x.ndim != 2 or len(x) < 2:
            raise ValueError(f"the metric needs (n >= 2, D) samples, got shape {x.shape}")
        centred = x - x.mean(axis=0)
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        eig = sv**2 / len(x)
        mu = float(np.sum(centred**2) / len(x) / x.shape[1])
        shrink = float(ledoit_wolf_shrinkage(x))
        self._floor = max(shrink * mu, 1e-12 * max(mu, 1e-300))
        self._axes = vt  # (r, D)
        self._excess = 1.0 / ((1.0 - shrink) * eig + self._floor) - 1.0 / self._floor

    def pairwise(self, a: NDArray[np.float64], b: NDArray[np.float64] | None = None) -> NDArray:
        """Distances (n, m) between descriptors ``a`` (n, D) and ``b`` (m, D) (``a`` itself
        when ``b`` is None)."""
        a = np.asarray(a, dtype=np.float64)
        b = a if b is None else np.asarray(b, dtype=np.float64)
        za, zb = a @ self._axes.T, b @ self._axes.T
        sq = np.sum(a**2, 1)[:, None] + np.sum(b**2, 1)[None] - 2.0 * a @ b.T
        w = self._excess
        proj = np.sum(za**2 * w, 1)[:, None] + np.sum(zb**2 * w, 1)[None] - 2.0 * (za * w) @ zb.T
        return np.sqrt(np.maximum(sq / self._floor + proj, 0.0))


def part_rewards(
    descriptors: NDArray[np.float64],
    part_object: NDArray[np.int64],
    per_object: float = 10.0,
    temperature: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Rewards of P parts from their descriptors (P, D) and objects (P,).

    Returns the unrounded rewards (P,) (each object's sum to ``per_object``) and the rewards
    rounded to the nearest integer, at least 1. ``temperature`` divides the summed distance in
    the exponential; ``None`` uses P - 1 (see the module docstring).
    """
    x = np.asarray(descriptors, dtype=np.float64)
    objects = np.asarray(part_object)
    if len(x) != len(objects):
        raise ValueError(f"{len(x)} descriptors but {len(objects)} part objects")
    if len(x) < 2:
        raw = np.full(len(x), per_object)
        return raw, np.rint(raw)
    summed = MahalanobisMetric(x).pairwise(x).sum(axis=1)
    score = summed / (len(x) - 1 if temperature is None else temperature)
    raw = np.empty(len(x))
    for obj in np.unique(objects):
        sel = objects == obj
        # exp(s) / sum exp(s) over the object, in logs: exp(sum) overflows for the literal sum.
        raw[sel] = per_object * np.exp(score[sel] - logsumexp(score[sel]))
    return raw, np.maximum(1.0, np.rint(raw))
