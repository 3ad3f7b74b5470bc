"""Post-optimisation: every move keeps the budgets and the fixed ends, never lowers the reward,
and the reordering moves never lengthen a tour of the same waypoints; kernels against brute
force."""

import itertools

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.som import postopt, region_kernels, tour_kernels, tour_moves
from agents.som.config import PostOptConfig, SOMConfig
from agents.som.generator import EnvConfig, random_environment
from agents.som.geometry import NumbaGeometry, Regions
from agents.som.plan import Plan
from agents.som.planner import SOMPlanner
from agents.som.postopt import post_optimise
from agents.som.postopt_team import Team
from agents.som.problem import Node, PathMode, Problem, Robot
from tests.som.strategies import check_invariants, problems, shapely_region

MOVES = ("reorder", "reproject", "insert", "insert_tight", "relocate", "replace", "perturb")


@st.composite
def mixed_problems(draw: st.DrawFn) -> Problem:
    """``problems()`` with some regions turned into points and some rewards into zero."""
    base = draw(problems())
    nodes = []
    for n in base.nodes:
        kind = draw(st.sampled_from(["polygon", "point", "zero"]))
        if kind == "point":
            nodes.append(Node(n.interior_point(), n.reward))
        elif kind == "zero":
            nodes.append(Node(n.polygon, 0.0))
        else:
            nodes.append(n)
    return Problem(base.robots, tuple(nodes), base.bounds)


def _team(problem: Problem, seed: int) -> Team:
    plan = SOMPlanner(SOMConfig(delta=0.1, seed=seed)).plan(problem).plan
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    return Team(problem, list(plan.paths), geo, 1e-4 * problem.extent)


def _apply(team: Team, move: str, rng: np.random.Generator) -> None:
    for i in range(len(team.paths)):
        if move == "reorder":
            tour_moves.reorder(team, i, True, True)
        elif move == "reproject":
            tour_moves.reproject(team, i)
    if move in ("insert", "relocate", "replace"):
        getattr(postopt, move)(team)
    elif move == "insert_tight":
        postopt.insert_tight(team, 3, set())
    elif move == "perturb":
        postopt.perturb(team, rng)


def check_moves(problem: Problem, seed: int) -> None:
    team = _team(problem, seed)
    rng = np.random.default_rng(seed)
    for move in MOVES:
        before = [p.copy() for p in team.paths]
        lengths = [team.length(i) for i in range(len(before))]
        reward, seen = team.reward, team.seen & (problem.rewards > 0)
        _apply(team, move, rng)
        after = [team.length(i) for i in range(len(before))]
        for i, robot in enumerate(problem.robots):
            assert after[i] <= robot.budget * robot.speed  # never over a budget
            assert team.paths[i].shape[0] >= max(1, robot.mode.n_fixed)
        if move != "perturb":
            assert team.reward >= reward
        if move == "reorder":  # the same waypoints, never a longer tour
            for i, (old, new) in enumerate(zip(before, team.paths, strict=True)):
                assert np.array_equal(np.unique(old, axis=0), np.unique(new, axis=0))
                assert after[i] <= lengths[i]
        if move == "reproject":  # the same rewarding regions (or more), never a longer tour
            assert np.all(team.seen >= seen)
            assert all(a <= b for a, b in zip(after, lengths, strict=True))
        if move == "relocate":
            assert sum(after) <= sum(lengths)
        plan = Plan.evaluate(problem, team.paths)
        assert plan.reward == team.reward
        check_invariants(problem, plan)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mixed_problems(), st.integers(0, 3))
def test_each_move_keeps_budgets_and_never_lowers_the_reward(problem, seed):
    check_moves(problem, seed)


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mixed_problems(), st.integers(0, 3))
def test_each_move_keeps_budgets_and_never_lowers_the_reward_many(problem, seed):
    check_moves(problem, seed)


