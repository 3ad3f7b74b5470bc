"""Naive coverage evaluation: ray-casts every sensor-point pair of every individual.

This is the straightforward reading of [P] Algorithm 1 (no precomputed occlusion, no angular
windows). It exists to cross-check :class:`placement.coverage.CoverageModel` and as the baseline of
``experiments.bench.bench_coverage``; use the model for real work. :func:`naive_task_coverage`
does the same for task points, one ray per design, configuration, sensor and point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.raycast import RayScene
from envs.robot import Robot
from placement.config import PlacementConfig
from placement.coverage import Mount, sphere_directions
from placement.symmetry import sensor_rotation
from placement.tasks import Task, effector_points, moving_effectors


def _sensor_pose(
    robot: Robot, mount: Mount, rotation: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World position (3,) in metres and camera → world rotation (3, 3) of a sensor on ``mount``
    turned by ``rotation`` (its design angles), at the robot's current configuration."""
    origin, link_rotation = robot.link_pose(mount.link)
    return origin + link_rotation @ mount.position, link_rotation @ mount.base_rotation @ rotation


def naive_sphere_coverage(
    robot: Robot,
    mounts: Sequence[Mount],
    tasks: Sequence[Task],
    config: PlacementConfig,
    active: NDArray[np.bool_],
    theta: NDArray[np.float64],
    intrinsics: DepthCameraIntrinsics | None = None,
) -> NDArray[np.float64]:
    """Sphere coverage (N, C) of N designs at every configuration of ``tasks`` (task order)."""
    k = intrinsics or DepthCameraIntrinsics()
    tan_h, tan_v = math.tan(k.fov_horizontal / 2), math.tan(k.fov_vertical / 2)
    directions = sphere_directions(config.sphere_points, config.sphere_seed)
    configurations = [c for task in tasks for c in task.configurations]
    out = np.zeros((len(active), len(configurations)))
    scene = RayScene(None, robot)
    for i in range(len(active)):
        rotations = sensor_rotation(theta[i])
        for c, configuration in enumerate(configurations):
            configuration.apply(robot)
            scene.update_robot()
            sphere = np.asarray(configuration.base_position) + config.sphere_radius * directions
            seen = np.zeros(len(sphere), dtype=bool)
            for m in np.flatnonzero(active[i]):
                position, camera = _sensor_pose(robot, mounts[m], rotations[m])
                local = (sphere - position) @ camera
                in_fov = (
                    (local[:, 2] > 0)
                    & (np.abs(local[:, 0]) <= tan_h * local[:, 2])
                    & (np.abs(local[:, 1]) <= tan_v * local[:, 2])
                )
                blocked = scene.any_hit(
                    np.broadcast_to(position, sphere.shape), sphere, target="robot"
                )
                seen |= in_fov & ~blocked
            out[i, c] = seen.mean()
    return out


def naive_task_coverage(
    robot: Robot,
    mounts: Sequence[Mount],
    tasks: Sequence[Task],
    config: PlacementConfig,
    active: NDArray[np.bool_],
    theta: NDArray[np.float64],
    intrinsics: DepthCameraIntrinsics | None = None,
) -> NDArray[np.bool_]:
    """(N, n_task_points) whether each task point is seen, in the model's point order.

    A task point is an end-effector's contact point at a configuration where that end-effector
    is about to move (task order, then configuration, then end-effector). It is seen if some
    active sensor has it inside its FOV pyramid at axial depth in (min_range, max_range] (m) and
    the first robot hit on the ray towards it is either farther than the point or on the
    end-effector's own link within ``config.self_hit_tolerance`` (m) of it.
    """
    k = intrinsics or DepthCameraIntrinsics()
    tan_h, tan_v = math.tan(k.fov_horizontal / 2), math.tan(k.fov_vertical / 2)
    scene = RayScene(None, robot)
    columns: list[NDArray[np.bool_]] = []
    for task in tasks:
        origins, points = effector_points(task, robot, config.end_effectors)
        moving = moving_effectors(task, origins, config.move_tolerance)
        for t, configuration in enumerate(task.configurations):
            configuration.apply(robot)
            scene.update_robot()
            for e in np.flatnonzero(moving[t]):
                own = robot.link_index(config.end_effectors[e].link)
                seen = np.zeros(len(active), dtype=bool)
                for i in range(len(active)):
                    rotations = sensor_rotation(theta[i])
                    for m in np.flatnonzero(active[i]):
                        position, camera = _sensor_pose(robot, mounts[m], rotations[m])
                        x, y, z = (points[t, e] - position) @ camera
                        if not (
                            k.min_range < z <= k.max_range
                            and abs(x) <= tan_h * z
                            and abs(y) <= tan_v * z
                        ):
                            continue
                        delta = points[t, e] - position
                        length = float(np.linalg.norm(delta))
                        hit = scene.first_hit(position[None], delta[None], length)
                        near_own = hit.link_index[0] == own and (
                            length - hit.distance[0] <= config.self_hit_tolerance
                        )
                        if not hit.hit_robot[0] or near_own:
                            seen[i] = True
                            break
                columns.append(seen)
    return np.stack(columns, axis=1) if columns else np.zeros((len(active), 0), dtype=bool)
