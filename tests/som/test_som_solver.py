"""The solver-facing API: point regions, zero-reward nodes, inferred bounds, path credit,
restarts and the exports of ``agents.som``."""

import json
import warnings

import numpy as np
import pytest

import agents.som as som
from agents.som import (
    Credit,
    Node,
    PathMode,
    Plan,
    PostOptConfig,
    Problem,
    Regions,
    Robot,
    SOMConfig,
    SOMPlanner,
)
from agents.som.generator import EnvConfig, random_environment
from agents.som.io import problem_from_dict, problem_to_dict
from agents.som.planner import duplication_counts
from tests.som.strategies import check_invariants


def _mixed_problem(credit: Credit = Credit.WAYPOINTS) -> Problem:
    """Polygons, point regions and zero-reward nodes, fixed and free robots, no bounds given."""
    base = random_environment(3, EnvConfig(size=200, n_nodes=8, radius_min=5, radius_max=25))
    rng = np.random.default_rng(0)
    points = [Node.point(*rng.uniform(0, 200, 2), float(w)) for w in (1, 2, 0, 3, 0)]
    robots = (Robot(1.0, 300.0, PathMode.FIXED_START, (50.0, 60.0)), Robot(1.0, 200.0))
    return Problem(robots, base.nodes + tuple(points), None, credit)


def _moved(problem: Problem, scale: float, shift: float) -> Problem:
    """The problem with every coordinate mapped x -> scale x + shift (speeds scaled too, so the
    travel times stay the same), bounds inferred again."""

    def f(p):
        return None if p is None else tuple(scale * np.asarray(p) + shift)

    robots = [
        Robot(r.speed * scale, r.budget, r.mode, f(r.start), f(r.end)) for r in problem.robots
    ]
    nodes = [Node(scale * n.polygon + shift, n.reward) for n in problem.nodes]
    return Problem(robots, nodes, None, problem.credit)


def test_point_regions_are_nodes():
    a, b = Node.point(1.0, 2.0, 3.0), Node(np.array([1.0, 2.0]), 3.0)
    assert a.is_point and b.is_point and a.polygon.shape == (1, 2)
    assert np.array_equal(a.polygon, b.polygon)
    assert np.array_equal(a.interior_point(), [1.0, 2.0])
    with pytest.raises(ValueError, match="a point"):
        Node(np.array([[0.0, 0.0], [1.0, 1.0]]), 1.0)


def test_json_round_trips_point_regions_zero_rewards_and_credit():
    problem = _mixed_problem(Credit.PATH)
    data = json.loads(json.dumps(problem_to_dict(problem)))
    again = problem_from_dict(data)
    assert again.robots == problem.robots and again.bounds == problem.bounds
    assert again.credit is Credit.PATH
    assert [n.reward for n in again.nodes] == [n.reward for n in problem.nodes]
    assert all(
        np.array_equal(a.polygon, b.polygon)
        for a, b in zip(again.nodes, problem.nodes, strict=True)
    )
    assert sum(n.is_point for n in again.nodes) == 5 and min(again.rewards) == 0.0
    data.pop("bounds")  # missing bounds are inferred again, to the same rectangle
    assert problem_from_dict(data).bounds == problem.bounds


def test_bounds_are_inferred_with_a_margin_and_may_be_negative():
    nodes = (Node.point(-30.0, -5.0), Node.point(-10.0, 15.0))
    p = Problem((Robot(1.0, 100.0, PathMode.FIXED_START, (-20.0, 0.0)),), nodes)
    assert p.bounds == pytest.approx((-31.0, -6.0, -9.0, 16.0))
    assert Problem((Robot(),), (Node.point(3.0, 4.0),)).bounds == (2.0, 3.0, 4.0, 5.0)
    explicit = Problem((Robot(),), nodes, (-100, -100, 100, 100))
    assert explicit.extent == 200.0


def test_a_tiny_scaled_problem_gives_the_scaled_plan_exactly():
    # Scaling by a power of two is exact in floating point, and every default (nudge, initial
    # radius, tolerances) scales with the inferred extent, so the runs are bit-identical.
    problem = _mixed_problem()
    scale = 2.0**-30
    for post in (None, PostOptConfig(perturbations=3)):
        cfg = SOMConfig(delta=0.05, post_opt=post)
        a = SOMPlanner(cfg).plan(problem).plan
        b = SOMPlanner(cfg).plan(_moved(problem, scale, 0.0)).plan
        assert a.reward == b.reward and a.observed == b.observed
        for x, y in zip(a.paths, b.paths, strict=True):
            assert np.array_equal(scale * x, y)


