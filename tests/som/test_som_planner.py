"""Invariants of the SOM planner: budgets, rewards recomputed from scratch, fixed waypoints,
determinism, anytime behaviour and online re-planning."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from agents.som import freeze_epoch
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


@pytest.mark.parametrize("closed", [True, False])
def test_adaptation_moves_each_waypoint_by_the_neighbourhood_function(closed):
    """[S] Eq. 1 / Alg. 2: every free waypoint moves towards z by f = μ·exp(−l²/σ²), l the hop
    count from the winner, counted around the loop when the path is closed."""
    from agents.som.kernels import adapt_path

    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [-5.0, 5.0]])
    fixed = np.zeros(5, bool)
    fixed[2] = True  # a fixed waypoint never moves
    z = np.array([3.0, 4.0])
    sigma, mu = 1.7, 0.5
    new, new_fixed, length = adapt_path(path, fixed, closed, False, 0, *z, 0.0, 0.0, sigma, mu)
    hops = np.abs(np.arange(5) - 0)
    if closed:
        hops = np.minimum(hops, 5 - hops)  # waypoint 4 is one hop from waypoint 0
    f = mu * np.exp(-(hops**2) / sigma**2)
    expected = path + f[:, None] * (z - path)
    expected[2] = path[2]
    np.testing.assert_allclose(new, expected, rtol=1e-12)
    np.testing.assert_array_equal(new_fixed, fixed)
    segments = np.diff(np.vstack([expected, expected[:1]]) if closed else expected, axis=0)
    assert length == pytest.approx(np.hypot(*segments.T).sum())


def _square(x: float, y: float, side: float = 10.0) -> np.ndarray:
    return np.array([[x, y], [x + side, y], [x + side, y + side], [x, y + side]], dtype=float)


def test_nodes_are_presented_by_reward_and_go_to_the_least_loaded_robot():
    """[S] §4.3: a node is presented round(w / divisor) times per epoch; it goes to the feasible
    robot whose adapted path uses the smallest share of its budget (not the first feasible)."""
    from agents.som import kernels
    from agents.som.planner import _Run
    from agents.som.problem import Node, Problem

    nodes = (
        Node(_square(100, 100), 1.0),
        Node(_square(500, 500), 3.0),
        Node(_square(900, 100), 2.0),
    )
    robots = (Robot(1.0, 2000.0, PathMode.CLOSED), Robot(1.0, 5000.0, PathMode.CLOSED))
    problem = Problem(robots, nodes)
    run = _Run(problem, SOMConfig(seed=0), 1.0, None)
    counts = np.bincount(run.presentations[run.presentations >= 0], minlength=3)
    np.testing.assert_array_equal(counts, [1, 3, 2])
    # Both loops are the same distance from node 0; robot 1 has the larger budget.
    paths = [_square(300, 300, 100), _square(300, 300, 100) + [0.0, 0.5]]
    fixed = [np.zeros(4, bool), np.zeros(4, bool)]
    shares = []
    for i in range(2):
        winner = run.geo.winner(paths[i], True, 0, run.eps)
        args = (paths[i], fixed[i], True, *winner, 1.0, run.cfg.mu)
        shares.append(kernels.adapted_length(*args) / robots[i].budget)
    assert shares[1] < shares[0] <= 1.0  # both feasible; robot 1 is the less loaded
    before = [p.copy() for p in paths]
    assert run.present(0, paths, fixed, 1.0)
    np.testing.assert_array_equal(paths[0], before[0])  # robot 0 did not take it
    assert not np.array_equal(paths[1], before[1])


def test_freeze_epoch_matches_the_paper_and_the_planner():
    # [S] §5.1.1: with sigma0 = 4, delta = 0.002, f(sigma, l > 0) becomes zero at epoch 68.
    assert freeze_epoch(4.0, 0.002) == 67
    problem = random_environment(0, EnvConfig(n_nodes=30))
    cfg = SOMConfig(sigma0=2.0, delta=0.004, seed=0, stop_on_convergence=False, max_epochs=60)
    sigmas = []
    SOMPlanner(cfg).plan(problem, callback=lambda info: sigmas.append(info.sigma))
    first_frozen = next(i for i, s in enumerate(sigmas, 1) if math.exp(-1 / s**2) == 0)
    assert first_frozen == freeze_epoch(2.0, 0.004) + 1
    result = SOMPlanner(SOMConfig(sigma0=2.0, delta=0.004, seed=0)).plan(problem)
    assert result.converged_epoch >= freeze_epoch(2.0, 0.004) + cfg.patience
    with pytest.raises(ValueError, match="delta"):
        freeze_epoch(2.0, 1.5)
