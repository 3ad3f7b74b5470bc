"""A team plan and its evaluation from scratch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agents.som.geometry import GeometryBackend, NumbaGeometry, Regions
from agents.som.problem import Credit, Problem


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
    indices robot i observes (a node seen by several robots is listed for each; by its waypoints,
    or anywhere on its path under ``Credit.PATH``); ``reward`` the sum of rewards of the nodes
    observed by at least one robot.
    """

    paths: tuple[np.ndarray, ...]
    costs: tuple[float, ...]
    observed: tuple[tuple[int, ...], ...]
    reward: float

    @classmethod
    def evaluate(
        cls, problem: Problem, paths: list[np.ndarray], backend: GeometryBackend | None = None
    ) -> Plan:
        """Evaluate paths from scratch (costs from geometry, observations from the regions with
        the problem's credit rule). ``backend`` must hold the problem's own regions."""
        if len(paths) != problem.n_robots:
            raise ValueError(
                f"plan has {len(paths)} paths but the problem has {problem.n_robots} robots"
            )
        if backend is None:
            backend = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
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
        path_credit = problem.credit is Credit.PATH
        for p, robot in zip(clean, problem.robots, strict=True):
            if path_credit:
                hit = backend.path_coverage(p, robot.mode.closed)
            else:
                hit = backend.coverage(p).any(axis=0) if p.shape[0] else seen & False
            observed.append(tuple(int(k) for k in np.flatnonzero(hit)))
            seen |= hit
        reward = float(np.sum(problem.rewards[seen]))
        return cls(tuple(clean), costs, tuple(observed), reward)

    def violations(self, problem: Problem) -> list[str]:
        """Why the plan is infeasible for ``problem`` (empty when feasible): a path over its
        robot's budget (s), or a path that does not begin at the robot's fixed start or, for
        ``fixed_start_end``, does not end at its fixed end (exact match: the planners copy the
        fixed waypoints into the paths)."""
        if len(self.paths) != problem.n_robots:
            return [f"plan has {len(self.paths)} paths, the problem {problem.n_robots} robots"]
        out = []
        for i, (path, cost, robot) in enumerate(
            zip(self.paths, self.costs, problem.robots, strict=True)
        ):
            if not cost <= robot.budget:
                out.append(f"robot {i}: cost {cost} s exceeds its budget {robot.budget} s")
            for name, at in (("start", 0), ("end", -1)):
                fixed = getattr(robot, name)
                if fixed is None:
                    continue
                if path.shape[0] == 0 or tuple(path[at]) != fixed:
                    got = tuple(path[at]) if path.shape[0] else "an empty path"
                    out.append(f"robot {i}: path {name} {got} is not its fixed {name} {fixed}")
            if robot.mode.n_fixed == 2 and path.shape[0] < 2:
                out.append(f"robot {i}: a fixed_start_end path needs >= 2 waypoints")
        return out

    def is_feasible(self, problem: Problem) -> bool:
        """True when every path is within budget and honours its robot's fixed waypoints."""
        return not self.violations(problem)

    @property
    def n_observed(self) -> int:
        return len(set().union(*map(set, self.observed)))
