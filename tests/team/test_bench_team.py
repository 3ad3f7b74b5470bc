"""The re-plan benchmark times exactly the re-plans the agent makes."""

from __future__ import annotations

import numpy as np

from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.team import TeamWorld
from experiments.bench.bench_team import replan_states, time_state


def test_kept_states_reproduce_the_agents_own_re_plans(tiny):
    cfg = TeamPlannerConfig(delta=0.02, replan_every=3)
    agent = SOMTeamAgent(cfg)
    states = replan_states(TeamWorld(tiny), agent, 10)
    assert [s[0] for s in states] == [3, 6, 9] and [s[1] for s in states] == [1, 2, 3]
    by_step = {r.step: r for r in agent.records}
    for step, k, problem, previous in states:
        again = agent.som_planner(False, k).replan(problem, previous, cfg.sigma0)
        record = by_step[step]
        assert again.plan.reward == record.reward and again.epochs == record.epochs
        assert all(
            np.array_equal(a, b) for a, b in zip(again.plan.paths, record.paths, strict=True)
        )


def test_time_state_runs_the_three_re_plans(tiny):
    agent = SOMTeamAgent(TeamPlannerConfig(delta=0.02, replan_every=3))
    _, k, problem, previous = replan_states(TeamWorld(tiny), agent, 4)[0]
    res = time_state(problem, previous, k, 0, 2)
    assert set(res) == {"restart", "adapt", "fast"} and all(len(v) == 2 for v in res.values())
    assert all(r.epochs <= 43 for r in res["fast"])
    assert all(r.plan.is_feasible(problem) for v in res.values() for r in v)
