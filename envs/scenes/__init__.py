"""Scene files (static geometry + robot placement or motion): loader, content digest, physical
checks (:mod:`envs.scenes.checks`), JSON schema (``scene.schema.json``) and the CLI
``python -m envs.scenes new|check|show`` (:mod:`envs.scenes.cli`). README "Your own scene"."""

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
