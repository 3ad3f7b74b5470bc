"""Scene files (static geometry + robot placement or motion) and their loader."""

from envs.scenes.scene import (
    RobotPlacement,
    Scene,
    load_scene,
    read_scene,
    scene_path,
    shipped_scene_names,
)

__all__ = [
    "RobotPlacement",
    "Scene",
    "load_scene",
    "read_scene",
    "scene_path",
    "shipped_scene_names",
]
