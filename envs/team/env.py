"""``TeamExploration``: the online multi-robot exploration and active perception world of [S] §7
as a PettingZoo parallel environment, one agent per robot (``robot_0`` ...).

Action of each agent: its next waypoint (x, y) in world metres (a Box over the world); the robot
moves towards it by at most ``step`` m (and its remaining budget), then observes.
Observation of each agent (a Dict of float32 Boxes): ``self`` (3,) own x, y and remaining
budget; ``others`` (R - 1, 3) the other robots' rows in index order; and the shared arrays of
:mod:`envs.team.spaces` (the team's known regions with rewards, the explored raster).
Reward: the weighted parts and exploration goals the agent observed first this step.
An agent terminates when its budget is spent; all are truncated after ``config.steps_limit``
steps. Actions that are not two finite numbers, lie outside the world, or come from an agent
that is not live raise ``ValueError``. ``infos[agent]`` holds the team totals so far.
``render_mode="rgb_array"``: :meth:`render` returns an (H, W, 3) uint8 picture of the world
(:func:`envs.team.render.render_rgb`, like [S] Fig. 12); there is no ``"human"`` window.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from envs.team.config import TeamConfig
from envs.team.regions import RegionModel
from envs.team.spaces import pose_space, region_arrays, shared_spaces
from envs.team.world import TeamWorld

__all__ = ["TeamExplorationEnv"]


class TeamExplorationEnv(ParallelEnv):
    metadata = {"name": "team_exploration_v0", "render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        config: TeamConfig | None = None,
        region_model: RegionModel | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.config = config or TeamConfig()
        self.world = TeamWorld(self.config, region_model)
        n = self.config.n_robots
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        cfg = self.config
        box = spaces.Box(np.zeros(2, np.float32), np.array([cfg.width, cfg.height], np.float32))
        shared = shared_spaces(self.world)
        obs = spaces.Dict(
            {"self": pose_space(self.world, 1), "others": pose_space(self.world, n - 1), **shared}
        )
        self._action_spaces = {a: box for a in self.possible_agents}
        self._observation_spaces = {a: obs for a in self.possible_agents}
        self.overflow = 0

    def agent_index(self, agent: str) -> int:
        """Robot index of ``agent``."""
        return self._index[agent]

    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_spaces[agent]

    # -- observations ----------------------------------------------------------------------

    def poses(self) -> np.ndarray:
        """(R, 3) float32 rows x, y, remaining budget."""
        w = self.world
        return np.column_stack([w.positions, w.budgets]).astype(np.float32)

    def _observations(self) -> dict[str, dict[str, np.ndarray]]:
        shared, self.overflow = region_arrays(self.world)
        poses = self.poses()
        out = {}
        for agent in self.agents:
            i = self._index[agent]
            out[agent] = {"self": poses[i : i + 1], "others": np.delete(poses, i, axis=0), **shared}
        return out

    def _infos(self) -> dict[str, dict[str, Any]]:
        w = self.world
        info = {
            "primary_reward": w.primary_reward,
            "exploration_reward": w.exploration_reward,
            "steps": w.steps,
            "regions_left_out": self.overflow,
        }
        return {a: dict(info) for a in self.agents}

    # -- API -------------------------------------------------------------------------------

    def reset(
        self, seed: int | None = None, options: dict | None = None
    ) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, dict[str, Any]]]:
        # The world is deterministic given its config (whose seed fixed the cloud noise and the
        # perception), so ``seed`` has nothing left to draw.
        self.world.reset()
        self.agents = list(self.possible_agents)
        obs = self._observations()
        return obs, self._infos()

    def render(self) -> np.ndarray | None:
        """(H, W, 3) uint8 picture in ``"rgb_array"`` mode, else ``None``."""
        if self.render_mode != "rgb_array":
            return None
        from envs.team.render import render_rgb  # matplotlib only when rendering

        return render_rgb(self.world)

    def step(self, actions: dict[str, Any]):
        for agent in actions:
            if agent not in self._index:
                raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
            if agent not in self.agents:
                raise ValueError(f"agent {agent!r} is done (no budget left) and cannot act")
        rewards = self.world.step({self._index[a]: act for a, act in actions.items()})
        alive = self.world.alive
        truncated = self.world.steps >= self.config.steps_limit
        terms = {a: not bool(alive[self._index[a]]) for a in self.agents}
        truncs = {a: truncated for a in self.agents}
        rews = {a: float(rewards[self._index[a]]) for a in self.agents}
        obs = self._observations()
        infos = self._infos()
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        return obs, rews, terms, truncs, infos
