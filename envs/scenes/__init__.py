"""Scene files (static geometry + robot placement) and their loader."""

from envs.scenes.scene import RobotPlacement, Scene, load_scene, shipped_scene_names

__all__ = ["RobotPlacement", "Scene", "load_scene", "shipped_scene_names"]
