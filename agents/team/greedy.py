"""Greedy nearest-reward baseline for the team world: every step each live robot heads for the
nearest known region (primary part or exploration goal) that no lower-indexed robot has claimed
this step, aiming at the region's nearest point moved ``inset`` m inwards (so the robot stops
inside it). Robots with nothing left to claim stay."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops
from numpy.typing import NDArray

from envs.team.world import TeamWorld

__all__ = ["GreedyTeamAgent"]


@dataclass
class GreedyTeamAgent:
    inset: float = 0.05

    def reset(self) -> None:
        """Stateless; kept for the common agent interface."""

    def act(self, world: TeamWorld) -> dict[int, NDArray[np.float64]]:
        regions = world.regions()
        if not regions:
            return {}
        polys = np.array([shapely.Polygon(r.polygon) for r in regions], dtype=object)
        claimed = np.zeros(len(regions), dtype=bool)
        out = {}
        for i in np.flatnonzero(world.alive):
            pos = world.positions[i]
            dist = shapely.distance(polys, shapely.Point(pos))
            dist[claimed] = np.inf
            k = int(np.argmin(dist))
            if not np.isfinite(dist[k]):
                break
            claimed[k] = True
            inner = polys[k].buffer(-self.inset)
            target_shape = inner if not inner.is_empty else polys[k]
            _, near = shapely.ops.nearest_points(shapely.Point(pos), target_shape)
            target = np.array([near.x, near.y])
            cfg = world.config
            out[int(i)] = np.clip(target, [0.0, 0.0], [cfg.width, cfg.height])
        return out
