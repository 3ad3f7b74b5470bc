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

Training on several families with domain randomisation (:mod:`envs.scheduling.randomisation`)::

    env = gym.make("ManySensor/Procedural-v0", family=["corridor", "room"], split="train",
                   randomisation={"noise_scale": [0.5, 2.0], "rotation_jitter_deg": 3.0})

With several families or an active randomisation, ``reset(seed=s)`` first seeds the
environment's generator with ``s``, then draws from it, in this order, the family (uniformly
among ``family``), the scene index (only when no seed and no ``scene_seed`` pins it; a seed
picks scene ``s mod 2³¹``, since training seeds span [0, 2³²)) and the randomised design, and
rebuilds the model on them; the frame noise continues from the same generator. A single family
without randomisation behaves exactly as before (no extra draws).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym

from envs.design import Design, load_design
from envs.rig import default_design_path
from envs.scenes.procedural import SEEDS_PER_SPLIT, scene_file
from envs.scenes.procedural.generator import check_arguments, scene_seed
from envs.scheduling.env import SensorSchedulingEnv
from envs.scheduling.model import SchedulingModel
from envs.scheduling.observation import ObservationBuilder
from envs.scheduling.randomisation import DomainRandomisation

#: Constructor arguments of the procedural environment that are not environment config keys.
SCENE_ARGUMENTS = ("family", "split", "difficulty", "scene_seed", "randomisation")


def check_families(family: str | Sequence[str], difficulty: float) -> tuple[str, ...]:
    """``family`` (one name or a non-empty list of distinct names) as a tuple, validated."""
    families = (family,) if isinstance(family, str) else tuple(family)
    if not families or len(set(families)) != len(families):
        raise ValueError(f"family must be a family name or a list of distinct ones, got {family!r}")
    for name in families:
        check_arguments(name, difficulty)
    return families


class ProceduralSchedulingEnv(SensorSchedulingEnv):
    """:class:`~envs.scheduling.env.SensorSchedulingEnv` on procedural scenes (module docstring).

    Args:
        family: one of :data:`envs.scenes.procedural.FAMILIES`, or a list of them (one is drawn
            per reset).
        split: ``"train"`` or ``"test"`` (held out).
        difficulty: in [0, 1], see each family's difficulty parameters.
        scene_seed: pin every reset to this scene of the split; None draws it from the reset
            seed.
        randomisation: :class:`~envs.scheduling.randomisation.DomainRandomisation` settings
            (a mapping; None = off).
        render_mode, config, **overrides: as for the scheduling environment (no ``scene``).
    """

    def __init__(
        self,
        family: str | Sequence[str] = "corridor",
        split: str = "train",
        difficulty: float = 0.5,
        scene_seed: int | None = None,
        randomisation: dict[str, Any] | None = None,
        render_mode: str | None = None,
        config: dict[str, Any] | None = None,
        **overrides: Any,
    ) -> None:
        self.families = check_families(family, difficulty)
        self.randomisation = DomainRandomisation.from_mapping(randomisation)
        if "scene" in overrides or "scene" in (config or {}):
            raise ValueError("the procedural environment draws its own scenes: drop 'scene'")
        first = 0 if scene_seed is None else scene_seed
        self.family, self.split, self.difficulty = self.families[0], split, float(difficulty)
        self.scene_seed = scene_seed
        path = self._scene_path(first)
        super().__init__(render_mode, config, **overrides, scene=str(path))
        self._design: Design = load_design(self.config["design"] or default_design_path())

    def _scene_path(self, index: int) -> Path:
        scene_seed(self.split, index)  # validates split and index before any generation
        return scene_file(self.family, self.split, index, self.difficulty)

    def _rebuild(self, path: str, design: Design | None = None) -> None:
        self.model.close()
        self.config["scene"] = path
        self.model = SchedulingModel(self.config, design)
        self._observer = ObservationBuilder(self.model)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        if len(self.families) > 1 or self.randomisation.active:
            return self._reset_drawn(seed, options)
        if self.scene_seed is not None:
            index = self.scene_seed
        elif seed is not None:
            index = seed
        else:
            index = int(self.np_random.integers(SEEDS_PER_SPLIT))
        path = str(self._scene_path(index))
        if path != self.config["scene"]:
            self._rebuild(path)
        observation, info = super().reset(seed=seed, options=options)
        info["scene"] = self.model.scene.name
        return observation, info

    def _reset_drawn(
        self, seed: int | None, options: dict[str, Any] | None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset with the family and design drawn from the seeded generator (module docstring)."""
        gym.Env.reset(self, seed=seed)
        rng = self.np_random
        self.family = self.families[int(rng.integers(len(self.families)))]
        if self.scene_seed is not None:
            index = self.scene_seed
        elif seed is not None:
            index = seed % SEEDS_PER_SPLIT  # training seeds span [0, 2³²)
        else:
            index = int(rng.integers(SEEDS_PER_SPLIT))
        design = self.randomisation.apply(self._design, rng) if self.randomisation.active else None
        self._rebuild(str(self._scene_path(index)), design)
        # The generator is seeded above; the base reset continues its stream.
        observation, info = super().reset(seed=None, options=options)
        info["scene"] = self.model.scene.name
        info["family"] = self.family
        return observation, info
