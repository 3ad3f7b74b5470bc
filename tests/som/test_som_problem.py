import copy

import numpy as np
import pytest
import shapely

from agents.som.generator import EnvConfig, random_environment
from agents.som.io import (
    load_plan,
    load_problem,
    plan_from_dict,
    plan_to_dict,
    problem_from_dict,
    problem_to_dict,
    save_plan,
    save_problem,
)
from agents.som.plan import Plan
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.problem import Node, PathMode, Problem, Robot
from tests.som.strategies import check_invariants

SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)


def test_node_rejects_self_intersecting_polygon():
    bowtie = np.array([[0, 0], [10, 10], [10, 0], [0, 10]], dtype=float)
    with pytest.raises(ValueError, match="simple"):
        Node(bowtie, 1.0)


@pytest.mark.parametrize("reward", [-1e-9, -1.0, float("nan"), float("inf")])
def test_node_rejects_negative_or_non_finite_reward(reward):
    with pytest.raises(ValueError, match="Node.reward"):
        Node(SQUARE, reward)


def test_node_rejects_degenerate_polygons():
    with pytest.raises(ValueError, match="a point \\(1, 2\\) or a \\(V, 2\\) vertex array"):
        Node(SQUARE[:2], 1.0)
    with pytest.raises(ValueError, match="zero area|simple"):
        Node(np.array([[0, 0], [1, 1], [2, 2]], dtype=float), 1.0)


def test_node_accepts_closed_ring():
    assert Node(np.vstack([SQUARE, SQUARE[:1]]), 2).polygon.shape == (4, 2)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"budget": 0.0}, "budget"),
        ({"speed": -1.0}, "speed"),
        ({"mode": "teleport"}, "closed, open, fixed_start, fixed_start_end"),
        ({"mode": "fixed_start"}, "start is required"),
        ({"mode": "closed", "start": (1, 1)}, "start must be None"),
        ({"mode": "fixed_start_end", "start": (0, 0)}, "end is required"),
        (
            {"mode": "fixed_start_end", "start": (0, 0), "end": (500, 0), "budget": 100},
            "straight-line",
        ),
    ],
)
def test_robot_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Robot(**kwargs)


def test_fixed_start_outside_world_is_rejected():
    robot = Robot(1.0, 100.0, "fixed_start", start=(2000.0, 5.0))
    with pytest.raises(ValueError, match=r"robots\[0\]\.start .* outside"):
        Problem((robot,), (Node(SQUARE, 1),), (0, 0, 1000, 1000))


def test_problem_needs_robots_and_nodes():
    with pytest.raises(ValueError, match="robots"):
        Problem((), (Node(SQUARE, 1),))
    with pytest.raises(ValueError, match="nodes"):
        Problem((Robot(),), ())
    with pytest.raises(ValueError, match="bounds"):
        Problem((Robot(),), (Node(SQUARE, 1),), (0, 0, -1, 5))


def test_generator_is_seeded_and_follows_the_config():
    cfg = EnvConfig(n_nodes=30)
    a, b, c = random_environment(3, cfg), random_environment(3, cfg), random_environment(4, cfg)
    assert all(np.array_equal(x.polygon, y.polygon) for x, y in zip(a.nodes, b.nodes, strict=True))
    assert not np.array_equal(a.nodes[0].polygon, c.nodes[0].polygon)
    assert a.n_nodes == 30 and a.n_robots == 3
    assert set(a.rewards) <= {1.0, 2.0, 3.0, 4.0}
    for n in a.nodes:
        assert 3 <= n.polygon.shape[0] <= 6


def test_rewards_favour_low_values():
    p = random_environment(0, EnvConfig(n_nodes=2000, max_reward=8))
    counts = np.bincount(p.rewards.astype(int), minlength=9)[1:]
    assert counts[0] > counts[3] > counts[7] > 0


