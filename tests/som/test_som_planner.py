"""Invariants of the SOM planner: budgets, rewards recomputed from scratch, fixed waypoints,
determinism, anytime behaviour and online re-planning."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from agents.som.generator import EnvConfig, random_environment
from agents.som.plan import Plan
from agents.som.planner import SOMConfig, SOMPlanner, duplication_counts
from agents.som.problem import PathMode, Robot
from tests.som.strategies import check_invariants, problems

FAST = SOMConfig(delta=0.04, sigma0=2.0)  # 1 / delta = 25 epochs keeps each run short


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_plans_meet_budgets_rewards_and_fixed_waypoints(problem):
    result = SOMPlanner(FAST).plan(problem)
    check_invariants(problem, result.plan)
    assert result.plan.reward == result.best_history[-1] or result.epochs == 0
    assert all(np.diff(result.best_history) >= 0)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(), problems())
def test_replanning_keeps_invariants(first, second):
    plan = SOMPlanner(FAST).plan(first).plan
    robots = second.robots[: first.n_robots]
    if len(robots) < first.n_robots:
        robots = robots + first.robots[len(robots) :]
    target = second.with_robots(robots)
    result = SOMPlanner(FAST).replan(target, plan, sigma0=0.5)
    check_invariants(target, result.plan)


def test_same_seed_same_plan_and_other_seed_differs():
    problem = random_environment(5, EnvConfig(n_nodes=40))
    a = SOMPlanner(SOMConfig(seed=3)).plan(problem)
    b = SOMPlanner(SOMConfig(seed=3)).plan(problem)
    c = SOMPlanner(SOMConfig(seed=4)).plan(problem)
    assert a.best_history == b.best_history
    assert all(np.array_equal(x, y) for x, y in zip(a.plan.paths, b.plan.paths, strict=True))
    assert not all(
        x.shape == y.shape and np.array_equal(x, y)
        for x, y in zip(a.plan.paths, c.plan.paths, strict=True)
    )


def test_shapely_backend_gives_the_same_plan():
    problem = random_environment(2, EnvConfig(n_nodes=25))
    a = SOMPlanner(SOMConfig(seed=1, delta=0.02)).plan(problem)
    b = SOMPlanner(SOMConfig(seed=1, delta=0.02, geometry="shapely")).plan(problem)
    assert a.plan.reward == b.plan.reward and a.epochs == b.epochs


def test_default_run_converges_long_before_one_over_delta():
    problem = random_environment(0)
    result = SOMPlanner(SOMConfig(seed=0)).plan(problem)
    assert result.stop_reason == "converged" and result.converged_epoch == result.epochs
    assert result.epochs < 0.2 / SOMConfig().delta
    assert result.best_epoch <= result.epochs
    check_invariants(problem, result.plan)


def test_nothing_improves_after_convergence():
    problem = random_environment(0, EnvConfig(n_nodes=40))
    cfg = SOMConfig(seed=2, delta=0.004, stop_on_convergence=False)  # 1 / delta = 250 epochs
    result = SOMPlanner(cfg).plan(problem)
    assert result.stop_reason == "max_epochs" and result.epochs == 249
    assert result.converged_epoch is not None and result.best_epoch <= result.converged_epoch
    # The network itself stays put once converged.
    tail = result.reward_history[result.converged_epoch - 1 :]
    assert len(set(tail)) == 1


def test_callback_sees_every_epoch_and_can_stop():
    problem = random_environment(0, EnvConfig(n_nodes=30))
    seen = []

    def cb(info):
        seen.append(info)
        return info.epoch == 7

    result = SOMPlanner(SOMConfig()).plan(problem, callback=cb)
    assert result.stop_reason == "callback" and result.epochs == 7
    assert [i.epoch for i in seen] == list(range(1, 8))
    assert [i.best_reward for i in seen] == list(result.best_history)
    assert all(i.best_reward >= i.reward for i in seen)
    assert all(b.sigma < a.sigma for a, b in itertools.pairwise(seen))


def test_time_limit_returns_a_feasible_plan():
    problem = random_environment(0)
    result = SOMPlanner(SOMConfig(time_limit=1e-6)).plan(problem)
    assert result.stop_reason == "time_limit" and result.epochs == 1
    check_invariants(problem, result.plan)


def test_replan_starts_from_the_previous_plan():
    problem = random_environment(8)
    first = SOMPlanner(SOMConfig(seed=0)).plan(problem).plan
    # New information: the five lowest-reward nodes disappear.
    keep = np.argsort(problem.rewards)[5:]
    new = problem.with_nodes([problem.nodes[k] for k in sorted(keep)])
    again = SOMPlanner(SOMConfig(seed=1)).replan(new, first, sigma0=0.2)
    check_invariants(new, again.plan)
    # The run starts from the previous paths, so it can only improve on them.
    assert again.plan.reward >= Plan.evaluate(new, list(first.paths)).reward
    assert again.best_history[0] >= Plan.evaluate(new, list(first.paths)).reward


def test_fixed_start_robots_start_where_asked():
    robots = (
        Robot(1.0, 500.0, PathMode.FIXED_START, start=(100.0, 100.0)),
        Robot(1.0, 500.0, PathMode.FIXED_START_END, start=(900.0, 900.0), end=(900.0, 500.0)),
        Robot(1.0, 500.0, PathMode.OPEN),
    )
    problem = random_environment(4).with_robots(robots)
    result = SOMPlanner(SOMConfig(seed=0)).plan(problem)
    check_invariants(problem, result.plan)
    assert result.plan.reward > 0


def test_duplication_counts():
    assert duplication_counts(np.array([2.0, 4.0, 6.0]), None).tolist() == [1, 2, 3]
    assert duplication_counts(np.array([0.5, 1.5]), None).tolist() == [1, 3]
    assert duplication_counts(np.array([1.0, 3.0, 10.0]), 2.0).tolist() == [1, 2, 5]
    with pytest.raises(ValueError, match="reward_divisor"):
        duplication_counts(np.array([1.0, math.pi]), None)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sigma0": 0}, "sigma0"),
        ({"sigma0": math.inf}, "sigma0 must be finite"),
        ({"reward_divisor": math.inf}, "reward_divisor must be finite"),
        ({"nudge": math.nan}, "nudge must be finite"),
        ({"init_radius": math.inf}, "init_radius must be finite"),
        ({"delta": 1.5}, "delta"),
        ({"geometry": "gpu"}, "numba"),
        ({"patience": 0}, "patience"),
        ({"time_limit": -1}, "time_limit"),
    ],
)
def test_config_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SOMConfig(**kwargs)
