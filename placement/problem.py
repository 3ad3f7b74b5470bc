"""Objective (2) of [P] as a pymoo problem over the reduced (parent) variables.

Variables per parent sensor: a use flag u' (encoded as a real in [0, 1], used when >= 0.5) and
each rotation angle whose bounds have non-zero width (roll is fixed at 0 by default). Layout:
``[u'_1 .. u'_K', angles of parent 1, angles of parent 2, ...]``. Objectives (both minimised):
f_n = sensors in the full, child-expanded design, and -f_sphere - alpha * f_task.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from pymoo.core.problem import Problem

from placement.coverage import CoverageModel, CoverageResult
from placement.symmetry import SymmetryMap

USE_THRESHOLD = 0.5


class PlacementProblem(Problem):
    """Bi-objective sensor placement ([P] eq. 2) with whole-population evaluation.

    Args:
        model: precomputed coverage of the K candidates over the optimisation tasks.
        symmetry: parent map (use :func:`placement.symmetry.identity_map` for none).
        alpha: penalty weight of task coverage.
    """

    def __init__(self, model: CoverageModel, symmetry: SymmetryMap, alpha: float) -> None:
        if len(symmetry.parent) != model.n_mounts:
            raise ValueError(
                f"symmetry covers {len(symmetry.parent)} candidates, model has {model.n_mounts}"
            )
        self.model = model
        self.symmetry = symmetry
        self.alpha = float(alpha)
        bounds = np.array(model.angle_bounds)
        self.free_angles = np.flatnonzero(bounds[:, 1] > bounds[:, 0])
        n_parents = symmetry.n_parents
        angle_low = np.tile(bounds[self.free_angles, 0], n_parents)
        angle_high = np.tile(bounds[self.free_angles, 1], n_parents)
        super().__init__(
            n_var=n_parents * (1 + len(self.free_angles)),
            n_obj=2,
            xl=np.concatenate([np.zeros(n_parents), angle_low]),
            xu=np.concatenate([np.ones(n_parents), angle_high]),
        )
        self._fixed = bounds[:, 0]  # the value of angles that are not variables

    def decode(self, x: NDArray[np.float64]) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """Full designs from variables (N, n_var): flags (N, K) and angles (N, K, 3) rad."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        n_parents = self.symmetry.n_parents
        use = x[:, :n_parents] >= USE_THRESHOLD
        theta = np.broadcast_to(self._fixed, (len(x), n_parents, 3)).copy()
        theta[:, :, self.free_angles] = x[:, n_parents:].reshape(len(x), n_parents, -1)
        return self.symmetry.expand(use, theta)

    def coverage(self, x: NDArray[np.float64]) -> tuple[NDArray[np.int64], CoverageResult]:
        """Sensor counts (N,) and coverage of variables (N, n_var)."""
        active, theta = self.decode(x)
        return active.sum(axis=1), self.model.evaluate(active, theta)

    def objectives(self, count: NDArray, result: CoverageResult) -> NDArray[np.float64]:
        """(N, 2) objective values; a task set without points contributes no penalty."""
        task = np.nan_to_num(result.task, nan=0.0)
        return np.column_stack([count, -result.sphere - self.alpha * task])

    def _evaluate(self, x: NDArray[np.float64], out: dict[str, Any], *args, **kwargs) -> None:
        count, result = self.coverage(x)
        out["F"] = self.objectives(count, result)
