import numpy as np
import pytest
import shapely

from agents.som.decmcts import DecMCTS, DecMCTSConfig
from agents.som.generator import EnvConfig, random_environment
from agents.som.prm import build_roadmap
from agents.som.problem import PathMode, Robot
from tests.som.strategies import check_invariants

SMALL = DecMCTSConfig(rounds=4, iterations=30, n_paths=4, n_samples=3)


def fixed_start_problem(n_nodes: int = 30, budget: float = 400.0):
    robots = tuple(
        Robot(1.0, budget, PathMode.FIXED_START, start=s) for s in ((400, 500), (600, 500))
    )
    return random_environment(7, EnvConfig(n_nodes=n_nodes)).with_robots(robots)


def test_roadmap_vertices_lie_in_regions_and_edges_are_symmetric():
    problem = fixed_start_problem()
    rm = build_roadmap(problem, 60, seed=1, k_neighbours=5)
    assert rm.points.shape == (62, 2) and rm.n_starts == 2
    assert np.array_equal(rm.points[:2], [[400, 500], [600, 500]])
    polys = [shapely.Polygon(n.polygon) for n in problem.nodes]
    for p in rm.points[2:]:
        assert any(poly.distance(shapely.Point(p)) <= 1e-9 for poly in polys)
    for v, nb in enumerate(rm.neighbours):
        assert len(nb) >= 5 and v not in nb
        for u in nb:
            assert v in rm.neighbours[u]
        assert np.allclose(rm.lengths[v], np.hypot(*(rm.points[nb] - rm.points[v]).T))
    assert np.array_equal(rm.coverage[2:].any(axis=1), np.ones(60, dtype=bool))


def test_roadmap_is_seeded():
    problem = fixed_start_problem()
    a, b, c = (build_roadmap(problem, 40, seed=s) for s in (3, 3, 4))
    assert np.array_equal(a.points, b.points) and not np.array_equal(a.points, c.points)
    assert all(np.array_equal(x, y) for x, y in zip(a.neighbours, b.neighbours, strict=True))


def test_roadmap_needs_fixed_starts():
    with pytest.raises(ValueError, match="fixed start"):
        build_roadmap(random_environment(0), 20, seed=0)


def test_decmcts_plan_is_feasible_starts_at_the_start_and_is_seeded():
    problem = fixed_start_problem()
    rm = build_roadmap(problem, 80, seed=2)
    a = DecMCTS(problem, rm, SMALL).solve()
    b = DecMCTS(problem, rm, SMALL).solve()
    check_invariants(problem, a)
    assert a.reward == b.reward > 0
    assert all(np.array_equal(x, y) for x, y in zip(a.paths, b.paths, strict=True))
    # Waypoints are roadmap vertices.
    for path in a.paths:
        assert all(np.any(np.all(rm.points == p, axis=1)) for p in path)


def test_decmcts_improves_with_more_search():
    problem = fixed_start_problem()
    rm = build_roadmap(problem, 80, seed=2)
    tiny = DecMCTS(problem, rm, DecMCTSConfig(rounds=1, iterations=1, n_paths=1)).solve()
    more = DecMCTS(problem, rm, DecMCTSConfig(rounds=6, iterations=60)).solve()
    assert more.reward > tiny.reward


def test_decmcts_config_validation():
    with pytest.raises(ValueError, match="gamma"):
        DecMCTSConfig(gamma=0.0)
    with pytest.raises(ValueError, match="rounds"):
        DecMCTSConfig(rounds=0)


@pytest.mark.parametrize("mode", [PathMode.FIXED_START_END, PathMode.CLOSED, PathMode.OPEN])
def test_decmcts_rejects_modes_it_cannot_honour(mode):
    # The tree search has no return leg or fixed end: a fixed_start_end robot used to get a plan
    # that stopped anywhere (and was reported feasible).
    problem = fixed_start_problem()
    rm = build_roadmap(problem, 30, seed=0)
    start = problem.robots[1].start
    kwargs = {
        PathMode.FIXED_START_END: {"start": start, "end": (420.0, 500.0)},
        PathMode.CLOSED: {},
        PathMode.OPEN: {},
    }[mode]
    robots = (problem.robots[0], Robot(1.0, 400.0, mode, **kwargs))
    match = rf"only robot mode 'fixed_start'; problem.robots\[1\] has mode '{mode.value}'"
    with pytest.raises(ValueError, match=match):
        DecMCTS(problem.with_robots(robots), rm, SMALL)


def test_decmcts_rejects_a_roadmap_of_other_starts():
    problem = fixed_start_problem()
    rm = build_roadmap(problem, 30, seed=0)
    moved = (problem.robots[0], Robot(1.0, 400.0, PathMode.FIXED_START, start=(10.0, 10.0)))
    with pytest.raises(ValueError, match="start vertices"):
        DecMCTS(problem.with_robots(moved), rm, SMALL)
