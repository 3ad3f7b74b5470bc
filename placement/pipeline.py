"""Build the placement pipeline from a configuration: candidates, symmetry, tasks, model, problem.

:func:`build` is what the command line, the experiments and the tests share, so every caller
optimises exactly the same problem for the same configuration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.design import Design, SensorMount
from envs.geometry import matrix_to_quaternion
from envs.robot import Robot
from placement.candidates import Candidate, generate_candidates
from placement.config import PlacementConfig
from placement.coverage import CoverageModel, Mount
from placement.problem import PlacementProblem
from placement.symmetry import SymmetryMap, build_symmetry, identity_map, sensor_rotation
from placement.tasks import Task, load_task


@dataclass
class Pipeline:
    """Everything a run needs; ``robot`` stays open for further evaluations (close it)."""

    config: PlacementConfig
    robot: Robot
    candidates: list[Candidate]
    symmetry: SymmetryMap
    tasks: list[Task]
    model: CoverageModel
    problem: PlacementProblem

    def close(self) -> None:
        self.robot.close()


def candidate_mounts(candidates: Sequence[Candidate]) -> list[Mount]:
    return [Mount(c.link, c.position, c.base_rotation) for c in candidates]


def build(
    config: PlacementConfig,
    tasks: Sequence[str] | None = None,
    symmetric: bool = True,
    intrinsics: DepthCameraIntrinsics | None = None,
) -> Pipeline:
    """Pipeline for the shipped robot: ``tasks`` defaults to the optimisation tasks."""
    robot = Robot()
    try:
        candidates = generate_candidates(
            robot, config.candidates, intrinsics, config.reference_posture
        )
        if symmetric:
            symmetry = build_symmetry(
                robot, candidates, config.symmetry_planes, config.reference_posture
            )
        else:
            symmetry = identity_map(len(candidates))
        task_list = [load_task(name) for name in (tasks or config.optimisation_tasks)]
        model = CoverageModel(robot, candidate_mounts(candidates), task_list, config, intrinsics)
    except Exception:
        robot.close()
        raise
    problem = PlacementProblem(model, symmetry, config.alpha)
    return Pipeline(config, robot, candidates, symmetry, task_list, model, problem)


def design_from_solution(
    pipeline: Pipeline,
    x: NDArray[np.float64],
    name: str,
    metadata: dict,
) -> Design:
    """Design file content of one solution (variables (n_var,)) of ``pipeline.problem``."""
    active, theta = pipeline.problem.decode(x)
    sensors = []
    for k in np.flatnonzero(active[0]):
        c = pipeline.candidates[k]
        rotation = c.base_rotation @ sensor_rotation(theta[0, k])
        sensors.append(
            SensorMount(
                name=f"s{len(sensors):02d}_{c.link}",
                link=c.link,
                position=tuple(float(v) for v in c.position),
                quaternion=tuple(float(v) for v in matrix_to_quaternion(rotation)),
            )
        )
    return Design(
        name=name,
        robot=pipeline.robot.name,
        sensors=tuple(sensors),
        intrinsics=pipeline.model.intrinsics,
        metadata=metadata,
    )
