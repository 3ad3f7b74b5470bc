import numpy as np
from hypothesis import HealthCheck, given, settings

from agents.som.baselines import plan_centroid, plan_greedy, plan_sequential, plan_uniform
from agents.som.generator import EnvConfig, random_environment
from agents.som.planner import SOMConfig, SOMPlanner
from tests.som.strategies import check_invariants, problems

FAST = SOMConfig(delta=0.04, sigma0=2.0)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_baseline_plans_meet_the_invariants(problem):
    for plan in (
        plan_sequential(problem, FAST),
        plan_uniform(problem, FAST),
        plan_centroid(problem, FAST),
        plan_greedy(problem),
    ):
        check_invariants(problem, plan)


def test_sequential_with_one_robot_is_the_som():
    problem = random_environment(3, EnvConfig(n_robots=1, n_nodes=30))
    assert plan_sequential(problem, FAST).reward == SOMPlanner(FAST).plan(problem).plan.reward


def test_sequential_robots_do_not_chase_nodes_already_taken():
    problem = random_environment(3, EnvConfig(n_robots=3, n_nodes=40))
    plan = plan_sequential(problem, FAST)
    # Each robot plans only for nodes its predecessors did not observe; overlaps are incidental
    # (a waypoint inside an unplanned region), so most observations are unique.
    sets = [set(o) for o in plan.observed]
    assert len(set.union(*sets)) >= 0.8 * sum(len(s) for s in sets)


def test_uniform_equals_som_when_rewards_are_uniform():
    problem = random_environment(4, EnvConfig(n_nodes=30, max_reward=1))
    assert plan_uniform(problem, FAST).reward == SOMPlanner(FAST).plan(problem).plan.reward


def test_uniform_scores_with_the_true_rewards():
    problem = random_environment(4, EnvConfig(n_nodes=30, max_reward=8))
    plan = plan_uniform(problem, FAST)
    assert plan.reward == sum(problem.rewards[k] for k in set().union(*map(set, plan.observed)))


def test_centroid_waypoints_sit_on_region_points():
    problem = random_environment(6, EnvConfig(n_nodes=30))
    plan = plan_centroid(problem, FAST)
    centres = np.array([n.interior_point() for n in problem.nodes])
    for path in plan.paths:
        gaps = np.hypot(*(path[:, None, :] - centres[None]).transpose(2, 0, 1)).min(axis=1)
        assert np.all(gaps < 1e-6)


def test_greedy_is_deterministic_and_collects_reward():
    problem = random_environment(2)
    a, b = plan_greedy(problem), plan_greedy(problem)
    assert a.reward == b.reward > 0
    assert all(np.array_equal(x, y) for x, y in zip(a.paths, b.paths, strict=True))


def test_greedy_respects_a_tiny_budget():
    problem = random_environment(2, EnvConfig(budget=1.0, n_nodes=20))
    plan = plan_greedy(problem)
    check_invariants(problem, plan)
    # Free starts are placed inside the most rewarding regions, so even this budget observes some.
    assert plan.reward >= sorted(problem.rewards)[-1]
