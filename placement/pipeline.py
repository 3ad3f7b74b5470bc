"""Build the placement pipeline from a configuration: candidates, symmetry, tasks, model, problem.

:func:`build` is what the command line, the experiments and the tests share, so every caller
optimises exactly the same problem for the same configuration. The robot is the config's
(:attr:`PlacementConfig.robot`, the shipped one if ``None``). Nothing degrades silently: candidates
blocked by other links are dropped and counted (:mod:`placement.clearance`), the symmetry is
reported per plane, and task points no candidate can see at any allowed angle are warned about
(each is a constraint no design can meet).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.design import Design, SensorMount
from envs.geometry import matrix_to_quaternion
from envs.robot import Robot
from placement.candidates import Candidate, candidate_search
from placement.clearance import Blocked
from placement.config import PlacementConfig
from placement.coverage import CoverageModel, Mount
from placement.problem import PlacementProblem
from placement.symmetry import SymmetryMap, build_symmetry, identity_map, sensor_rotation
from placement.tasks import Task, resolve_task


@dataclass
class Pipeline:
    """Everything a run needs; ``robot`` stays open for further evaluations (close it).

    ``config`` has its derived tolerances filled in (:func:`resolve_tolerances`); ``blocked``
    lists the candidates dropped as inside or too near another link; ``unseeable`` the task
    points no candidate can see, as (task, configuration index, end-effector).
    """

    config: PlacementConfig
    robot: Robot
    candidates: list[Candidate]
    symmetry: SymmetryMap
    tasks: list[Task]
    model: CoverageModel
    problem: PlacementProblem
    blocked: list[tuple[Candidate, Blocked]] = field(default_factory=list)
    unseeable: list[tuple[str, int, str]] = field(default_factory=list)

    def close(self) -> None:
        self.robot.close()

    def report(self) -> list[str]:
        """Human-readable lines: candidates, drops, symmetry per plane, unseeable task points."""
        lines = [
            f"robot {self.robot.urdf_path.name}: {len(self.candidates)} candidates, "
            f"{self.symmetry.n_parents} parents, {len(self.blocked)} dropped (inside or within "
            f"{self.config.candidates.clearance} m of another link)"
        ]
        lines += [
            f"  dropped {c.name}: {b.link} at {b.distance * 1000:.1f} mm"
            + (" (inside)" if b.inside else "")
            for c, b in self.blocked
        ]
        lines += ["  symmetry " + plane.line() for plane in self.symmetry.report]
        lines += [
            f"  task {t} configuration {k}: {e}'s task point is seen by no candidate"
            for t, k, e in self.unseeable
        ]
        return lines


def candidate_mounts(candidates: Sequence[Candidate]) -> list[Mount]:
    return [Mount(c.link, c.position, c.base_rotation) for c in candidates]


def resolve_tolerances(config: PlacementConfig, robot: Robot) -> PlacementConfig:
    """``config`` with a ``self_hit_tolerance`` of ``None`` derived from the end-effectors'
    collision geometry: the largest bounding-box diagonal (m) of their links' meshes, so a task
    point anywhere on a foot is not hidden by the foot itself."""
    if config.self_hit_tolerance is not None:
        return config
    meshes = robot.link_meshes()
    sizes = [
        float(np.linalg.norm(np.ptp(meshes[e.link].vertices, axis=0)))
        for e in config.end_effectors
        if len(meshes[e.link].vertices)
    ]
    return replace(config, self_hit_tolerance=max(sizes, default=0.0))


def build(
    config: PlacementConfig,
    tasks: Sequence[str] | None = None,
    symmetric: bool = True,
    intrinsics: DepthCameraIntrinsics | None = None,
) -> Pipeline:
    """Pipeline for the config's robot: ``tasks`` defaults to the optimisation tasks."""
    robot = Robot(config.robot)
    try:
        config = resolve_tolerances(config, robot)
        candidates, blocked = candidate_search(
            robot, config.candidates, intrinsics, config.reference_posture
        )
        if symmetric:
            symmetry = build_symmetry(
                robot,
                candidates,
                config.symmetry_planes,
                config.reference_posture,
                config.symmetry_tolerance,
            )
        else:
            symmetry = identity_map(len(candidates))
        names = tasks or config.optimisation_tasks
        task_list = [resolve_task(name, robot, config.end_effectors) for name in names]
        model = CoverageModel(robot, candidate_mounts(candidates), task_list, config, intrinsics)
    except Exception:
        robot.close()
        raise
    problem = PlacementProblem(model, symmetry, config.alpha)
    unseeable = [
        (model.task_names[t], k, e) for t, k, e in model.unseeable_task_points(config.end_effectors)
    ]
    if unseeable:
        warnings.warn(
            f"{len(unseeable)} of {model.n_task_points} task points can be seen by no candidate "
            f"at any allowed angle (first: task {unseeable[0][0]!r}, configuration "
            f"{unseeable[0][1]}, end-effector {unseeable[0][2]}); no design meets their contact "
            "constraint. Check the contact points, self_hit_tolerance and the exclusions.",
            stacklevel=2,
        )
    return Pipeline(
        config, robot, candidates, symmetry, task_list, model, problem, blocked, unseeable
    )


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
    description = pipeline.robot.require_description()
    return Design(
        name=name,
        robot=description.name,
        robot_description=pipeline.config.robot,
        robot_digest=description.digest(),
        sensors=tuple(sensors),
        intrinsics=pipeline.model.intrinsics,
        metadata=metadata,
    )
