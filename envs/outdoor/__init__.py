"""Synthetic outdoor scenes of campus objects for point-cloud active perception ([S] §6)."""

from envs.outdoor.objects import KINDS
from envs.outdoor.scene import (
    GROUND,
    OutdoorObject,
    OutdoorScene,
    generate_scene,
    load_outdoor_scene,
    shipped_outdoor_scenes,
    survey_path,
)

__all__ = [
    "GROUND",
    "KINDS",
    "OutdoorObject",
    "OutdoorScene",
    "generate_scene",
    "load_outdoor_scene",
    "shipped_outdoor_scenes",
    "survey_path",
]
