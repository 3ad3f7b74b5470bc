"""Reference solvers for the SOM routing benchmark: generated orienteering instances, an exact
team-orienteering MILP (scipy / HiGHS) and PyVRP (prize-collecting VRP, optional import).

Instances are world coordinates in metres with budgets in seconds (speed 1 m/s), every robot
starting and ending at one depot (``fixed_start_end``), which is the setting PyVRP models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import optimize, sparse

from agents.som import region_kernels
from agents.som.plan import Plan
from agents.som.problem import Node, PathMode, Problem, Robot

#: Side (m) of the square the generated point instances live in.
POINT_WORLD = 100.0


def point_instance(
    seed: int, n_points: int, n_robots: int, layout: str, budget_fraction: float = 0.35
) -> Problem:
    """Team orienteering instance: ``n_points`` point regions, integer rewards 1-10, a depot at
    the centre. ``layout`` is ``uniform`` or ``clustered`` (Gaussian blobs around 4 random
    centres). Each robot's budget is ``budget_fraction`` of the expected TSP tour through all
    points (0.7124 sqrt(N A), Beardwood-Halton-Hammersley), split over the robots."""
    if layout not in ("uniform", "clustered"):
        raise ValueError(f"layout must be 'uniform' or 'clustered', got {layout!r}")
    rng = np.random.default_rng(seed)
    if layout == "uniform":
        pts = rng.uniform(0, POINT_WORLD, size=(n_points, 2))
    else:
        centres = rng.uniform(0.15 * POINT_WORLD, 0.85 * POINT_WORLD, size=(4, 2))
        spread = rng.normal(0, 0.07 * POINT_WORLD, (n_points, 2))
        pts = centres[rng.integers(4, size=n_points)] + spread
        pts = np.clip(pts, 0, POINT_WORLD)
    rewards = rng.integers(1, 11, size=n_points)
    tsp = 0.7124 * math.sqrt(n_points * POINT_WORLD**2)
    budget = budget_fraction * tsp / n_robots
    depot = (POINT_WORLD / 2, POINT_WORLD / 2)
    robots = tuple(
        Robot(1.0, budget, PathMode.FIXED_START_END, depot, depot) for _ in range(n_robots)
    )
    nodes = tuple(Node.point(x, y, float(w)) for (x, y), w in zip(pts, rewards, strict=True))
    return Problem(robots, nodes)


def _check_depots(problem: Problem) -> None:
    for i, r in enumerate(problem.robots):
        if r.mode is not PathMode.FIXED_START_END:
            raise ValueError(f"robot {i}: the references need fixed_start_end robots, got {r.mode}")


# -- exact MILP -------------------------------------------------------------------------------


@dataclass(frozen=True)
class MilpResult:
    """Best plan of the MILP, its reward, the solver's upper bound and whether it is optimal."""

    plan: Plan
    reward: float
    bound: float
    optimal: bool


def milp_optimum(problem: Problem, time_limit: float = 60.0) -> MilpResult:
    """Exact team orienteering optimum of a point-region problem by MILP (HiGHS): arc variables
    per robot, degree and flow constraints, budget per robot, Miller-Tucker-Zemlin subtour
    elimination. Node 0 is each robot's start, node N + 1 its end."""
    _check_depots(problem)
    if not all(n.is_point for n in problem.nodes):
        raise ValueError("the MILP reference handles point regions only")
    n, R = problem.n_nodes, problem.n_robots
    pts = np.array([n_.polygon[0] for n_ in problem.nodes])
    rewards = problem.rewards
    V = n + 2
    arcs = [(a, b) for a in range(V) for b in range(V) if a != b and a != V - 1 and b != 0]
    n_arc = len(arcs)
    # variables per robot: arcs, visits y (n), order u (n)
    per = n_arc + 2 * n
    nvar = R * per
    c = np.zeros(nvar)
    integrality = np.zeros(nvar)
    lo = np.zeros(nvar)
    hi = np.ones(nvar)
    rows, cols, vals, lb, ub = [], [], [], [], []

    def add(entries: list[tuple[int, float]], low: float, high: float) -> None:
        r = len(lb)
        for j, v in entries:
            rows.append(r)
            cols.append(j)
            vals.append(v)
        lb.append(low)
        ub.append(high)

    for r, robot in enumerate(problem.robots):
        base = r * per
        loc = np.vstack([robot.start, pts, robot.end])
        dist = np.hypot(*(loc[:, None, :] - loc[None, :, :]).transpose(2, 0, 1)) / robot.speed
        out_arcs: list[list[int]] = [[] for _ in range(V)]
        in_arcs: list[list[int]] = [[] for _ in range(V)]
        for t, (a, b) in enumerate(arcs):
            out_arcs[a].append(base + t)
            in_arcs[b].append(base + t)
        integrality[base : base + n_arc + n] = 1
        yv = base + n_arc
        uv = yv + n
        lo[uv : uv + n], hi[uv : uv + n] = 1.0, float(n)
        c[yv : yv + n] = -rewards
        add([(j, 1.0) for j in out_arcs[0]], 1.0, 1.0)  # leave the start once (maybe to the end)
        add([(j, 1.0) for j in in_arcs[V - 1]], 1.0, 1.0)
        for k in range(n):
            node = k + 1
            add([(j, 1.0) for j in out_arcs[node]] + [(yv + k, -1.0)], 0.0, 0.0)
            add([(j, 1.0) for j in in_arcs[node]] + [(yv + k, -1.0)], 0.0, 0.0)
        add([(base + t, float(dist[a, b])) for t, (a, b) in enumerate(arcs)], -np.inf, robot.budget)
        for t, (a, b) in enumerate(arcs):
            if 1 <= a <= n and 1 <= b <= n:  # u_a - u_b + n x_ab <= n - 1
                add([(uv + a - 1, 1.0), (uv + b - 1, -1.0), (base + t, float(n))], -np.inf, n - 1.0)
    for k in range(n):
        add([(r * per + n_arc + k, 1.0) for r in range(R)], 0.0, 1.0)
    A = sparse.csr_array((vals, (rows, cols)), shape=(len(lb), nvar))
    res = optimize.milp(
        c,
        constraints=optimize.LinearConstraint(A, lb, ub),
        integrality=integrality,
        bounds=optimize.Bounds(lo, hi),
        options={"time_limit": time_limit, "mip_rel_gap": 1e-9},
    )
    if res.x is None:
        raise RuntimeError(f"MILP found no solution: {res.message}")
    paths = []
    for r, robot in enumerate(problem.robots):
        x = res.x[r * per : r * per + n_arc] > 0.5
        succ = {a: b for (a, b), on in zip(arcs, x, strict=True) if on}
        order, node = [], 0
        while node != V - 1:
            node = succ[node]
            order.append(node)
        loc = np.vstack([robot.start, pts[[v - 1 for v in order[:-1]]], robot.end])
        paths.append(loc)
    plan = Plan.evaluate(problem, paths)
    bound = -float(res.mip_dual_bound) if res.mip_dual_bound is not None else math.inf
    return MilpResult(plan, plan.reward, bound, bool(res.status == 0))


