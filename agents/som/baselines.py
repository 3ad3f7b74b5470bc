"""Comparison planners of [S] §5.2 and a greedy planner.

* ``plan_sequential``: the SOM for one robot at a time, each ignoring nodes already observed by the
  robots planned before it ([S] §5.2.1).
* ``plan_uniform``: the SOM with every positive reward set to 1; the plan is scored with the true
  rewards ([S] §5.2.2).
* ``plan_centroid``: the SOM adapting towards one interior point per region instead of the polygon;
  scored against the polygons ([S] §5.2.3).
* ``plan_greedy``: robots in turn move to the region with the best newly observed reward per unit
  of extra travel time that keeps them within budget (including the way back or to the end).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from agents.som import region_kernels
from agents.som.geometry import NumbaGeometry, Regions
from agents.som.plan import Plan
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.problem import Node, PathMode, Problem, Robot


def _idle_path(robot: Robot, problem: Problem) -> np.ndarray:
    """Path of a robot with nothing to do: its fixed waypoints, or one point at the world centre."""
    if robot.mode.n_fixed:
        return robot.fixed_points()
    xmin, ymin, xmax, ymax = problem.bounds
    return np.array([[(xmin + xmax) / 2, (ymin + ymax) / 2]])


def plan_sequential(problem: Problem, config: SOMConfig | None = None) -> Plan:
    config = config or SOMConfig()
    remaining = list(range(problem.n_nodes))
    paths = []
    for i, robot in enumerate(problem.robots):
        if not remaining:
            paths.append(_idle_path(robot, problem))
            continue
        sub = Problem(
            (robot,), tuple(problem.nodes[k] for k in remaining), problem.bounds, problem.credit
        )
        cfg = dataclasses.replace(config, seed=config.seed + i)
        plan = SOMPlanner(cfg).plan(sub).plan
        paths.append(plan.paths[0])
        taken = set(plan.observed[0])
        remaining = [k for j, k in enumerate(remaining) if j not in taken]
    return Plan.evaluate(problem, paths)


def plan_uniform(problem: Problem, config: SOMConfig | None = None) -> Plan:
    flat = problem.with_nodes([Node(n.polygon, float(n.reward > 0)) for n in problem.nodes])
    plan = SOMPlanner(config).plan(flat).plan
    return Plan.evaluate(problem, list(plan.paths))


def plan_centroid(problem: Problem, config: SOMConfig | None = None) -> Plan:
    points = Regions.from_polygons([n.interior_point()[None, :] for n in problem.nodes])
    return SOMPlanner(config).plan(problem, regions=points).plan


def _tail_cost(robot: Robot, path: list[np.ndarray], p: np.ndarray) -> float:
    """Length still owed after reaching p: back to the first waypoint or on to the fixed end."""
    if robot.mode is PathMode.CLOSED:
        return float(np.hypot(*(p - path[0])))
    if robot.mode is PathMode.FIXED_START_END:
        return float(np.hypot(*(p - np.asarray(robot.end))))
    return 0.0


def plan_greedy(problem: Problem, nudge: float | None = None) -> Plan:
    """Deterministic greedy baseline (myopic: one region at a time)."""
    regions = Regions.from_polygons(problem.polygons)
    geo = NumbaGeometry(regions, problem.observe_tol)
    eps = nudge if nudge is not None else 1e-4 * problem.extent
    rewards = problem.rewards
    seen = np.zeros(problem.n_nodes, dtype=bool)
    paths: list[list[np.ndarray]] = []
    lengths = np.zeros(problem.n_robots)
    for robot in problem.robots:
        if robot.start is not None:
            first = np.asarray(robot.start, dtype=float)
        else:
            # Free start: inside the most rewarding region nobody starts in yet.
            order = np.lexsort((np.arange(problem.n_nodes), -rewards))
            k = next((k for k in order if not seen[k]), int(order[0]))
            first = problem.nodes[k].interior_point()
        paths.append([first])
        seen |= geo.coverage(first[None, :])[0]
    active = np.ones(problem.n_robots, dtype=bool)
    limits = np.array([r.budget * r.speed for r in problem.robots]) * (1 - 1e-12)
    while active.any():
        # The robot with the least used budget fraction moves next, as in the SOM allocation.
        i = int(np.flatnonzero(active)[np.argmin((lengths / limits)[active])])
        robot, path = problem.robots[i], paths[i]
        cur = path[-1]
        pts, dist = region_kernels.nearest_in_regions(
            cur[0], cur[1], regions.verts, regions.offsets
        )
        best, best_score, best_point = -1, 0.0, None
        for k in np.flatnonzero(~seen):
            s, e = regions.offsets[k], regions.offsets[k + 1]
            z = np.array(
                region_kernels.nudge_inside(
                    pts[k, 0], pts[k, 1], regions.verts, s, e, regions.orient[k], eps
                )
            )
            step = float(np.hypot(*(z - cur)))
            extra = step + _tail_cost(robot, path, z) - _tail_cost(robot, path, cur)
            if lengths[i] + step + _tail_cost(robot, path, z) > limits[i]:
                continue
            gain = float(rewards[geo.coverage(z[None, :])[0] & ~seen].sum())
            score = gain / max(extra, 1e-9)
            if gain > 0 and score > best_score:
                best, best_score, best_point = k, score, z
        if best < 0:
            active[i] = False
            continue
        lengths[i] += float(np.hypot(*(best_point - cur)))
        path.append(best_point)
        seen |= geo.coverage(best_point[None, :])[0]
    out = []
    for robot, path in zip(problem.robots, paths, strict=True):
        arr = np.array(path)
        if robot.mode is PathMode.FIXED_START_END:
            arr = np.vstack([arr, robot.end])
        out.append(arr)
    return Plan.evaluate(problem, out, geo)
