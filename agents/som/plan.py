"""A team plan and its evaluation from scratch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agents.som.geometry import GeometryBackend, NumbaGeometry, Regions
from agents.som.problem import Problem


def path_cost(path: np.ndarray, closed: bool, speed: float) -> float:
    """Travel time (s) of a path (M, 2) in world units at ``speed`` (units/s)."""
    if path.shape[0] < 2:
        return 0.0
    seg = np.diff(path, axis=0)
    length = float(np.sum(np.hypot(seg[:, 0], seg[:, 1])))
    if closed:
        length += float(np.hypot(*(path[0] - path[-1])))
    return length / speed


@dataclass(frozen=True)
class Plan:
    """Paths for the team with their evaluation.

    ``paths[i]`` is robot i's waypoint array (M_i, 2) in world coordinates (closed loops do not
    repeat the first waypoint); ``costs[i]`` its travel time (s); ``observed[i]`` the sorted node
    indices robot i observes (a node seen by several robots is listed for each); ``reward`` the sum
    of rewards of the nodes observed by at least one robot.
    """

    paths: tuple[np.ndarray, ...]
    costs: tuple[float, ...]
    observed: tuple[tuple[int, ...], ...]
    reward: float

    @classmethod
    def evaluate(
        cls, problem: Problem, paths: list[np.ndarray], backend: GeometryBackend | None = None
    ) -> Plan:
        """Evaluate paths from scratch (costs from geometry, observations from the regions)."""
        if len(paths) != problem.n_robots:
            raise ValueError(
                f"plan has {len(paths)} paths but the problem has {problem.n_robots} robots"
            )
        if backend is None:
            backend = NumbaGeometry(Regions.from_polygons(problem.polygons))
        clean = []
        for i, p in enumerate(paths):
            arr = np.array(p, dtype=float).reshape(-1, 2)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"path {i} has non-finite waypoints")
            arr.setflags(write=False)
            clean.append(arr)
        costs = tuple(
            path_cost(p, r.mode.closed, r.speed) for p, r in zip(clean, problem.robots, strict=True)
        )
        seen = np.zeros(problem.n_nodes, dtype=bool)
        observed = []
        for p in clean:
            hit = backend.coverage(p).any(axis=0) if p.shape[0] else seen & False
            observed.append(tuple(int(k) for k in np.flatnonzero(hit)))
            seen |= hit
        reward = float(np.sum(problem.rewards[seen]))
        return cls(tuple(clean), costs, tuple(observed), reward)

    def is_feasible(self, problem: Problem) -> bool:
        return all(c <= r.budget for c, r in zip(self.costs, problem.robots, strict=True))

    @property
    def n_observed(self) -> int:
        return len(set().union(*map(set, self.observed)))
