import numpy as np
import pytest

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
from agents.som.planner import SOMConfig, SOMPlanner
from agents.som.problem import Node, PathMode, Problem, Robot

SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)


def test_node_rejects_self_intersecting_polygon():
    bowtie = np.array([[0, 0], [10, 10], [10, 0], [0, 10]], dtype=float)
    with pytest.raises(ValueError, match="simple"):
        Node(bowtie, 1.0)


@pytest.mark.parametrize("reward", [0.0, -1.0, float("nan")])
def test_node_rejects_non_positive_reward(reward):
    with pytest.raises(ValueError, match="Node.reward"):
        Node(SQUARE, reward)


def test_node_rejects_degenerate_polygons():
    with pytest.raises(ValueError, match="V >= 3"):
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
