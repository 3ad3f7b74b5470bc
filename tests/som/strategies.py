"""Shared test helpers: random problems in all path modes and plan invariants checked with
shapely only."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import strategies as st

from agents.som.generator import EnvConfig, random_environment
from agents.som.plan import Plan
from agents.som.problem import Credit, PathMode, Problem, Robot


@st.composite
def problems(draw: st.DrawFn) -> Problem:
    """A random [S]-style environment (shrunk) with robots in random start/end modes."""
    seed = draw(st.integers(0, 10_000))
    cfg = EnvConfig(
        size=200.0,
        n_nodes=draw(st.integers(1, 12)),
        radius_min=5.0,
        radius_max=draw(st.floats(5.0, 40.0)),
        max_reward=draw(st.integers(1, 5)),
        n_robots=1,
    )
    base = random_environment(seed, cfg)
    rng = np.random.default_rng(seed)
    robots = []
    for _ in range(draw(st.integers(1, 3))):
        mode = draw(st.sampled_from(list(PathMode)))
        speed = draw(st.floats(0.5, 2.0))
        budget = draw(st.floats(10.0, 400.0))
        start = end = None
        if mode in (PathMode.FIXED_START, PathMode.FIXED_START_END):
            start = tuple(rng.uniform(0, 200, 2))
        if mode is PathMode.FIXED_START_END:
            # Keep the end reachable within the budget.
            direction = rng.normal(size=2)
            reach = rng.uniform(0, 0.9) * budget * speed
            end = tuple(
                np.clip(np.asarray(start) + reach * direction / np.linalg.norm(direction), 0, 200)
            )
        robots.append(Robot(speed, budget, mode, start, end))
    return base.with_robots(robots)


def shapely_region(node):
    return shapely.Point(node.polygon[0]) if node.is_point else shapely.Polygon(node.polygon)


def shapely_reward(problem: Problem, paths) -> float:
    """Reward recomputed from scratch with shapely only, by the problem's credit rule."""
    if problem.credit is Credit.PATH:
        geoms = []
        for robot, p in zip(problem.robots, paths, strict=True):
            ring = np.vstack([p, p[:1]]) if robot.mode.closed and len(p) >= 3 else p
            geoms.append(shapely.LineString(ring) if len(ring) >= 2 else shapely.Point(ring[0]))
        observer = shapely.GeometryCollection(geoms)
    else:
        observer = shapely.MultiPoint(np.concatenate([p for p in paths if len(p)]))
    tol = problem.observe_tol
    seen = [shapely_region(n).distance(observer) <= tol for n in problem.nodes]
    return float(sum(n.reward for n, s in zip(problem.nodes, seen, strict=True) if s))


def shapely_cost(path, robot: Robot) -> float:
    if len(path) < 2:
        return 0.0
    ring = np.vstack([path, path[:1]]) if robot.mode.closed else path
    return shapely.LineString(ring).length / robot.speed


def check_invariants(problem: Problem, plan: Plan) -> None:
    assert plan.reward == pytest.approx(shapely_reward(problem, plan.paths), abs=1e-9)
    for robot, path, cost in zip(problem.robots, plan.paths, plan.costs, strict=True):
        assert cost <= robot.budget
        assert shapely_cost(path, robot) <= robot.budget * (1 + 1e-12)
        if robot.start is not None:
            assert tuple(path[0]) == robot.start
        if robot.end is not None:
            assert tuple(path[-1]) == robot.end
            assert len(path) >= 2