def test_json_round_trip(tmp_path):
    robots = (Robot(2.0, 300.0, PathMode.FIXED_START_END, (10, 10), (150, 20)), Robot())
    problem = random_environment(1, EnvConfig(size=200, n_nodes=6)).with_robots(robots)
    save_problem(problem, tmp_path / "p.json")
    loaded = load_problem(tmp_path / "p.json")
    assert loaded.robots == problem.robots
    assert all(
        np.array_equal(a.polygon, b.polygon) and a.reward == b.reward
        for a, b in zip(loaded.nodes, problem.nodes, strict=True)
    )
    plan = SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan
    save_plan(plan, tmp_path / "plan.json")
    again = load_plan(tmp_path / "plan.json", loaded)
    assert again.reward == plan.reward and again.observed == plan.observed
    assert all(np.array_equal(a, b) for a, b in zip(again.paths, plan.paths, strict=True))


def test_plan_with_wrong_reward_is_rejected():
    problem = random_environment(1, EnvConfig(size=200, n_nodes=6))
    data = plan_to_dict(SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan)
    data["reward"] += 1
    with pytest.raises(ValueError, match="re-evaluation"):
        plan_from_dict(data, problem)


def test_a_plan_file_is_not_a_problem_file():
    problem = random_environment(1, EnvConfig(size=200, n_nodes=6))
    data = plan_to_dict(SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan)
    with pytest.raises(ValueError, match="som-problem"):
        problem_from_dict(data)


def test_problem_json_errors_name_the_entry():
    data = problem_to_dict(random_environment(1, EnvConfig(size=200, n_nodes=3)))
    del data["robots"][0]["budget"]
    with pytest.raises(ValueError, match=r"robots\[0\] is missing the field 'budget'"):
        problem_from_dict(data)
    data = problem_to_dict(random_environment(1, EnvConfig(size=200, n_nodes=3)))
    data["nodes"][2]["reward"] = -3
    with pytest.raises(ValueError, match=r"nodes\[2\]: Node.reward must be"):
        problem_from_dict(data)


@pytest.mark.parametrize(
    "poly",
    [
        [[0, 0], [0, 0], [10, 0], [10, 10]],
        [[0, 0], [10, 0], [10, 0], [10, 0], [10, 10], [0, 0]],
        [[0, 0], [10, 0], [10, 10], [0, 0], [0, 0]],
    ],
)
def test_node_drops_repeated_consecutive_vertices(poly):
    node = Node(np.array(poly, dtype=float), 1.0)
    verts = node.polygon
    assert verts.shape == (3, 2)
    assert np.array_equal(verts[0], [0, 0])  # the first vertex stays first
    assert np.all(np.any(verts != np.roll(verts, -1, axis=0), axis=1))  # no zero-length edge
    assert shapely.Polygon(verts).equals(shapely.Polygon(poly))  # same region


def test_node_with_fewer_than_three_distinct_vertices_is_rejected():
    with pytest.raises(ValueError, match="3 distinct vertices"):
        Node(np.array([[0, 0], [0, 0], [5, 5], [5, 5]], dtype=float), 1.0)
    with pytest.raises(ValueError, match="finite"):
        Node(np.array([[0, 0], [np.nan, 0], [5, 5]], dtype=float), 1.0)


def test_planner_runs_on_a_polygon_with_a_repeated_vertex():
    # Used to divide by the zero-length edge in the nudge (ZeroDivisionError).
    poly = np.array([[0, 0], [0, 0], [10, 0], [10, 10]], dtype=float)
    robot = Robot(1.0, 100.0, PathMode.FIXED_START, start=(-5.0, -5.0))
    problem = Problem((robot,), (Node(poly, 1.0),), (-10.0, -10.0, 20.0, 20.0))
    plan = SOMPlanner(SOMConfig(seed=0)).plan(problem).plan
    check_invariants(problem, plan)
    assert plan.reward == 1.0


def test_problem_bounds_must_be_four_numbers():
    with pytest.raises(ValueError, match=r"Problem.bounds must be 4 numbers"):
        Problem((Robot(),), (Node(SQUARE, 1),), (0, 0, 5))


