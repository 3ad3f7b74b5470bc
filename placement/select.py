"""Pareto fronts of (sensor count, coverage) and picking a design from a front by sensor count."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting


def pareto_indices(f: NDArray[np.float64]) -> NDArray[np.int64]:
    """Indices of the non-dominated rows of objectives ``f`` (N, 2), one per distinct row,
    sorted by the first objective."""
    front = NonDominatedSorting().do(np.asarray(f, dtype=np.float64), only_non_dominated_front=True)
    _, unique = np.unique(f[front], axis=0, return_index=True)
    front = front[unique]
    return front[np.argsort(f[front, 0], kind="stable")]


def pick_by_count(f: NDArray[np.float64], count: int, at_most: bool = False) -> int:
    """Index of the front member with exactly ``count`` sensors (``f[:, 0]``), or with
    ``at_most`` the one with the most sensors up to ``count`` (at least one sensor).

    ``ValueError`` lists the counts the front offers if none fits.
    """
    front = pareto_indices(f)
    counts = f[front, 0].astype(int)
    if at_most:
        fits = counts[(counts <= count) & (counts > 0)]
        count = int(fits.max()) if len(fits) else count
    matches = front[counts == count]
    if len(matches) == 0:
        raise ValueError(
            f"no design with {count} sensors on the front; available: {counts.tolist()}"
        )
    return int(matches[np.argmin(f[matches, 1])])
