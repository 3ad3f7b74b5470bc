"""Team agents on the tiny world: the SOM re-planner (adapt, restart, horizons), the greedy
baseline and the offline full-information reference."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from agents.som import freeze_epoch
from agents.team import PipelineRegionModel
from agents.team.episode import run_episode
from agents.team.greedy import GreedyTeamAgent
from agents.team.planner_agent import SOMTeamAgent, TeamPlannerConfig
from envs.team import TeamExplorationEnv, TeamWorld

FAST = dict(delta=0.02, replan_every=3)


@pytest.mark.parametrize(
    "cfg",
    [
        TeamPlannerConfig(**FAST),
        TeamPlannerConfig(horizon=5.0, **FAST),
        TeamPlannerConfig(adapt=False, **FAST),
        TeamPlannerConfig(full_information=True, **FAST),
    ],
    ids=["adapt", "horizon5", "restart", "offline"],
)
def test_som_agent_plans_within_budgets_and_collects(tiny, cfg):
    env = TeamExplorationEnv(tiny)
    agent = SOMTeamAgent(cfg)
    res = run_episode(env, agent)
    assert max(res.travelled) <= tiny.budget + 1e-9
    assert res.primary > 0 and res.goals > 0
    expected_plans = 1 if cfg.full_information else None
    if expected_plans:
        assert len(agent.records) == 1
    else:
        assert len(agent.records) >= 2
        assert all(r.step % cfg.replan_every == 0 for r in agent.records)
    horizon = cfg.horizon or tiny.budget
    for rec in agent.records:
        for path in rec.paths:
            assert np.sum(np.hypot(*np.diff(path, axis=0).T)) <= horizon + 1e-9


def test_replan_starts_at_the_robots_and_adapts_previous_paths(tiny):
    world = TeamWorld(tiny)
    agent = SOMTeamAgent(TeamPlannerConfig(**FAST))
    for _ in range(3):
        world.step(agent.act(world))
    remaining = agent.remaining_paths(world)
    rec = agent.plan(world)
    for path, pos in zip(rec.paths, world.positions, strict=True):
        assert np.array_equal(path[0], pos)
    assert all(np.array_equal(r[0], p) for r, p in zip(remaining, world.positions, strict=True))


def test_greedy_agent_is_deterministic(tiny):
    a = run_episode(TeamExplorationEnv(tiny), GreedyTeamAgent())
    b = run_episode(TeamExplorationEnv(tiny), GreedyTeamAgent())
    assert a.primary == b.primary and a.goals == b.goals
    assert all(np.array_equal(x, y) for x, y in zip(a.trails, b.trails, strict=True))
    assert a.primary > 0


def test_planner_config_validation():
    with pytest.raises(ValueError, match="horizon"):
        TeamPlannerConfig(horizon=-1.0)
    with pytest.raises(ValueError, match="SOMConfig.delta"):
        TeamPlannerConfig(delta=2.0)
    with pytest.raises(ValueError, match="SOMConfig.delta"):
        TeamPlannerConfig(replan_delta=2.0)
    with pytest.raises(ValueError, match="max_epochs"):
        TeamPlannerConfig(replan_max_epochs=0)


@pytest.mark.parametrize("adapt", [True, False])
@pytest.mark.parametrize(
    "switch", [{"replan_delta": 0.25}, {"replan_max_epochs": 3}], ids=["delta", "max_epochs"]
)
def test_replan_switches_apply_to_re_plans_only(tiny, adapt, switch):
    """delta = 0.25 stops a SOM run after at most ceil(1 / 0.25) - 1 = 3 epochs, as the cap
    does; the first plan runs as before."""
    agent = SOMTeamAgent(TeamPlannerConfig(adapt=adapt, **switch, **FAST))
    run_episode(TeamExplorationEnv(tiny), agent)
    first, *later = agent.records
    assert later and all(r.epochs <= 3 for r in later)
    assert first.epochs > 3


@pytest.mark.slow
def test_pipeline_region_model_on_the_tiny_world(tiny):
    model = PipelineRegionModel(seed=0)
    cfg = replace(tiny, region_model="pipeline", budget=25.0)
    world = TeamWorld(cfg, model)
    assert len(world.truth) >= 5  # 5 parts per object found (4 beams see few points)
    # Served from the per-object cache after a partial view, and computed afresh: the same.
    pts = world.layout.cloud.points
    model.regions(pts[: len(pts) // 2])
    again = model.regions(pts)
    fresh = PipelineRegionModel(seed=0).regions(pts)
    assert [r.reward for r in again] == [r.reward for r in fresh] == [r.reward for r in world.truth]
    assert all(np.array_equal(a.polygon, b.polygon) for a, b in zip(again, fresh, strict=True))
    res = run_episode(TeamExplorationEnv(cfg, model), SOMTeamAgent(TeamPlannerConfig(**FAST)))
    assert res.primary > 0


def test_fast_replan_preset_caps_re_plans_at_their_freeze_epoch(tiny):
    cfg = TeamPlannerConfig.fast_replan(replan_every=3)
    assert cfg.replan_delta == 0.004 and cfg.replan_max_epochs == freeze_epoch(2.0, 0.004) == 43
    assert TeamPlannerConfig.fast_replan(sigma0=1.0).replan_max_epochs == freeze_epoch(1.0, 0.004)
    with pytest.raises(TypeError, match="replan_max_epochs"):
        TeamPlannerConfig.fast_replan(replan_max_epochs=10)
    agent = SOMTeamAgent(cfg)
    res = run_episode(TeamExplorationEnv(tiny), agent)
    first, *later = agent.records
    assert later and all(r.epochs <= 43 for r in later)
    assert res.primary > 0
