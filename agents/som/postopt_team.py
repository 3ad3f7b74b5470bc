"""State of the post-optimisation: the team's paths and the coverage bookkeeping its moves need.

The team state is each robot's waypoint array (M_i, 2) in world coordinates; fixed waypoints
(the robot's start and end) never move. A region counts as observed when a waypoint lies in it
(``GeometryBackend.coverage``); a waypoint's *own* regions are those of positive reward that no
other waypoint of the team observes. ``Team.try_set`` is the one gate of every path change: it
keeps each path within its robot's length limit (budget x speed, less the planner's relative
1e-12 margin) and accepts only a lexicographic improvement of the team (``improves``).
"""

from __future__ import annotations

import numpy as np

from agents.som import kernels, region_kernels, tour_kernels
from agents.som.geometry import GeometryBackend
from agents.som.problem import Problem


def improves(new: tuple[float, float], old: tuple[float, float], tol: float) -> bool:
    """Whether team score ``new`` = (reward, -total length) beats ``old``: a higher reward, or
    the same reward and a path shorter by more than ``tol`` (world units)."""
    return new[0] > old[0] or (new[0] == old[0] and new[1] > old[1] + tol)


class Team:
    """Paths of the team and the coverage bookkeeping the moves need."""

    def __init__(
        self, problem: Problem, paths: list[np.ndarray], geo: GeometryBackend, eps: float
    ) -> None:
        self.geo = geo
        self.regions = geo.regions
        self.eps = eps
        self.tol = problem.observe_tol
        self.rewards = problem.rewards
        self.robots = problem.robots
        self.closed = [r.mode.closed for r in problem.robots]
        self.n_fixed = [r.mode.n_fixed for r in problem.robots]
        self.limits = [r.budget * r.speed * (1.0 - 1e-12) for r in problem.robots]
        self.paths = [np.array(p, dtype=float).reshape(-1, 2) for p in paths]
        self.refresh()

    # -- bookkeeping ---------------------------------------------------------------------------

    def refresh(self) -> None:
        """Recompute coverage after a change: ``cov[i]`` (M_i, N), ``counts`` (N,), ``seen``."""
        self.cov = [self.geo.coverage(p) for p in self.paths]
        self.counts = np.sum([c.sum(axis=0) for c in self.cov], axis=0)
        self.seen = self.counts > 0

    def length(self, i: int, path: np.ndarray | None = None) -> float:
        p = self.paths[i] if path is None else path
        return kernels.path_length(np.ascontiguousarray(p), self.closed[i])

    @property
    def reward(self) -> float:
        return float(self.rewards[self.seen].sum())

    def score(self) -> tuple[float, float]:
        return self.reward, -sum(self.length(i) for i in range(len(self.paths)))

    def is_free(self, i: int, j: int, m: int | None = None) -> bool:
        """Whether waypoint j of robot i may move (it is not the fixed start or end) in its path
        or in a path of ``m`` waypoints for robot i."""
        m = self.paths[i].shape[0] if m is None else m
        return not ((self.n_fixed[i] >= 1 and j == 0) or (self.n_fixed[i] == 2 and j == m - 1))

    def removable(self, i: int, j: int) -> bool:
        """Free, and the path keeps a waypoint (a free path never becomes empty)."""
        return self.is_free(i, j) and self.paths[i].shape[0] > 1

    def own(self, i: int, j: int) -> np.ndarray:
        """Region ids only waypoint j of robot i observes, with positive reward."""
        return np.flatnonzero(self.cov[i][j] & (self.counts == 1) & (self.rewards > 0))

    def ends_free(self, i: int) -> tuple[bool, bool]:
        if self.closed[i]:
            return False, False
        return self.n_fixed[i] == 0, self.n_fixed[i] < 2

    def insertions(
        self, i: int, candidates: np.ndarray, path: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cheapest insertion of each candidate region into robot i's path (or ``path``)."""
        r = self.regions
        p = np.ascontiguousarray(self.paths[i] if path is None else path)
        fs, fe = self.ends_free(i)
        return tour_kernels.best_insertions(
            p, self.closed[i], fs, fe, r.verts, r.offsets, r.orient, candidates, self.eps
        )

    def neighbours(
        self, i: int, j: int, path: np.ndarray | None = None
    ) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Waypoints before and after j on robot i's path (or ``path``); ``None`` past a free
        end of an open path."""
        p = self.paths[i] if path is None else path
        m = p.shape[0]
        if self.closed[i]:
            return (p[j - 1], p[(j + 1) % m]) if m > 1 else (None, None)
        return (p[j - 1] if j > 0 else None, p[j + 1] if j < m - 1 else None)

    def removal_saving(self, i: int, j: int) -> float:
        """Length saved by deleting waypoint j of robot i."""
        p = self.paths[i]
        return self.length(i) - self.length(i, np.delete(p, j, axis=0))

    def try_set(self, i: int, path: np.ndarray) -> bool:
        """Replace robot i's path if it is within the limit and the team improves."""
        if self.length(i, path) > self.limits[i]:
            return False
        old_path, old_score = self.paths[i], self.score()
        self.paths[i] = path
        self.refresh()
        if improves(self.score(), old_score, self.tol):
            return True
        self.paths[i] = old_path
        self.refresh()
        return False


def cheapest_point(
    ring: np.ndarray, a: np.ndarray | None, b: np.ndarray | None, eps: float
) -> np.ndarray:
    """Point of the region ``ring`` (V, 2) (a polygon or a single point) cheapest between the
    neighbours a and b (either may be missing at a free end), nudged eps inside."""
    a, b = (a, b) if a is not None else (b, a)
    assert a is not None
    v = np.ascontiguousarray(ring, dtype=float)
    n = v.shape[0]
    if b is None:
        x, y, _ = region_kernels.region_nearest(a[0], a[1], v, 0, n)
    else:
        x, y, _ = tour_kernels.best_point(a[0], a[1], b[0], b[1], v, 0, n)
    if n < 3:
        return np.array([x, y])
    x2, y2 = v[:, 0], v[:, 1]
    orient = 1.0 if np.sum(x2 * np.roll(y2, -1) - np.roll(x2, -1) * y2) >= 0 else -1.0
    return np.array(region_kernels.nudge_inside(x, y, v, 0, n, orient, eps))