def _problem_dict():
    return problem_to_dict(random_environment(1, EnvConfig(size=200, n_nodes=3)))


def _set(path, value):
    """A mutation setting data[path[0]][path[1]]... to value."""

    def apply(data):
        for key in path[:-1]:
            data = data[key]
        data[path[-1]] = value

    return apply


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (_set(["robots", 0, "speed"], None), r"robots\[0\]\.speed must be a number, got None"),
        (_set(["robots", 0, "budget"], "800"), r"robots\[0\]\.budget must be a number"),
        (_set(["robots", 0, "speed"], True), r"robots\[0\]\.speed must be a number"),
        (_set(["bounds"], [0, 0, 5]), r"bounds must be null or \[xmin, ymin, xmax, ymax\] \(4"),
        (_set(["bounds"], [0, 0, "a", 5]), r"bounds must be null or \[xmin, ymin, xmax, ymax\]"),
        (_set(["credit"], "edges"), r"credit must be one of waypoints, path; got 'edges'"),
        (_set(["nodes", 1, "weight"], 3), r"nodes\[1\]\.weight: unknown key"),
        (_set(["robots", 0, "colour"], "red"), r"robots\[0\]\.colour: unknown key"),
        (_set(["depot"], [0, 0]), r"problem JSON: depot: unknown key"),
        (
            _set(["nodes", 1, "polygon"], [[0, 0], [1, 1]]),
            r"nodes\[1\]: Node.polygon must be a point",
        ),
        (_set(["nodes", 1, "reward"], -1), r"nodes\[1\]: Node.reward must be a finite number >= 0"),
        (_set(["robots", 0], 5), r"robots\[0\] must be an object, got 5"),
        (_set(["robots"], {"a": 1}), r"robots must be an array of robot objects"),
        (_set(["robots", 0, "mode"], 3), r"robots\[0\]\.mode must be one of closed, open"),
        (_set(["robots", 0, "mode"], "teleport"), r"robots\[0\]: Robot.mode must be one of"),
        (_set(["robots", 0, "start"], 5), r"robots\[0\]\.start must be null or an \[x, y\] pair"),
        (_set(["robots", 0, "end"], [1, 2, 3]), r"robots\[0\]\.end must be null or an \[x, y\]"),
        (_set(["nodes"], 5), r"nodes must be an array of node objects, got 5"),
        (_set(["nodes", 1], [1, 2]), r"nodes\[1\] must be an object"),
        (_set(["nodes", 1, "polygon"], 5), r"nodes\[1\]\.polygon must be an array of \[x, y\]"),
        (
            _set(["nodes", 1, "polygon"], [[0, 0], [1], [1, 1]]),
            r"nodes\[1\]\.polygon\[1\] must be an \[x, y\] pair",
        ),
        (_set(["nodes", 2, "reward"], None), r"nodes\[2\]\.reward must be a number"),
    ],
)
def test_malformed_problem_json_is_a_value_error_naming_the_field(mutate, match):
    data = _problem_dict()
    mutate(data)
    with pytest.raises(ValueError, match=match):
        problem_from_dict(data)


def test_fixed_start_robot_from_json_names_the_field():
    data = _problem_dict()
    data["robots"] = [data["robots"][0], {"speed": 1, "budget": 99, "mode": "fixed_start"}]
    data["robots"][1]["start"] = 5
    with pytest.raises(ValueError, match=r"robots\[1\]\.start must be null or an \[x, y\] pair"):
        problem_from_dict(data)
    data["robots"][1]["start"] = [5, 5]
    assert problem_from_dict(data).robots[1].start == (5.0, 5.0)


