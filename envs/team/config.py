"""Parameters of the multi-robot exploration environment ([S] §7.1), validated on construction.

Units: metres. World frame: x east, y north, z up; the world is ``[0, width] x [0, height]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["DENSITIES", "ScenePlacement", "TeamConfig"]

# Spacing (m) of the exploration goal grid per density; [S] gives no numbers: 5 m puts about 280
# goals on the 140 x 50 m world (Fig. 12 shows 330), 7 m about 140 and 10 m about 70.
DENSITIES = {"low": 10.0, "medium": 7.0, "high": 5.0}


@dataclass(frozen=True)
class ScenePlacement:
    """An outdoor scene (shipped name or ``.json`` path) with its lower-left corner at
    ``offset`` (x, y) in the team world."""

    scene: str
    offset: tuple[float, float]

    def __post_init__(self) -> None:
        if not isinstance(self.scene, str) or not self.scene:
            raise ValueError(f"ScenePlacement.scene must be a non-empty string, got {self.scene!r}")
        off = tuple(float(v) for v in self.offset)
        if len(off) != 2 or not all(math.isfinite(v) for v in off):
            raise ValueError(f"ScenePlacement.offset must be a finite (x, y), got {self.offset!r}")
        object.__setattr__(self, "offset", off)


# [S] §7.1: the medium-, low- and high-clutter scenes side by side, left to right, in 140 x 50 m.
DEFAULT_LAYOUT = (
    ScenePlacement("outdoor_medium", (5.0, 5.0)),
    ScenePlacement("outdoor_low", (50.0, 5.0)),
    ScenePlacement("outdoor_high", (95.0, 5.0)),
)
# Five starts in a column at the left edge, between the world's edge and the first scene.
DEFAULT_STARTS = ((2.0, 17.0), (2.0, 21.0), (2.0, 25.0), (2.0, 29.0), (2.0, 33.0))


@dataclass(frozen=True)
class TeamConfig:
    """The team world and its sensors.

    layout: scenes placed in the world; width, height: world size (m).
    starts: fixed start (x, y) of each robot (one robot per start).
    budget: travel budget per robot (m); step: the longest move per step (m), one observation
        after every move; max_steps: truncation (``None``: 2 * budget / step).
    long_range: range (m) of the lidar that reveals points (within range and line of sight);
        sensor_height: its height above the ground (m).
    close_range: range (m) of the close sensor; an object part is observed when a robot stops
        inside its viewpoint region (whose outer radius is this range).
    density: exploration goal grid, one of :data:`DENSITIES` or ``"none"`` (no goals);
        exploration_reward: reward of one goal; goal_vertices: vertices of its circular region.
    map_cell: cell (m) of the explored raster in observations (a cell is explored when its
        centre lies within ``long_range`` of an observation).
    perception_interval: steps between recomputations of the known viewpoint regions.
    max_regions, max_vertices: padding of the region arrays in observations.
    survey_beams, survey_azimuth_step: lidar that precomputes each scene's point cloud along its
        survey path (the long-range sensor then reveals those points); ground_spacing: grid (m)
        of the ground points added for the perception's ground fit.
    region_model: name of a registered :class:`envs.team.regions.RegionModel`.
    seed: seeds the precomputed clouds' noise and the perception.
    """

    layout: tuple[ScenePlacement, ...] = DEFAULT_LAYOUT
    width: float = 140.0
    height: float = 50.0
    starts: tuple[tuple[float, float], ...] = DEFAULT_STARTS
    budget: float = 100.0
    step: float = 1.0
    max_steps: int | None = None
    long_range: float = 15.0
    sensor_height: float = 1.0
    close_range: float = 4.0
    density: str = "medium"
    exploration_reward: float = 1.0
    goal_vertices: int = 12
    map_cell: float = 2.0
    perception_interval: int = 15
    max_regions: int = 512
    max_vertices: int = 16
    survey_beams: int = 16
    survey_azimuth_step: float = 0.4
    ground_spacing: float = 0.3
    region_model: str = "pipeline"
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "layout", tuple(self.layout))
        object.__setattr__(self, "starts", tuple(tuple(float(v) for v in s) for s in self.starts))
        positive = (
            "width",
            "height",
            "budget",
            "step",
            "long_range",
            "close_range",
            "map_cell",
            "survey_azimuth_step",
            "ground_spacing",
            "exploration_reward",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"TeamConfig.{name} must be finite and > 0, got {value!r}")
        if not self.layout or not all(isinstance(p, ScenePlacement) for p in self.layout):
            raise ValueError("TeamConfig.layout must be a non-empty tuple of ScenePlacement")
        if not self.starts:
            raise ValueError("TeamConfig.starts must hold at least one (x, y) start")
        for i, (x, y) in enumerate(self.starts):
            if not (0 <= x <= self.width and 0 <= y <= self.height):
                raise ValueError(
                    f"TeamConfig.starts[{i}] = {(x, y)} lies outside the world "
                    f"[0, {self.width}] x [0, {self.height}]"
                )
        allowed = {*DENSITIES, "none"}
        if self.density not in allowed:
            raise ValueError(
                f"TeamConfig.density must be one of {sorted(allowed)}, got {self.density!r}"
            )
        ints = {
            "goal_vertices": 3,
            "perception_interval": 1,
            "max_regions": 1,
            "max_vertices": 3,
            "survey_beams": 1,
        }
        for name, low in ints.items():
            value = getattr(self, name)
            if not isinstance(value, int) or value < low:
                raise ValueError(f"TeamConfig.{name} must be an integer >= {low}, got {value!r}")
        if self.goal_vertices > self.max_vertices:
            raise ValueError(
                f"TeamConfig.goal_vertices ({self.goal_vertices}) must be <= max_vertices "
                f"({self.max_vertices})"
            )
        if self.max_steps is not None and (
            not isinstance(self.max_steps, int) or self.max_steps < 1
        ):
            raise ValueError(
                f"TeamConfig.max_steps must be None or an integer >= 1, got {self.max_steps!r}"
            )
        if self.close_range > self.long_range:
            raise ValueError(
                f"TeamConfig.close_range ({self.close_range}) must be <= long_range "
                f"({self.long_range})"
            )
        if not math.isfinite(self.sensor_height):
            raise ValueError(f"TeamConfig.sensor_height must be finite, got {self.sensor_height!r}")

    @property
    def n_robots(self) -> int:
        return len(self.starts)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (0.0, 0.0, self.width, self.height)

    @property
    def steps_limit(self) -> int:
        """Steps after which the episode is truncated."""
        if self.max_steps is not None:
            return self.max_steps
        return 2 * math.ceil(self.budget / self.step)