# -- PyVRP --------------------------------------------------------------------------------------


def polygon_samples(node: Node, density: int, seed: int) -> np.ndarray:
    """``density`` candidate points (D, 2) of a region for PyVRP: the interior point first, then
    half of the rest evenly along the boundary and the others uniform inside (seeded)."""
    if node.is_point:
        return node.polygon.copy()
    poly = shapely.Polygon(node.polygon)
    out = [node.interior_point()]
    n_boundary = (density - 1) // 2
    ring = poly.exterior
    out += [
        np.array(ring.interpolate(t, normalized=True).coords[0])
        for t in (np.arange(n_boundary) + 0.5) / max(n_boundary, 1)
    ]
    rng = np.random.default_rng(seed)
    lo, hi = node.polygon.min(axis=0), node.polygon.max(axis=0)
    while len(out) < density:
        p = rng.uniform(lo, hi)
        if poly.contains(shapely.Point(p)):
            out.append(p)
    return np.array(out[:density])


def _inside(node: Node, p: np.ndarray, eps: float) -> np.ndarray:
    """A boundary sample moved eps inside (so round-off cannot put it outside)."""
    v = node.polygon
    if v.shape[0] == 1:
        return p
    orient = 1.0 if shapely.Polygon(v).exterior.is_ccw else -1.0
    return np.array(region_kernels.nudge_inside(p[0], p[1], v, 0, v.shape[0], orient, eps))


def pyvrp_plan(
    problem: Problem, runtime: float, density: int = 1, seed: int = 0
) -> tuple[Plan, int]:
    """PyVRP's best plan within ``runtime`` seconds: every region becomes ``density`` optional
    clients (one mutually exclusive group per polygon) with the region's reward as prize, one
    vehicle type per robot with its depot and ``max_distance`` = budget x speed. Distances are
    integers: world lengths scaled and rounded up, so a PyVRP-feasible route is feasible here.
    Returns the plan evaluated on the true regions and PyVRP's iteration count."""
    import pyvrp  # optional: the test / benchmark extra
    from pyvrp.stop import MaxRuntime

    _check_depots(problem)
    eps = 1e-4 * problem.extent
    scale = 1e5 / problem.extent
    limits = [int(math.floor(r.budget * r.speed * scale * (1 - 1e-9))) for r in problem.robots]
    big = int(sum(limits)) + 1  # one reward unit outweighs any length
    m = pyvrp.Model()
    coords: list[np.ndarray] = []

    def location(p: np.ndarray) -> object:
        coords.append(np.asarray(p, dtype=float))
        return m.add_location(float(p[0]), float(p[1]))

    locs = []
    depots = {}
    for r in problem.robots:
        if r.start not in depots:
            locs.append(location(np.array(r.start)))
            depots[r.start] = m.add_depot(locs[-1])
    client_points = []
    for k, node in enumerate(problem.nodes):
        if node.reward <= 0:
            continue
        samples = [_inside(node, p, eps) for p in polygon_samples(node, density, seed + k)]
        group = m.add_client_group(required=False) if len(samples) > 1 else None
        prize = int(round(node.reward * big))
        for p in samples:
            locs.append(location(p))
            m.add_client(locs[-1], prize=prize, required=False, group=group)
            client_points.append(p)
    for r, lim in zip(problem.robots, limits, strict=True):
        m.add_vehicle_type(
            num_available=1, start_depot=depots[r.start], end_depot=depots[r.end], max_distance=lim
        )
    xy = np.array(coords)
    dist = np.ceil(np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) * scale)
    for a, la in enumerate(locs):
        for b, lb in enumerate(locs):
            m.add_edge(la, lb, int(dist[a, b]))
    res = m.solve(MaxRuntime(runtime), seed=seed, display=False)
    paths = [np.array([r.start, r.end], dtype=float) for r in problem.robots]
    if res.best.is_feasible():
        for route in res.best.routes():
            robot = problem.robots[route.vehicle_type()]
            visits = [client_points[a.idx] for a in route if a.is_client()]  # idx: client number
            paths[route.vehicle_type()] = np.vstack([robot.start, *visits, robot.end])
    return Plan.evaluate(problem, paths), int(res.num_iterations)
