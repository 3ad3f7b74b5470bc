"""The one-call team presentation (agents.som.present_kernel) against the per-robot Python loop
it replaces: the same plans, bit for bit, over Hypothesis problems of every path mode and
credit rule, from scratch and re-planning."""

from __future__ import annotations

from unittest import mock

import numpy as np
from hypothesis import HealthCheck, given, settings

import agents.som.planner as planner_module
from agents.som.planner import SOMConfig, SOMPlanner
from tests.som.strategies import problems

FAST = SOMConfig(delta=0.04, sigma0=2.0)


class _NotCompiled:
    """Stands in for NumbaGeometry in the planner's type test, so it takes the Python loop."""


def _both(run):
    fused = run()
    with (
        mock.patch.object(planner_module, "NumbaGeometry", _NotCompiled),
        mock.patch.object(planner_module, "best_adaptation", side_effect=AssertionError),
    ):
        loop = run()
    return fused, loop


def _same(a, b) -> bool:
    return (
        a.epochs == b.epochs
        and a.best_history == b.best_history
        and a.reward_history == b.reward_history
        and len(a.plan.paths) == len(b.plan.paths)
        and all(np.array_equal(p, q) for p, q in zip(a.plan.paths, b.plan.paths, strict=True))
    )


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(), problems())
def test_fused_presentation_gives_the_python_loops_plans(first, second):
    fused, loop = _both(lambda: SOMPlanner(FAST).plan(first))
    assert _same(fused, loop)
    target = second.with_robots((second.robots + first.robots)[: first.n_robots])
    previous = fused.plan
    fused, loop = _both(lambda: SOMPlanner(FAST).replan(target, previous, 0.5))
    assert _same(fused, loop)
