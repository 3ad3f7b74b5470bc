"""``ManySensor/Procedural-v0``: the scheduling environment on a new procedural scene per reset.

    env = gym.make("ManySensor/Procedural-v0", family="corridor", split="test")
    observation, info = env.reset(seed=3)   # held-out corridor scene 3; info["scene"] names it

``reset(seed=s)`` draws scene ``s`` of the family's ``split`` (:mod:`envs.scenes.procedural`:
train and test scenes come from disjoint seed ranges) and seeds the frame noise with ``s``, as
every environment does; ``reset()`` without a seed draws the scene index from the
environment's generator. ``scene_seed=i`` pins every reset to scene ``i`` (the seed then only
seeds the noise): how an evaluation runs several noise seeds on one held-out scene. Scenes are
generated once and cached (:func:`envs.scenes.procedural.scene_file`); the spaces are those of
the design and do not change between scenes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from envs.scenes.procedural import SEEDS_PER_SPLIT, scene_file
from envs.scenes.procedural.generator import check_arguments, scene_seed
from envs.scheduling.env import SensorSchedulingEnv
from envs.scheduling.model import SchedulingModel
from envs.scheduling.observation import ObservationBuilder


class ProceduralSchedulingEnv(SensorSchedulingEnv):
    """:class:`~envs.scheduling.env.SensorSchedulingEnv` on procedural scenes (module docstring).

    Args:
        family: one of :data:`envs.scenes.procedural.FAMILIES`.
        split: ``"train"`` or ``"test"`` (held out).
        difficulty: in [0, 1], see each family's difficulty parameters.
        scene_seed: pin every reset to this scene of the split; None draws it from the reset
            seed.
        render_mode, config, **overrides: as for the scheduling environment (no ``scene``).
    """

    def __init__(
        self,
        family: str = "corridor",
        split: str = "train",
        difficulty: float = 0.5,
        scene_seed: int | None = None,
        render_mode: str | None = None,
        config: dict[str, Any] | None = None,
        **overrides: Any,
    ) -> None:
        check_arguments(family, difficulty)
        if "scene" in overrides or "scene" in (config or {}):
            raise ValueError("the procedural environment draws its own scenes: drop 'scene'")
        first = 0 if scene_seed is None else scene_seed
        self.family, self.split, self.difficulty = family, split, float(difficulty)
        self.scene_seed = scene_seed
        path = self._scene_path(first)
        super().__init__(render_mode, config, **overrides, scene=str(path))

    def _scene_path(self, index: int) -> Path:
        scene_seed(self.split, index)  # validates split and index before any generation
        return scene_file(self.family, self.split, index, self.difficulty)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        if self.scene_seed is not None:
            index = self.scene_seed
        elif seed is not None:
            index = seed
        else:
            index = int(self.np_random.integers(SEEDS_PER_SPLIT))
        path = str(self._scene_path(index))
        if path != self.config["scene"]:
            self.model.close()
            self.config["scene"] = path
            self.model = SchedulingModel(self.config)
            self._observer = ObservationBuilder(self.model)
        observation, info = super().reset(seed=seed, options=options)
        info["scene"] = self.model.scene.name
        return observation, info
