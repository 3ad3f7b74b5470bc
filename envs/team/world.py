"""State and dynamics of the team world ([S] §7.1), independent of any agent API.

Each step every live robot moves straight towards its waypoint by at most ``step`` m and at most
its remaining budget, then observes: the long-range sensor reveals points
(:class:`envs.team.sensing.LongRangeSensor`) and explores the raster cells and exploration goals
within ``long_range``; the close-range sensor observes every ground-truth part whose viewpoint
region contains the robot's position. A robot whose waypoint is its position stays and observes
nothing new. Rewards per robot and step: the summed rewards of the parts it observed first plus
``exploration_reward`` per goal it explored first (within a step, a lower robot index comes
first). Nothing is rewarded twice. Known primary regions (what the perception makes of the
revealed points, minus the regions some observation already lies in) are recomputed at reset
and every ``perception_interval`` steps.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from envs.team.config import DENSITIES, TeamConfig
from envs.team.layout import Layout, build_layout
from envs.team.regions import (
    EXPLORATION,
    Region,
    RegionModel,
    circle_polygon,
    goal_grid,
    make_region_model,
)
from envs.team.sensing import LongRangeSensor

__all__ = ["TeamWorld"]

_ALIVE = 1e-9  # a robot with at most this budget (m) left is dead


def _shapes(regions: tuple[Region, ...] | list[Region]) -> NDArray[np.object_]:
    """Shapely polygons (P,) of regions of any vertex counts."""
    return np.array([shapely.Polygon(r.polygon) for r in regions] or [], dtype=object)


def _contains(polygons: NDArray[np.object_], xy: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(P, Q) bool: does polygon p contain point q (boundary included)?"""
    if len(polygons) == 0 or len(xy) == 0:
        return np.zeros((len(polygons), len(xy)), dtype=bool)
    return shapely.intersects_xy(polygons[:, None], xy[None, :, 0], xy[None, :, 1])


