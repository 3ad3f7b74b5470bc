"""Spherical and task (contact) coverage of sensor designs, vectorised over whole populations.

SPEC §4 / [P] eq. "f_c" and Algorithm 1. A sphere point (radius ``sphere_radius`` around the
base, world-aligned directions uniform in azimuth and cos(polar), one seeded sample for the whole
run) is seen at a configuration if it lies in some active sensor's rectangular FOV pyramid and the
segment from that sensor to it misses the robot; no range limit. A task point (see
:mod:`placement.tasks`) must also lie within the axial depth range, and hits on its
end-effector's own link within ``self_hit_tolerance`` of it do not occlude it. f_sphere is the
expectation over tasks and configurations with uniform priors; f_task pools all task points.

Occlusion depends only on a sensor's position, not its rotation or the other sensors, so it is
ray-cast once per (configuration, mount) when the model is built; what remains per individual
is the FOV test of :func:`placement.fov.fov_kernel`, parallel over individuals.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.raycast import RayScene
from envs.robot import Robot
from placement.config import EndEffector, PlacementConfig
from placement.fov import fov_kernel, pack_rows
from placement.symmetry import sensor_rotation
from placement.tasks import Task, check_task, effector_points, moving_effectors

Rows = list[tuple[NDArray[np.float64], NDArray[np.int64]]]


@dataclass(frozen=True)
class Mount:
    """A sensor position on a link: ``position`` (3,) in the link frame (m) and
    ``base_rotation`` (3, 3) optical -> link; a sensor rotation theta is applied on its right."""

    link: str
    position: NDArray[np.float64]
    base_rotation: NDArray[np.float64]


def sphere_directions(count: int, seed: int) -> NDArray[np.float64]:
    """(count, 3) unit vectors uniform in azimuth and in cos(polar angle)."""
    rng = np.random.default_rng(seed)
    azimuth = rng.uniform(0.0, 2 * np.pi, count)
    cos_polar = rng.uniform(-1.0, 1.0, count)
    sin_polar = np.sqrt(1.0 - cos_polar**2)
    return np.column_stack([sin_polar * np.cos(azimuth), sin_polar * np.sin(azimuth), cos_polar])


@dataclass(frozen=True)
class CoverageResult:
    """Coverage of N designs (fractions in [0, 1]).

    Attributes:
        sphere_per_config: (N, C) fraction of sphere points seen at each configuration.
        sphere_per_task: (N, n_tasks) mean over each task's configurations.
        sphere: (N,) expectation over tasks (uniform) and configurations (uniform).
        task_seen: (N, n_task_points) whether each task point is seen.
        task_per_task: (N, n_tasks) fraction of each task's points seen; NaN if it has none.
        task: (N,) fraction of all task points seen (pooled); NaN if there are none.
    """

    sphere_per_config: NDArray[np.float64]
    sphere_per_task: NDArray[np.float64]
    sphere: NDArray[np.float64]
    task_seen: NDArray[np.bool_]
    task_per_task: NDArray[np.float64]
    task: NDArray[np.float64]


class CoverageModel:
    """Precomputed occlusion of sphere and task points for mounts on a robot over tasks.

    Args:
        robot: the robot (left at the last configuration of the last task).
        mounts: the K sensor mounts.
        tasks: tasks whose configurations are evaluated.
        config: sphere sample, end-effectors, angle bounds and tolerances.
        intrinsics: the sensors' FOV and depth range (default pico flexx).
    """

    def __init__(
        self,
        robot: Robot,
        mounts: Sequence[Mount],
        tasks: Sequence[Task],
        config: PlacementConfig,
        intrinsics: DepthCameraIntrinsics | None = None,
    ) -> None:
        if not tasks:
            raise ValueError("tasks must list at least one task")
        for mount in mounts:
            robot.link_index(mount.link)  # unknown links: a clear error before any ray casting
        k = intrinsics or DepthCameraIntrinsics()
        self.intrinsics = k
        self.angle_bounds = config.angle_bounds
        self.task_names = tuple(t.name for t in tasks)
        self.n_mounts = len(mounts)
        self.n_points = config.sphere_points
        directions = sphere_directions(config.sphere_points, config.sphere_seed)
        sphere_rows: list[Rows] = []
        task_rows: list[Rows] = []
        weights, config_task, point_task = [], [], []
        point_source: list[tuple[int, int]] = []  # (configuration in its task, end-effector)
        scene = RayScene(None, robot)
        ee_links = np.array([robot.link_index(e.link) for e in config.end_effectors], dtype=int)
        for number, task in enumerate(tasks):
            check_task(task, robot, config.end_effectors)
            origins, points = effector_points(task, robot, config.end_effectors)
            moving = moving_effectors(task, origins, config.move_tolerance)
            for t, configuration in enumerate(task.configurations):
                configuration.apply(robot)
                scene.update_robot()
                positions, frames = _mount_poses(robot, mounts)
                sphere = np.asarray(configuration.base_position) + config.sphere_radius * directions
                sphere_rows.append(_sphere_rows(scene, positions, frames, sphere))
                movers = np.flatnonzero(moving[t])
                task_rows.append(
                    _task_rows(
                        scene,
                        positions,
                        frames,
                        points[t, movers],
                        ee_links[movers],
                        len(point_task),
                        config.self_hit_tolerance,
                    )
                )
                point_task += [number] * len(movers)
                point_source += [(t, int(m)) for m in movers]
                weights.append(1.0 / (len(tasks) * len(task.configurations)))
                config_task.append(number)
        self.n_task_points = len(point_task)
        self.point_source = point_source
        self.config_weights = np.array(weights)
        self.config_task = np.array(config_task)
        self.point_task = np.array(point_task, dtype=np.int64)
        half_fov = (k.fov_horizontal / 2, k.fov_vertical / 2)
        self._sphere = pack_rows(sphere_rows, self.angle_bounds, half_fov)
        self._task = pack_rows(task_rows, self.angle_bounds, half_fov)
        self._fov = (math.tan(half_fov[0]), math.tan(half_fov[1]), half_fov[1])
        self._depth = (k.min_range, k.max_range)

    @property
    def n_configurations(self) -> int:
        return len(self.config_weights)

    def unseeable_task_points(self, effectors: Sequence[EndEffector]) -> list[tuple[int, int, str]]:
        """Task points no mount sees at any allowed rotation: (task index, configuration
        index within the task, end-effector name), each a constraint no design can meet.

        These are the points the conservative pre-filter left in no (configuration, mount) row:
        occluded for every mount, or outside every mount's reachable field of view.
        """
        possible = set(np.unique(self._task[2]).tolist())
        return [
            (int(self.point_task[i]), t, effectors[e].name)
            for i, (t, e) in enumerate(self.point_source)
            if i not in possible
        ]

    def evaluate(self, active: NDArray[np.bool_], theta: NDArray[np.float64]) -> CoverageResult:
        """Coverage of N designs: ``active`` (N, K) flags, ``theta`` (N, K, 3) angles (rad)."""
        active = np.ascontiguousarray(active, dtype=np.bool_)
        if active.ndim != 2 or active.shape[1] != self.n_mounts:
            raise ValueError(f"active must have shape (N, {self.n_mounts}), got {active.shape}")
        theta = np.asarray(theta, dtype=np.float64)
        if theta.shape != active.shape + (3,):
            raise ValueError(f"theta must have shape {active.shape + (3,)}, got {theta.shape}")
        for axis, (low, high) in enumerate(self.angle_bounds):
            values = theta[..., axis]
            if values.size and (values.min() < low - 1e-9 or values.max() > high + 1e-9):
                name = ("roll", "pitch", "yaw")[axis]
                raise ValueError(f"theta {name} must lie in [{low:.6g}, {high:.6g}] rad")
        rotation = np.ascontiguousarray(sensor_rotation(theta))
        pitch = np.ascontiguousarray(theta[..., 1])
        sphere_seen = fov_kernel(
            active, rotation, pitch, *self._sphere, self.n_points, *self._fov, 0.0, np.inf
        )
        per_config = sphere_seen.sum(axis=2) / self.n_points
        task_seen = fov_kernel(
            active, rotation, pitch, *self._task, self.n_task_points, *self._fov, *self._depth
        ).any(axis=1)
        n_tasks = len(self.task_names)
        per_task = np.stack(
            [per_config[:, self.config_task == j].mean(axis=1) for j in range(n_tasks)], axis=1
        )
        task_per_task = np.stack(
            [_fraction(task_seen[:, self.point_task == j]) for j in range(n_tasks)], axis=1
        )
        return CoverageResult(
            sphere_per_config=per_config,
            sphere_per_task=per_task,
            sphere=per_config @ self.config_weights,
            task_seen=task_seen,
            task_per_task=task_per_task,
            task=_fraction(task_seen),
        )


def _mount_poses(robot: Robot, mounts: Sequence[Mount]) -> tuple[NDArray, NDArray]:
    """World optical centres (K, 3) and base optical frames (K, 3, 3) at the current posture."""
    positions = np.empty((len(mounts), 3))
    frames = np.empty((len(mounts), 3, 3))
    for k, mount in enumerate(mounts):
        origin, rotation = robot.link_pose(mount.link)
        positions[k] = origin + rotation @ mount.position
        frames[k] = rotation @ mount.base_rotation
    return positions, frames


def _sphere_rows(scene: RayScene, positions: NDArray, frames: NDArray, sphere: NDArray) -> Rows:
    """Per mount: base-optical-frame vectors (M, 3) and indices (M,) of unoccluded points."""
    n = len(sphere)
    starts = np.repeat(positions, n, axis=0)
    ends = np.tile(sphere, (len(positions), 1))
    clear = ~scene.any_hit(starts, ends, target="robot").reshape(len(positions), n)
    rows = []
    for k in range(len(positions)):
        index = np.flatnonzero(clear[k])
        rows.append(((sphere[index] - positions[k]) @ frames[k], index))
    return rows


def _task_rows(
    scene: RayScene,
    positions: NDArray,
    frames: NDArray,
    points: NDArray,
    links: NDArray,
    offset: int,
    tolerance: float,
) -> Rows:
    """Like :func:`_sphere_rows` for task points (global indices from ``offset``)."""
    rows = []
    for k in range(len(positions)):
        delta = points - positions[k]
        length = np.linalg.norm(delta, axis=1)
        clear = np.ones(len(points), dtype=bool)
        if len(points):
            hits = scene.first_hit(np.broadcast_to(positions[k], delta.shape), delta, length)
            own_near = (hits.link_index == links) & (length - hits.distance <= tolerance)
            clear = ~hits.hit_robot | own_near
        index = np.flatnonzero(clear)
        rows.append((delta[index] @ frames[k], index + offset))
    return rows


def _fraction(seen: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Row-wise fraction of True in (N, M); NaN where M = 0 (no points: "n/a", not 0 or 1)."""
    if seen.shape[1] == 0:
        return np.full(len(seen), np.nan)
    return seen.mean(axis=1)