def check_tighten(problem: Problem, seed: int) -> None:
    """Tightening a robot's path never lengthens it, keeps its fixed ends and keeps every
    rewarding region the team observes (checked with shapely)."""
    team = _team(problem, seed)
    seen = {k for k in np.flatnonzero(team.seen) if problem.rewards[k] > 0}
    for i, robot in enumerate(problem.robots):
        old = team.paths[i]
        new = tour_moves.tighten(team, i, old)
        assert team.length(i, new) <= team.length(i, old)
        if robot.start is not None:
            assert tuple(new[0]) == robot.start
        if robot.end is not None:
            assert tuple(new[-1]) == robot.end and new.shape[0] >= 2
        paths = [new if k == i else p for k, p in enumerate(team.paths)]
        points = shapely.MultiPoint(np.vstack(paths))
        kept = {k for k in seen if shapely_region(problem.nodes[k]).distance(points) <= 1e-6}
        assert kept == seen


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mixed_problems(), st.integers(0, 3))
def test_tighten_never_lengthens_and_keeps_every_observed_region(problem, seed):
    check_tighten(problem, seed)


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mixed_problems(), st.integers(0, 3))
def test_tighten_never_lengthens_and_keeps_every_observed_region_many(problem, seed):
    check_tighten(problem, seed)


def _square(x0: float, y0: float, side: float) -> np.ndarray:
    return np.array([[x0, y0], [x0 + side, y0], [x0 + side, y0 + side], [x0, y0 + side]])


def test_tighten_pulls_a_waypoint_to_the_near_side_of_its_region():
    # Depot at the origin, one 10 x 10 square at x in [5, 15]: a waypoint on its far side
    # (14, 0) is 28 of travel; the optimum touches the near side, 2 x 5 (plus the nudge).
    depot = (0.0, 0.0)
    robot = Robot(1.0, 100.0, PathMode.FIXED_START_END, depot, depot)
    problem = Problem((robot,), (Node(_square(5, -5, 10), 1.0),), (-20, -20, 20, 20))
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    eps = 1e-4 * problem.extent
    team = Team(problem, [np.array([depot, (14.0, 0.0), depot])], geo, eps)
    new = tour_moves.tighten(team, 0, team.paths[0])
    assert team.length(0, new) == pytest.approx(10.0, abs=3 * eps)
    assert geo.coverage(new[1:2])[0, 0]


def test_tighten_keeps_collinear_waypoints_that_round_off_would_lengthen():
    # Hypothesis found it: three free waypoints on the segment start-end observe nothing, and
    # deleting them makes the path 1 ulp longer (1.8033033317351437 > ...435): they must stay.
    start, end = (17.5680687971729, 164.09696237545876), (19.272749209229957, 163.50877227098908)
    robot = Robot(0.5, 10.0, PathMode.FIXED_START_END, start, end)
    problem = Problem((robot,), (Node(_square(100, 100, 5), 1.0),), (0, 0, 200, 200))
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    team = Team(problem, [np.linspace(start, end, 5)], geo, 1e-4 * problem.extent)
    assert team.length(0, np.array([start, end])) > team.length(0)  # the round-off
    assert team.length(0, tour_moves.tighten(team, 0, team.paths[0])) <= team.length(0)


def test_insert_tight_fits_a_region_plain_insertion_cannot():
    # Path 0 -> (14, 0) -> 0 (length 28, budget 30) observes square A; square B above it costs
    # > 2 extra with the waypoint fixed, but once the waypoint moves to A's near corner the tour
    # 0 -> A -> B -> 0 is about 20 long.
    depot = (0.0, 0.0)
    robot = Robot(1.0, 30.0, PathMode.FIXED_START_END, depot, depot)
    nodes = (Node(_square(5, -5, 10), 1.0), Node(_square(5, 8, 10), 2.0))
    problem = Problem((robot,), nodes, (-20, -20, 40, 40))
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    team = Team(problem, [np.array([depot, (14.0, 0.0), depot])], geo, 1e-4 * problem.extent)
    assert not postopt.insert(team) and not team.seen[1]
    assert postopt.insert_tight(team, 3, set())
    assert team.seen.all() and team.length(0) <= 30.0
    check_invariants(problem, Plan.evaluate(problem, team.paths))


@settings(max_examples=20, deadline=None)
@given(mixed_problems(), st.integers(0, 3))
def test_post_optimised_plan_is_feasible_and_no_worse(problem, seed):
    cfg = SOMConfig(delta=0.1, seed=seed)
    pure = SOMPlanner(cfg).plan(problem)
    post = SOMPlanner(SOMConfig(delta=0.1, seed=seed, post_opt=PostOptConfig(perturbations=5)))
    result = post.plan(problem)
    assert result.som_reward == pure.plan.reward  # the same SOM run underneath
    assert result.plan.reward >= pure.plan.reward
    check_invariants(problem, result.plan)