class TeamWorld:
    """The world of ``config`` with the regions of ``region_model`` (default: the registered
    ``config.region_model``). Call :meth:`reset` before :meth:`step`."""

    def __init__(self, config: TeamConfig, region_model: RegionModel | None = None) -> None:
        self.config = config
        self.model = region_model or make_region_model(config.region_model, config.seed)
        self.layout: Layout = build_layout(config)
        self.sensor = LongRangeSensor(
            self.layout.mesh, self.layout.cloud.points, config.long_range, config.sensor_height
        )
        self.truth: tuple[Region, ...] = tuple(self.model.regions(self.layout.cloud.points))
        if not self.truth:
            raise ValueError("the region model found no object parts in the whole world")
        self._truth_polys = _shapes(self.truth)
        self.truth_rewards = np.array([r.reward for r in self.truth])
        spacing = DENSITIES.get(config.density)
        self.goals = (
            goal_grid(config.width, config.height, spacing) if spacing else np.zeros((0, 2))
        )
        self._goal_regions = [self._goal_region(g) for g in range(len(self.goals))]
        nx = int(np.ceil(config.width / config.map_cell))
        ny = int(np.ceil(config.height / config.map_cell))
        cx = (np.arange(nx) + 0.5) * config.map_cell
        cy = (np.arange(ny) + 0.5) * config.map_cell
        self.map_shape = (ny, nx)
        self._cells = np.stack(np.meshgrid(cx, cy, indexing="xy"), axis=-1).reshape(-1, 2)
        self.reset()

    # -- state -----------------------------------------------------------------------------

    def reset(self) -> None:
        cfg = self.config
        self.positions = np.array(cfg.starts, dtype=np.float64)
        self.budgets = np.full(cfg.n_robots, float(cfg.budget))
        self.steps = 0
        self.revealed = np.zeros(len(self.layout.cloud), dtype=bool)
        self.explored = np.zeros(len(self._cells), dtype=bool)
        self.goal_explored = np.zeros(len(self.goals), dtype=bool)
        self.truth_observed = np.zeros(len(self.truth), dtype=bool)
        self.observations: list[NDArray[np.float64]] = [self.positions.copy()]
        self.trails = [[p.copy()] for p in self.positions]
        self.primary_reward = 0.0
        self.exploration_reward = 0.0
        self.known: list[Region] = []
        self._known_polys = _shapes([])
        for i in range(cfg.n_robots):
            self._observe(i)
        self.primary_reward = float(self.truth_rewards[self.truth_observed].sum())
        self.exploration_reward = float(self.goal_explored.sum() * cfg.exploration_reward)
        self.update_regions()

    @property
    def alive(self) -> NDArray[np.bool_]:
        return self.budgets > _ALIVE

    @property
    def done(self) -> bool:
        return not self.alive.any() or self.steps >= self.config.steps_limit

    def explored_map(self) -> NDArray[np.bool_]:
        """(ny, nx) raster of explored cells, row 0 at y = 0."""
        return self.explored.reshape(self.map_shape)

    def observation_points(self) -> NDArray[np.float64]:
        """Every position (K, 2) an observation was made from."""
        return np.concatenate(self.observations)

    # -- regions ---------------------------------------------------------------------------

    def update_regions(self) -> None:
        """Recompute the known primary regions from the revealed points."""
        pts = self.layout.cloud.points[self.revealed]
        found = tuple(self.model.regions(pts)) if len(pts) else ()
        polys = _shapes(found)
        seen = _contains(polys, self.observation_points()).any(axis=1)
        self.known = [r for r, s in zip(found, seen, strict=True) if not s]
        self._known_polys = polys[~seen]

    def _goal_region(self, g: int) -> Region:
        """Goal g's circular region (radius ``close_range``), built once: its polygon is
        read-only, since every observation and plan shares it."""
        cfg = self.config
        poly = circle_polygon(self.goals[g], cfg.close_range, cfg.goal_vertices)
        poly.flags.writeable = False
        return Region(poly, cfg.exploration_reward, EXPLORATION, g)

    def exploration_regions(self) -> list[Region]:
        """Circular regions (radius ``close_range``) of the goals not yet explored."""
        return [self._goal_regions[g] for g in np.flatnonzero(~self.goal_explored)]

    def regions(self) -> list[Region]:
        """The team's known regions: primary ones, then exploration goals."""
        return [*self.known, *self.exploration_regions()]

    # -- dynamics --------------------------------------------------------------------------

    def _observe(self, i: int) -> tuple[float, float]:
        """Observe from robot i's position; returns (primary, exploration) reward gained."""
        cfg = self.config
        p = self.positions[i]
        self.revealed[self.sensor.visible(p, ~self.revealed)] = True
        r2 = cfg.long_range**2
        self.explored |= np.sum((self._cells - p) ** 2, axis=1) <= r2
        new_goals = ~self.goal_explored & (np.sum((self.goals - p) ** 2, axis=1) <= r2)
        self.goal_explored |= new_goals
        hit = _contains(self._truth_polys, p[None])[:, 0] & ~self.truth_observed
        self.truth_observed |= hit
        if self.known:
            keep = ~_contains(self._known_polys, p[None])[:, 0]
            self.known = [r for r, k in zip(self.known, keep, strict=True) if k]
            self._known_polys = self._known_polys[keep]
        return float(self.truth_rewards[hit].sum()), float(new_goals.sum() * cfg.exploration_reward)

    def check_waypoint(self, i: int, waypoint: NDArray[np.float64]) -> NDArray[np.float64]:
        """Robot i's waypoint as a float (2,) array; ``ValueError`` naming the robot when it is
        not two finite numbers inside the world or the robot is dead."""
        w = np.asarray(waypoint, dtype=np.float64)
        if w.shape != (2,) or not np.all(np.isfinite(w)):
            raise ValueError(
                f"robot {i}: waypoint must be two finite numbers (x, y), got {waypoint!r}"
            )
        cfg = self.config
        if not (0 <= w[0] <= cfg.width and 0 <= w[1] <= cfg.height):
            raise ValueError(
                f"robot {i}: waypoint ({w[0]:g}, {w[1]:g}) lies outside the world "
                f"[0, {cfg.width}] x [0, {cfg.height}]"
            )
        if not self.alive[i]:
            raise ValueError(f"robot {i} has no budget left (dead) and cannot act")
        return w

    def step(self, waypoints: dict[int, NDArray[np.float64]]) -> NDArray[np.float64]:
        """Move robots ``{index: waypoint (2,)}`` (robots left out stay) and observe; returns
        each robot's reward (R,). Every waypoint is checked before anything moves."""
        if self.done:
            raise RuntimeError("the episode is over; call reset()")
        checked = {i: self.check_waypoint(i, w) for i, w in sorted(waypoints.items())}
        rewards = np.zeros(self.config.n_robots)
        moved = []
        for i, w in checked.items():
            delta = w - self.positions[i]
            dist = float(np.hypot(*delta))
            move = min(dist, self.config.step, self.budgets[i])
            if move <= 0:
                continue
            self.positions[i] = self.positions[i] + delta * (move / dist)
            # Budgets never go negative, even when round-off makes move exceed it by an ulp.
            self.budgets[i] = max(0.0, self.budgets[i] - move)
            moved.append(i)
        for i in moved:
            primary, explo = self._observe(i)
            rewards[i] = primary + explo
            self.primary_reward += primary
            self.exploration_reward += explo
            self.trails[i].append(self.positions[i].copy())
        if moved:
            self.observations.append(self.positions[moved].copy())
        self.steps += 1
        if self.steps % self.config.perception_interval == 0:
            self.update_regions()
        return rewards
