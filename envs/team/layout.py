"""The team world's static content: outdoor scenes placed side by side, one mesh and one
precomputed point cloud.

Each scene is scanned once along its own survey path by the spinning lidar
(:class:`envs.lidar.SpinningLidar`), in its own frame, and shifted to its place; the lidar's
ground returns are replaced by a regular grid of ground points over the whole world (so the
long-range sensor has ground to reveal everywhere and the perception's ground fit sees a
plane). The long-range sensor of the environment then reveals points of this cloud, which
stands in for re-scanning at every observation ([S] truncates its recorded Velodyne data the
same way). Built layouts are cached per process.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from envs.lidar import LidarConfig, SpinningLidar
from envs.outdoor import GROUND, OutdoorScene, load_outdoor_scene
from envs.point_cloud import PointCloud
from envs.team.config import ScenePlacement, TeamConfig
from envs.team.regions import goal_grid

__all__ = ["Layout", "build_layout"]


@dataclass(frozen=True)
class Layout:
    """``mesh`` of every object in world coordinates (no ground: the ground is z = 0),
    ``cloud`` the precomputed points (labels: global object index, :data:`GROUND` for the
    ground), ``object_names`` (O,) and ``object_xy`` (O, 2) object positions."""

    mesh: trimesh.Trimesh
    cloud: PointCloud
    object_names: tuple[str, ...]
    object_xy: NDArray[np.float64]


def _scene_cloud(
    scene: OutdoorScene,
    mesh: trimesh.Trimesh,
    labels: NDArray[np.int64],
    lidar: LidarConfig,
    seed: int,
) -> PointCloud:
    """The scene's survey cloud without its ground returns."""
    cloud = SpinningLidar(mesh, labels, lidar).survey(scene.survey, seed)
    return cloud.select(cloud.labels != GROUND)


def _check_inside(scene: OutdoorScene, place: ScenePlacement, config: TeamConfig) -> None:
    x0, y0 = place.offset
    if x0 < 0 or y0 < 0 or x0 + scene.size > config.width or y0 + scene.size > config.height:
        raise ValueError(
            f"TeamConfig.layout: scene {place.scene!r} at {place.offset} (size {scene.size} m) "
            f"does not fit the {config.width} x {config.height} m world"
        )


@functools.lru_cache(maxsize=4)
def build_layout(config: TeamConfig) -> Layout:
    """Mesh and precomputed cloud of ``config.layout`` (cached on the config)."""
    lidar = LidarConfig(
        beams=config.survey_beams,
        azimuth_step=config.survey_azimuth_step,
        max_range=max(2 * config.long_range, 30.0),
    )
    meshes, clouds, names, xy = [], [], [], []
    for s, place in enumerate(config.layout):
        scene = load_outdoor_scene(place.scene)
        _check_inside(scene, place, config)
        shift = np.array([*place.offset, 0.0])
        mesh, labels = scene.mesh()
        seed = int(np.random.SeedSequence([config.seed, s]).generate_state(1)[0])
        cloud = _scene_cloud(scene, mesh, labels, lidar, seed)
        base = len(names)
        clouds.append(PointCloud(cloud.points + shift, cloud.labels + base, np.full(len(cloud), s)))
        # Only the objects' faces: the ground slab would hide points of the neighbouring scenes.
        meshes.append(
            trimesh.Trimesh(mesh.vertices + shift, mesh.faces[labels != GROUND], process=False)
        )
        names += [f"{place.scene}/{o.name}" for o in scene.objects]
        xy += [np.asarray(o.position) + shift[:2] for o in scene.objects]
    flat = goal_grid(config.width, config.height, config.ground_spacing)
    ground = np.column_stack([flat, np.zeros(len(flat))])
    n_g = len(ground)
    clouds.append(PointCloud(ground, np.full(n_g, GROUND), np.full(n_g, len(config.layout))))
    return Layout(
        trimesh.util.concatenate(meshes),
        PointCloud.concatenate(clouds),
        tuple(names),
        np.array(xy, dtype=np.float64).reshape(-1, 2),
    )
