"""Gymnasium single-agent view of :class:`envs.team.env.TeamExplorationEnv` for a centralised
planner: one joint action for the whole team.

Action: (R, 2) waypoints, row i for robot i (rows of robots without budget are ignored, since
a joint action always has every row). Observation: ``poses`` (R, 3) x, y, remaining budget
per robot plus the shared arrays of :mod:`envs.team.spaces`. Reward: the team's reward of the
step. Terminated when every budget is spent; truncated after ``config.steps_limit`` steps.
``render_mode="rgb_array"`` renders as :class:`envs.team.env.TeamExplorationEnv` does.
Registered as ``ManySensor/TeamExploration-v0``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs.team.config import TeamConfig
from envs.team.env import TeamExplorationEnv
from envs.team.regions import RegionModel
from envs.team.spaces import pose_space, shared_spaces

__all__ = ["CentralisedTeamEnv"]


class CentralisedTeamEnv(gym.Env):
    metadata = {k: TeamExplorationEnv.metadata[k] for k in ("render_modes", "render_fps")}

    def __init__(
        self,
        config: TeamConfig | None = None,
        region_model: RegionModel | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.team = TeamExplorationEnv(config, region_model, render_mode)
        self.render_mode = render_mode
        self.world = self.team.world
        cfg = self.team.config
        n = cfg.n_robots
        self.action_space = spaces.Box(
            np.zeros((n, 2), np.float32),
            np.tile(np.array([cfg.width, cfg.height], np.float32), (n, 1)),
        )
        self.observation_space = spaces.Dict(
            {"poses": pose_space(self.world, n), **shared_spaces(self.world)}
        )

    def _obs(self, per_agent: dict[str, dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        # Every live agent gets the same shared arrays; the step's observations cover the agents
        # live before it, so there is always one.
        shared = next(iter(per_agent.values()))
        arrays = {k: shared[k] for k in ("regions", "region_info", "explored")}
        return {"poses": self.team.poses(), **arrays}

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        obs, infos = self.team.reset(seed=seed, options=options)
        return self._obs(obs), next(iter(infos.values()))

    def render(self) -> np.ndarray | None:
        return self.team.render()

    def step(self, action: np.ndarray):
        act = np.asarray(action, dtype=np.float64)
        n = self.team.config.n_robots
        if act.shape != (n, 2):
            raise ValueError(f"joint action must have shape ({n}, 2), got {act.shape}")
        live = {a: act[self.team.agent_index(a)] for a in self.team.agents}
        obs, rews, terms, truncs, infos = self.team.step(live)
        info = next(iter(infos.values()))
        terminated = all(terms.values())
        truncated = not terminated and any(truncs.values())
        return self._obs(obs), float(sum(rews.values())), terminated, truncated, info