def test_post_optimisation_off_keeps_the_pure_som():
    env = random_environment(0, EnvConfig(n_nodes=30))
    a = SOMPlanner(SOMConfig(delta=0.05)).plan(env)
    b = SOMPlanner(SOMConfig(delta=0.05, post_opt=None)).plan(env)
    assert a.plan.reward == b.plan.reward == a.som_reward
    assert all(np.array_equal(x, y) for x, y in zip(a.plan.paths, b.plan.paths, strict=True))


def _cycle_length(dist, cycle):
    return float(sum(dist[a, b] for a, b in zip(cycle, np.roll(cycle, -1), strict=True)))


@settings(max_examples=60, deadline=None)
@given(st.integers(3, 12), st.integers(0, 10_000), st.booleans())
def test_two_opt_reaches_a_two_opt_optimum_without_lengthening(n, seed, lock):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 100, (n, 2))
    dist = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    locked = np.zeros((n, n), dtype=bool)
    start = rng.permutation(n)
    u, w = start[0], start[1]  # an edge of the initial cycle
    if lock:
        locked[u, w] = locked[w, u] = True
    out = tour_kernels.improve_cycle(dist, locked, start, True, False, 1e-9, 1000)
    assert sorted(out) == list(range(n))
    assert _cycle_length(dist, out) <= _cycle_length(dist, start) + 1e-9
    if lock:  # the locked edge is still in the cycle
        k = int(np.flatnonzero(out == u)[0])
        assert w in (out[k - 1], out[(k + 1) % n])
    # No 2-opt move (reversing a segment, avoiding locked edges) shortens the result.
    base = _cycle_length(dist, out)
    for i, j in itertools.combinations(range(n), 2):
        a, b, c, d = out[i], out[(i + 1) % n], out[j], out[(j + 1) % n]
        if j == i + 1 or (i == 0 and j == n - 1) or locked[a, b] or locked[c, d]:
            continue
        cand = np.concatenate([out[: i + 1], out[i + 1 : j + 1][::-1], out[j + 1 :]])
        assert _cycle_length(dist, cand) >= base - 1e-6


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10_000))
def test_best_point_is_optimal_against_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    v = int(rng.integers(3, 7))
    ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(v) / v
    poly = rng.uniform(0, 50, 2) + rng.uniform(5, 20, v)[:, None] * np.stack(
        [np.cos(ang), np.sin(ang)], 1
    )
    a, b = rng.uniform(-20, 80, 2), rng.uniform(-20, 80, 2)
    px, py, cost = tour_kernels.best_point(a[0], a[1], b[0], b[1], poly, 0, v)
    region = shapely.Polygon(poly)
    assert region.distance(shapely.Point(px, py)) <= 1e-9
    assert cost == pytest.approx(np.hypot(*(a - (px, py))) + np.hypot(*(b - (px, py))))
    ring = region.exterior
    samples = shapely.get_coordinates(
        shapely.line_interpolate_point(ring, np.linspace(0, 1, 4000), normalized=True)
    )
    sampled = np.hypot(*(samples - a).T) + np.hypot(*(samples - b).T)
    assert cost <= sampled.min() + 1e-9
    # The cheapest insertion into a 2-waypoint open path agrees (before the nudge inside).
    path = np.array([a, b])
    pos, qx, qy, extra = tour_kernels.best_insertion(
        path, False, False, False, poly, 0, v, 1.0, 0.0
    )
    assert pos == 1 and extra == pytest.approx(cost - np.hypot(*(a - b)), abs=1e-9)
    assert region_kernels.region_nearest(qx, qy, poly, 0, v)[2] <= 1e-9


def test_post_optimise_improves_a_tight_point_instance():
    rng = np.random.default_rng(0)
    nodes = tuple(Node.point(*rng.uniform(0, 100, 2), float(w)) for w in rng.integers(1, 5, 60))
    depot = (50.0, 50.0)
    problem = Problem((Robot(1.0, 150.0, PathMode.FIXED_START_END, depot, depot),), nodes)
    som = SOMPlanner(SOMConfig(delta=0.05)).plan(problem)
    geo = NumbaGeometry(Regions.from_polygons(problem.polygons), problem.observe_tol)
    cfg = PostOptConfig(perturbations=20)
    paths = post_optimise(problem, list(som.plan.paths), geo, 1e-4 * problem.extent, cfg)
    better = Plan.evaluate(problem, paths)
    check_invariants(problem, better)
    assert better.reward > som.plan.reward
