"""Run one episode of the team world with a team agent through the PettingZoo API."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from envs.team.env import TeamExplorationEnv
from envs.team.world import TeamWorld

__all__ = ["EpisodeResult", "TeamAgent", "run_episode"]


class TeamAgent(Protocol):
    def reset(self) -> None: ...

    def act(self, world: TeamWorld) -> dict[int, NDArray[np.float64]]: ...


@dataclass(frozen=True)
class EpisodeResult:
    """Totals of one episode: weighted primary parts observed (``primary``, of
    ``primary_total``), exploration goals explored, the summed env reward, steps, the robots'
    executed trails (R arrays (T, 2)), the travelled distance per robot (m) and, for planning
    agents, each plan's wall time (s) and epochs."""

    primary: float
    primary_total: float
    goals: int
    goals_total: int
    reward: float
    steps: int
    trails: tuple[NDArray[np.float64], ...]
    travelled: tuple[float, ...]
    plan_times: tuple[float, ...]
    plan_epochs: tuple[int, ...]


def run_episode(
    env: TeamExplorationEnv,
    agent: TeamAgent,
    on_step: Callable[[TeamWorld, TeamAgent], None] | None = None,
) -> EpisodeResult:
    """Reset ``env`` and ``agent`` and step until every agent is done or no robot has moved for
    ``perception_interval + 1`` steps (time enough for a perception update and a re-plan on
    it; after that nothing changes any more). ``on_step(world, agent)`` runs after each agent
    decision (before the step it asks for) and once at the end."""
    env.reset()
    agent.reset()
    world = env.world
    total = 0.0
    idle = 0
    while env.agents:
        moves = agent.act(world)
        if on_step:
            on_step(world, agent)
        idle = 0 if moves else idle + 1
        if idle > env.config.perception_interval:
            break
        actions = {f"robot_{i}": w for i, w in moves.items()}
        _, rewards, _, _, _ = env.step(actions)
        total += sum(rewards.values())
    if on_step:
        on_step(world, agent)
    records = getattr(agent, "records", [])
    return EpisodeResult(
        primary=world.primary_reward,
        primary_total=float(world.truth_rewards.sum()),
        goals=int(world.goal_explored.sum()),
        goals_total=len(world.goals),
        reward=total,
        steps=world.steps,
        trails=tuple(np.array(t) for t in world.trails),
        travelled=tuple(float(world.config.budget - b) for b in world.budgets),
        plan_times=tuple(r.wall_time for r in records),
        plan_epochs=tuple(r.epochs for r in records),
    )