def test_problem_json_that_is_not_an_object_is_rejected():
    with pytest.raises(ValueError, match="format 'som-problem'"):
        problem_from_dict([1, 2])


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d.pop("paths"), r"plan JSON: the file is missing the field 'paths'"),
        (lambda d: d.pop("reward"), r"plan JSON: the file is missing the field 'reward'"),
        (_set(["paths"], 5), r"plan JSON: paths must be an array of waypoint arrays"),
        (_set(["paths", 0], 5), r"plan JSON: paths\[0\] must be an array of \[x, y\] pairs"),
        (_set(["paths", 0, 0], [1]), r"plan JSON: paths\[0\]\[0\] must be an \[x, y\] pair"),
        (lambda d: d["paths"].append([]), r"paths has 2 entries but the problem has 1 robots"),
        (_set(["reward"], "3"), r"plan JSON: reward must be a number"),
    ],
)
def test_malformed_plan_json_is_a_value_error_naming_the_field(mutate, match):
    problem = random_environment(1, EnvConfig(size=200, n_nodes=6, n_robots=1))
    data = plan_to_dict(SOMPlanner(SOMConfig(delta=0.05)).plan(problem).plan)
    plan_from_dict(copy.deepcopy(data), problem)  # the unmodified file loads
    mutate(data)
    with pytest.raises(ValueError, match=match):
        plan_from_dict(data, problem)


def test_feasibility_checks_the_fixed_start_and_end():
    robot = Robot(1.0, 1000.0, PathMode.FIXED_START_END, start=(420.0, 500.0), end=(420.0, 600.0))
    problem = random_environment(2, EnvConfig(n_nodes=5)).with_robots((robot,))
    good = Plan.evaluate(problem, [np.array([[420.0, 500.0], [730.0, 469.0], [420.0, 600.0]])])
    assert good.is_feasible(problem) and good.violations(problem) == []
    wrong_end = Plan.evaluate(problem, [np.array([[420.0, 500.0], [730.0, 469.0]])])
    assert wrong_end.costs[0] <= robot.budget  # within budget, but it stops at the wrong place
    assert not wrong_end.is_feasible(problem)
    assert any("fixed end" in v for v in wrong_end.violations(problem))
    wrong_start = Plan.evaluate(problem, [np.array([[0.0, 0.0], [420.0, 600.0]])])
    assert any("fixed start" in v for v in wrong_start.violations(problem))
    assert not Plan.evaluate(problem, [np.zeros((0, 2))]).is_feasible(problem)
    single = Robot(1.0, 10.0, PathMode.FIXED_START_END, start=(5.0, 5.0), end=(5.0, 5.0))
    one = problem.with_robots((single,))
    assert not Plan.evaluate(one, [np.array([[5.0, 5.0]])]).is_feasible(one)
    tight = problem.with_robots((Robot(1.0, 150.0, "fixed_start_end", (420, 500), (420, 600)),))
    detour = Plan.evaluate(tight, [np.array([[420.0, 500.0], [0.0, 0.0], [420.0, 600.0]])])
    assert detour.costs[0] > 150.0 and not detour.is_feasible(tight)
    assert [v for v in detour.violations(tight) if "budget" in v] == detour.violations(tight)


def test_closed_loop_cost_includes_the_return_leg():
    """A closed loop's travel time includes the leg back to its first waypoint (shapely's ring
    length as the reference); a plan that fits only without that leg is infeasible."""
    path = np.array([[0.0, 0.0], [300.0, 0.0], [300.0, 400.0]])
    ring = shapely.LinearRing(path).length  # 300 + 400 + 500
    base = random_environment(3, EnvConfig(n_nodes=5))
    for speed in (1.0, 2.5):
        closed = base.with_robots((Robot(speed, 10_000.0, PathMode.CLOSED),))
        plan = Plan.evaluate(closed, [path])
        assert plan.costs[0] == pytest.approx(ring / speed)
        free = base.with_robots((Robot(speed, 10_000.0, PathMode.OPEN),))
        assert Plan.evaluate(free, [path]).costs[0] == pytest.approx(700.0 / speed)
    tight = base.with_robots((Robot(1.0, 1000.0, PathMode.CLOSED),))
    assert not Plan.evaluate(tight, [path]).is_feasible(tight)  # 1,200 s with the return leg
