"""Observation arrays of the team world: fixed-size, padded, float32.

Shared by every robot's observation and by the centralised wrapper:

* ``regions`` (max_regions, max_vertices, 2): polygon vertices (m); a polygon with fewer
  vertices repeats its last one; unused rows are zero.
* ``region_info`` (max_regions, 3): reward, kind (0 primary, 1 exploration goal), valid (0/1).
* ``explored`` (ny, nx): 1 where the raster cell is explored (row 0 at y = 0).

Regions beyond ``max_regions`` are left out, the lowest rewards first (``overflow`` counts them).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from envs.team.world import TeamWorld

__all__ = ["pose_space", "region_arrays", "shared_spaces"]


def pose_space(world: TeamWorld, n: int) -> spaces.Box:
    """(n, 3) rows of x, y (m) and remaining budget (m)."""
    cfg = world.config
    low = np.tile(np.array([0.0, 0.0, 0.0], dtype=np.float32), (n, 1))
    high = np.tile(np.array([cfg.width, cfg.height, cfg.budget], dtype=np.float32), (n, 1))
    return spaces.Box(low, high, dtype=np.float32)


def shared_spaces(world: TeamWorld) -> dict[str, spaces.Box]:
    cfg = world.config
    big = float(max(cfg.width, cfg.height) + 2 * cfg.long_range)
    top = float(max(cfg.exploration_reward, 1e6))
    return {
        "regions": spaces.Box(-big, big, (cfg.max_regions, cfg.max_vertices, 2), np.float32),
        "region_info": spaces.Box(
            np.zeros((cfg.max_regions, 3), np.float32),
            np.tile(np.array([top, 1.0, 1.0], np.float32), (cfg.max_regions, 1)),
            dtype=np.float32,
        ),
        "explored": spaces.Box(0.0, 1.0, world.map_shape, np.float32),
    }


def region_arrays(world: TeamWorld) -> tuple[dict[str, NDArray[np.float32]], int]:
    """The shared observation arrays and the number of regions left out."""
    cfg = world.config
    regions = world.regions()
    order = sorted(range(len(regions)), key=lambda k: -regions[k].reward)[: cfg.max_regions]
    verts = np.zeros((cfg.max_regions, cfg.max_vertices, 2), np.float32)
    info = np.zeros((cfg.max_regions, 3), np.float32)
    for row, k in enumerate(sorted(order)):
        poly = regions[k].polygon[: cfg.max_vertices]
        verts[row, : len(poly)] = poly
        verts[row, len(poly) :] = poly[-1]
        info[row] = (regions[k].reward, regions[k].kind, 1.0)
    arrays = {
        "regions": verts,
        "region_info": info,
        "explored": world.explored_map().astype(np.float32),
    }
    return arrays, len(regions) - len(order)
