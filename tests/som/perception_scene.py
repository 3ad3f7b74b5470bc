"""A small generated outdoor scene, scanned and perceived once per test session (seconds)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from agents.som.perception import Perception, PerceptionConfig, perceive
from envs.lidar import LidarConfig, SpinningLidar
from envs.outdoor import OutdoorScene, generate_scene
from envs.point_cloud import PointCloud


@dataclass(frozen=True)
class Small:
    scene: OutdoorScene
    cloud: PointCloud
    perception: Perception


@functools.cache
def small_scene() -> Small:
    """8 objects (every kind but one) in 24 m x 24 m, a 16-beam lidar along the survey path."""
    scene = generate_scene(8, seed=1, size=24.0)
    mesh, labels = scene.mesh()
    cloud = SpinningLidar(mesh, labels, LidarConfig(beams=16)).survey(scene.survey, seed=0)
    return Small(scene, cloud, perceive(cloud.points, PerceptionConfig(seed=0)))