@pytest.mark.parametrize("shift", [-777.0, -5000.0])
def test_a_shifted_problem_with_negative_coordinates_gives_the_shifted_plan(shift):
    # A shift changes round-off in the last bits only: the same visits, paths equal to ~1e-9.
    problem = _mixed_problem()
    cfg = SOMConfig(delta=0.05, post_opt=PostOptConfig())
    a = SOMPlanner(cfg).plan(problem).plan
    moved = _moved(problem, 1.0, shift)
    assert max(moved.bounds) < 0
    b = SOMPlanner(cfg).plan(moved).plan
    assert a.reward == b.reward and a.observed == b.observed
    for x, y in zip(a.paths, b.paths, strict=True):
        assert np.allclose(x + shift, y, atol=1e-6)


def test_zero_reward_nodes_are_never_presented():
    assert duplication_counts(np.array([0.0, 2.0, 4.0, 0.0]), None).tolist() == [0, 1, 2, 0]
    problem = _mixed_problem()
    plan = SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan
    check_invariants(problem, plan)
    with pytest.warns(UserWarning, match="every node reward is 0"):
        flat = Problem((Robot(1.0, 50.0),), (Node.point(0.0, 0.0, 0.0), Node.point(5.0, 5.0, 0)))
    assert SOMPlanner(SOMConfig(delta=0.2)).plan(flat).plan.reward == 0.0


def test_path_credit_collects_a_point_the_path_passes_through():
    robot = Robot(1.0, 100.0, PathMode.FIXED_START_END, (0.0, 0.0), (10.0, 0.0))
    nodes = (Node.point(4.0, 0.0, 2.0), Node.point(4.0, 1.0, 5.0))
    path = [np.array([[0.0, 0.0], [10.0, 0.0]])]
    assert Plan.evaluate(Problem((robot,), nodes), path).reward == 0.0
    on_path = Plan.evaluate(Problem((robot,), nodes, credit=Credit.PATH), path)
    assert on_path.reward == 2.0 and on_path.observed == ((0,),)
    # A closed loop's closing edge counts too.
    loop = Problem((Robot(1.0, 100.0),), (Node.point(5.0, 0.0),), credit="path")
    tri = [np.array([[0.0, 0.0], [5.0, 5.0], [10.0, 0.0]])]
    assert Plan.evaluate(loop, tri).reward == 1.0


def test_path_credit_plans_agree_with_shapely():
    problem = _mixed_problem(Credit.PATH)
    plan = SOMPlanner(SOMConfig(delta=0.05, post_opt=PostOptConfig())).plan(problem).plan
    check_invariants(problem, plan)
    waypoint_only = Plan.evaluate(_mixed_problem(), list(plan.paths))
    assert plan.reward >= waypoint_only.reward


def test_restarts_are_deterministic_and_the_best_of_the_seeds():
    problem = random_environment(2, EnvConfig(n_nodes=25, n_robots=2))
    cfg = SOMConfig(delta=0.05, seed=7, restarts=3)
    serial = SOMPlanner(SOMConfig(**{**cfg.__dict__, "workers": 1})).plan(problem)
    parallel = SOMPlanner(SOMConfig(**{**cfg.__dict__, "workers": 2})).plan(problem)
    assert serial.plan.reward == parallel.plan.reward and serial.seed == parallel.seed
    assert all(
        np.array_equal(a, b) for a, b in zip(serial.plan.paths, parallel.plan.paths, strict=True)
    )
    singles = [SOMPlanner(SOMConfig(delta=0.05, seed=s)).plan(problem) for s in (7, 8, 9)]
    rewards = [r.plan.reward for r in singles]
    assert serial.plan.reward == max(rewards)
    assert serial.seed == 7 + rewards.index(max(rewards))


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match="SOMConfig.restarts must be >= 1"):
        SOMConfig(restarts=0)
    with pytest.raises(ValueError, match="PostOptConfig.perturbations must be >= 0"):
        PostOptConfig(perturbations=-1)
    with pytest.raises(TypeError, match="SOMConfig.post_opt must be a PostOptConfig"):
        SOMConfig(post_opt=True)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="Problem.credit must be one of waypoints, path"):
        Problem((Robot(),), (Node.point(0, 0),), credit="edges")  # type: ignore[arg-type]


def test_everything_a_user_needs_is_exported():
    for name in (
        "Node",
        "Problem",
        "Robot",
        "Regions",
        "SOMPlanner",
        "SOMConfig",
        "PostOptConfig",
        "Credit",
        "PathMode",
        "Plan",
        "load_problem",
        "save_plan",
    ):
        assert name in som.__all__ and hasattr(som, name)
    exact = Regions.from_polygons([np.array([[1.0, 2.0]])])
    assert len(exact) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p = Problem((Robot(1.0, 100.0),), (Node.point(0, 0), Node.point(10, 0)))
        check_invariants(p, SOMPlanner(SOMConfig(delta=0.1)).plan(p).plan)
