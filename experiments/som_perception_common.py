"""Shared set-up of the point-cloud active perception experiments ([S] §6): the shipped outdoor
scenes observed by the lidar along their survey paths and perceived into SOM problems, the four
[S] Fig. 10 team scenarios, and the search for a just-sufficient budget."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from agents.som import Problem, Robot, SOMConfig, SOMPlanner
from agents.som.io import problem_to_dict
from agents.som.perception import Perception, PerceptionConfig, perceive
from envs.lidar import LidarConfig, SpinningLidar
from envs.outdoor import OutdoorScene, load_outdoor_scene
from envs.point_cloud import PointCloud

CLUTTER_SCENES = {"low": "outdoor_low", "medium": "outdoor_medium", "high": "outdoor_high"}


def lidar_config(quick: bool) -> LidarConfig:
    """32 beams (a VLP-32-like sensor); 16 beams with ``quick`` (a VLP-16)."""
    return LidarConfig(beams=16 if quick else 32)


def survey_cloud(scene: OutdoorScene, lidar: LidarConfig, seed: int = 0) -> PointCloud:
    """The fused lidar cloud of the scene's survey path ([S] Fig. 7)."""
    mesh, labels = scene.mesh()
    return SpinningLidar(mesh, labels, lidar).survey(scene.survey, seed, progress=True)


@dataclass(frozen=True)
class PerceivedScene:
    scene: OutdoorScene
    cloud: PointCloud
    perception: Perception


def perceive_scene(clutter: str, quick: bool, seed: int = 0) -> PerceivedScene:
    """Scan and perceive the shipped scene of a clutter level (``low``, ``medium``, ``high``)."""
    if clutter not in CLUTTER_SCENES:
        raise ValueError(f"clutter must be one of {sorted(CLUTTER_SCENES)}, got {clutter!r}")
    scene = load_outdoor_scene(CLUTTER_SCENES[clutter])
    cloud = survey_cloud(scene, lidar_config(quick), seed)
    per = perceive(cloud.points, PerceptionConfig(seed=seed))
    if per.n_objects != len(scene.objects):
        print(
            f"warning: perception found {per.n_objects} objects in {scene.name}, the scene has "
            f"{len(scene.objects)}"
        )
    return PerceivedScene(scene, cloud, per)


@dataclass(frozen=True)
class Scenario:
    """One [S] Fig. 10 scenario: clutter level, robot speeds and budget multipliers; robot i
    gets ``budget * budget_scale[i]`` seconds (``budget`` None: the just-sufficient budget)."""

    key: str
    title: str
    clutter: str
    speeds: tuple[float, ...]
    budget_scale: tuple[float, ...]
    budget: float | None

    def robots(self, budget: float) -> tuple[Robot, ...]:
        return tuple(
            Robot(s, budget * k) for s, k in zip(self.speeds, self.budget_scale, strict=True)
        )


# Budgets (s at the given speeds, m at speed 1) are not given by [S]; these are fixed choices
# under which the best plans cannot observe every part (scenarios a-c), see RESULTS.md.
SCENARIOS = (
    Scenario("a", "1 robot, low clutter", "low", (1.0,), (1.0,), 100.0),
    Scenario(
        "b", "2 robots, medium clutter, one with 2x budget", "medium", (1.0, 1.0), (1.0, 2.0), 45.0
    ),
    Scenario(
        "c", "3 robots, high clutter, speeds 2 / 1.5 / 1", "high", (2.0, 1.5, 1.0), (1.0,) * 3, 35.0
    ),
    Scenario(
        "d",
        "5 robots, high clutter, just enough budget for full coverage",
        "high",
        (1.0,) * 5,
        (1.0,) * 5,
        None,
    ),
)


def full_coverage_budget(
    problem_for: Callable[[float], Problem],
    seeds: tuple[int, ...],
    start: float,
    config: Callable[[int], SOMConfig],
    refinements: int = 4,
    growth: float = 1.15,
) -> float:
    """Smallest budget (to a factor ``growth ** (1 / 2 ** refinements)``) at which some SOM run
    with one of ``seeds`` observes every node: grow from ``start`` by ``growth`` until one
    does, then bisect (geometric mean) ``refinements`` times."""

    def covers(budget: float) -> bool:
        prob = problem_for(budget)
        total = prob.total_reward
        return any(SOMPlanner(config(s)).plan(prob).plan.reward >= total for s in seeds)

    high = start
    for _ in range(60):
        if covers(high):
            break
        high *= growth
    else:
        raise RuntimeError(f"no budget up to {high:g} gave full coverage")
    low = high / growth
    for _ in range(refinements):
        mid = float(np.sqrt(low * high))
        low, high = (low, mid) if covers(mid) else (mid, high)
    return high


def problem_data(problem: Problem) -> dict:
    """The problem as JSON data (what a problem file holds), to ship inside a task."""
    return json.loads(json.dumps(problem_to_dict(problem)))
