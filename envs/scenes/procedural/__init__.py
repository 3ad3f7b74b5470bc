"""Procedural scene families with disjoint train / held-out test seeds (see
:mod:`envs.scenes.procedural.generator`; ``gym.make("ManySensor/Procedural-v0", family=...)``).

Families: ``ladder``, ``stairs``, ``corridor``, ``room``, ``rubble``, ``reveal``, ``terrain``;
each family's difficulty parameters are listed in its function's docstring
(:mod:`~envs.scenes.procedural.indoor`, :mod:`~envs.scenes.procedural.outdoor`).
"""

from envs.scenes.procedural.generator import (
    FAMILIES,
    SEEDS_PER_SPLIT,
    SPLITS,
    draw_scene,
    scene_file,
    scene_seed,
    scene_text,
)

__all__ = [
    "FAMILIES",
    "SEEDS_PER_SPLIT",
    "SPLITS",
    "draw_scene",
    "scene_file",
    "scene_seed",
    "scene_text",
]
