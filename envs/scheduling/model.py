"""The world behind the scheduling environment, and the model-based schedulers' view of it.

:class:`SchedulingModel` owns the scene, the robot carrying the design's cameras, the ray-cast
world and the occupancy map, and moves the robot along the scene's trajectory. Model-based
schedulers receive it (``env.unwrapped.model``) and may use exactly what is documented here:

- ``grid`` — the :class:`~envs.occupancy.OccupancyMap` (read it; never write it),
- ``sensor_model``, ``intrinsics``, ``pixel_directions()`` — the sensor,
- ``camera_poses()`` — every camera's world pose at the current configuration,
- ``robot_first_hit`` / ``self_occluded`` — self-occlusion queries against the robot only,
- ``scene.configuration(t)``, ``camera_poses_at(t)``, ``base_pose_at(t)``,
  ``robot_first_hit_at(t, ...)`` — the robot's own motion plan: where the robot, its cameras and
  its body will be at a future time ``t`` (the current state is left untouched),
- ``k_max``, ``n_cameras``, ``time``, ``step_index``, ``declare_planning_time``, and ``config``
  (the resolved environment configuration, read only: e.g. ``time_mode``, ``step_time``).

The true scene geometry is deliberately not exposed: schedulers know the robot and the map.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from envs.camera import DepthCameraIntrinsics, DepthFrame
from envs.design import Design, load_design
from envs.occupancy import InsertionResult, OccupancyMap
from envs.raycast import RayHits, RayScene
from envs.rig import CameraRig, default_design_path
from envs.scenes import Scene, load_scene, scene_path
from envs.scenes.checks import check_scene
from envs.scenes.scene_motion import robot_description
from envs.sensor_model import SensorModel

OBJECT_SURFACE_SAMPLES = 4000


class SchedulingModel:
    """Scene + robot + cameras + map of one environment instance (see module docstring).

    ``design`` replaces the one ``config["design"]`` names (e.g. a randomised copy of it,
    :mod:`envs.scheduling.randomisation`); ``image_scale`` applies to it as well.
    """

    def __init__(self, config: dict[str, Any], design: Design | None = None) -> None:
        self.config = config
        if design is None:
            design = load_design(config["design"] or default_design_path())
        if config["image_scale"] < 1.0:
            k = design.intrinsics
            scaled = dataclasses.replace(
                k,
                width=max(2, round(k.width * config["image_scale"])),
                height=max(2, round(k.height * config["image_scale"])),
            )
            design = dataclasses.replace(design, intrinsics=scaled)
        self.rig = CameraRig(design)
        self.robot = self.rig.robot
        # A scene's generated motion is for the robot that carries the cameras.
        try:
            self.scene: Scene = load_scene(
                config["scene"], self.robot.joint_names, robot_description(self.robot)
            )
        except Exception:
            self.rig.close()
            raise
        self._check_scene()
        self.scene.apply(self.robot, 0.0)
        static_mesh, _ = self.scene.mesh()
        self._world = RayScene(static_mesh, self.robot)
        self.sensor_model = SensorModel(
            resolution=config["resolution"],
            endpoint_model=config["endpoint_model"],
            axial_noise_coefficient=self.intrinsics.axial_noise,
        )
        self.start_base_position = self.robot.link_pose(self.robot.link_names[0])[0]
        self.grid = OccupancyMap(self.start_base_position, config["map_size"], self.sensor_model)
        self.object_voxels = self._object_voxels()
        if config["k_max"] > self.n_cameras:
            # A silent clamp would leave the recorded config saying more than ever ran.
            raise ValueError(
                f"config 'k_max' must be at most the design's {self.n_cameras} cameras, got "
                f"{config['k_max']}"
            )
        self.k_max: int = config["k_max"]
        self.time = 0.0
        self.step_index = 0
        self._declared_planning_time: float | None = None

    def _check_scene(self) -> None:
        """Raise the scene's physical errors, warn its warnings (:mod:`envs.scenes.checks`)."""
        config = self.config
        fixed = config["time_mode"] == "fixed"

        def camera_centres(time: float) -> np.ndarray:
            self.scene.apply(self.robot, time)
            return self.rig.camera_poses()[0]

        findings = check_scene(
            self.scene,
            camera_centres,
            config["map_size"],
            config["episode_length"] * config["step_time"] if fixed else None,
        )
        where = scene_path(config["scene"])
        errors = [str(f) for f in findings if f.severity == "error"]
        if errors:
            raise ValueError(f"{where}: " + "; ".join(errors))
        for finding in findings:
            warnings.warn(f"{where}: {finding}", stacklevel=4)

    # --------------------------------------------------------------------- for schedulers
    @property
    def n_cameras(self) -> int:
        return self.rig.n_cameras

    @property
    def camera_names(self) -> tuple[str, ...]:
        return self.rig.names

    @property
    def intrinsics(self) -> DepthCameraIntrinsics:
        return self.rig.camera.intrinsics

    def pixel_directions(self) -> NDArray[np.float64]:
        """(H, W, 3) unit pixel ray directions in the optical frame (z forward, y down)."""
        return self.rig.camera.pixel_directions()

    def camera_poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World optical centres (K, 3) in metres and rotations camera → world (K, 3, 3)."""
        return self.rig.camera_poses()

    def base_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World position (3,) and rotation (3, 3) of the robot's base link."""
        return self.robot.link_pose(self.robot.link_names[0])

    def robot_first_hit(
        self, origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike = np.inf
    ) -> RayHits:
        """First hit of each ray on the robot alone (N rays, world frame, metres)."""
        return self._world.first_hit(origins, directions, max_distance, target="robot")

    def self_occluded(self, starts: ArrayLike, ends: ArrayLike) -> NDArray[np.bool_]:
        """(N,) bool: does the robot block the segment ``starts → ends`` (N, 3)? ([P] eq. 12)."""
        return self._world.any_hit(starts, ends, target="robot")

    def camera_poses_at(self, time: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`camera_poses` at scene time ``time`` (s) of the robot's motion plan.

        World optical centres (K, 3) in metres and rotations camera → world (K, 3, 3); the
        robot's current configuration is restored before returning.
        """
        with self._posed_at(time, ray_world=False):
            return self.rig.camera_poses()

    def base_pose_at(self, time: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`base_pose` at scene time ``time`` (s); the current state is restored."""
        with self._posed_at(time, ray_world=False):
            return self.base_pose()

    def robot_first_hit_at(
        self,
        time: float,
        origins: ArrayLike,
        directions: ArrayLike,
        max_distance: float | ArrayLike = np.inf,
    ) -> RayHits:
        """:meth:`robot_first_hit` against the robot's body as posed at scene time ``time`` (s).

        Re-poses the ray-cast robot twice (there and back, a few ms each), so the current state
        answers every later query exactly as before.
        """
        with self._posed_at(time, ray_world=True):
            return self.robot_first_hit(origins, directions, max_distance)

    @contextmanager
    def _posed_at(self, time: float, ray_world: bool) -> Iterator[None]:
        """Pose the robot (and with ``ray_world`` its ray-cast body) at ``time``, then restore."""
        robot = self.robot
        saved = (robot.base_position, robot.base_orientation, robot.joint_angles)
        try:
            self.scene.apply(robot, time)
            if ray_world:
                self._world.update_robot()
            yield
        finally:
            robot.set_configuration(*saved)
            if ray_world:
                self._world.update_robot()

    def declare_planning_time(self, seconds: float) -> None:
        """Planning time of the coming step for ``time_mode="compute"`` (else ignored)."""
        if not (np.isfinite(seconds) and seconds >= 0):
            raise ValueError(f"planning time must be a number of seconds >= 0, got {seconds}")
        self._declared_planning_time = float(seconds)

    # ----------------------------------------------------------------- for the environment
    def take_declared_planning_time(self) -> float | None:
        declared, self._declared_planning_time = self._declared_planning_time, None
        return declared

    def reset(self) -> None:
        self.grid.reset()
        self.time = 0.0
        self.step_index = 0
        self._declared_planning_time = None
        self.move_to(0.0)

    def move_to(self, time: float) -> None:
        """Put the robot where the scene's trajectory has it at ``time`` seconds."""
        self.time = time
        self.scene.apply(self.robot, time)
        self._world.update_robot()

    def acquire(self, k: int, rng: np.random.Generator | None) -> DepthFrame:
        """Depth frame of camera ``k`` now (noise from ``rng`` when noise is on)."""
        noise = self.config["noise"]
        return self.rig.render(k, self._world, rng=rng if noise else None, noise=noise)

    def insert(self, frame: DepthFrame) -> InsertionResult:
        return self.grid.insert_depth_frame(frame)

    def object_seen_fraction(self) -> float:
        """Share of the object-of-interest voxels with P ≥ P_occ (0 without an object)."""
        if self.object_voxels is None:
            return 0.0
        occupied = self.grid.log_odds.reshape(-1)[self.object_voxels] >= np.float32(
            self.sensor_model.occupied_threshold_log_odds
        )
        return float(occupied.mean())

    def world_mesh(self) -> trimesh.Trimesh:
        """Static scene geometry (for rendering only)."""
        return self.scene.mesh()[0]

    def _object_voxels(self) -> NDArray[np.int64] | None:
        """Flat indices of the map voxels the object of interest's surface passes through."""
        label = self.scene.object_of_interest
        if label is None:
            return None
        meshes = [p.mesh() for p in self.scene.object_primitives(label)]
        surface = trimesh.util.concatenate(meshes)
        # Even spacing of a fixed count makes the voxel set a pure function of the geometry.
        points, _ = trimesh.sample.sample_surface_even(surface, OBJECT_SURFACE_SAMPLES, seed=0)
        idx = self.grid.world_to_index(points)
        idx = idx[idx[:, 0] >= 0]
        if len(idx) == 0:
            raise ValueError(f"object of interest {label!r} lies outside the map")
        flat = np.ravel_multi_index(idx.T, self.grid.shape)
        return np.unique(flat)

    def close(self) -> None:
        self.rig.close()
