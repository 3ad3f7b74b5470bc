"""Seeded procedural scenes: families, the train / test seed split, checks and the cache.

``generate(family, split, seed, difficulty)`` returns a :class:`~envs.scenes.Scene`:

- **Seeds and splits.** A reset seed ``s`` ∈ [0, 2³¹) names scene ``s`` of a split. The train
  split draws scene ``s`` from the scene seed ``s``, the held-out test split from ``2³¹ + s``:
  the two ranges [0, 2³¹) and [2³¹, 2³²) never overlap, so no test scene is a train scene.
- **Determinism.** The scene's random generator is seeded with (family index, scene seed,
  difficulty in thousandths); the same arguments give the same scene file, byte for byte.
- **Checks.** The scene is written to its JSON form and read back (what runs is what the file
  holds), then the robot is posed every CHECK_STEP s along its trajectory and tested against the
  geometry (:class:`~envs.scenes.procedural.collision.CollisionChecker`). A draft that collides
  is redrawn from the same generator (at most MAX_ATTEMPTS times, then an error names the
  family, seed and collision).
- **Cache.** Scenes are cached by content key (family, split, seed, difficulty and a digest of
  the generator's sources) in memory and as files under :func:`cache_dir`, so a sweep that
  resets many environments on the same scenes generates each once.
"""

from __future__ import annotations

import hashlib
import json
import os
import zlib
from collections.abc import Callable
from functools import cache
from pathlib import Path

import numpy as np

from envs.atomic_files import write_text_atomic
from envs.kernel_cache import files_digest
from envs.scenes.procedural import indoor, outdoor
from envs.scenes.procedural.collision import shared_checker
from envs.scenes.procedural.parts import Draft
from envs.scenes.scene import Scene

FAMILIES: dict[str, Callable[[np.random.Generator, float], Draft]] = {
    "ladder": indoor.ladder,
    "stairs": indoor.stairs,
    "corridor": indoor.corridor,
    "room": indoor.room,
    "rubble": outdoor.rubble,
    "reveal": outdoor.reveal,
    "terrain": outdoor.terrain,
}
SPLITS = ("train", "test")
SEEDS_PER_SPLIT = 2**31
SPLIT_OFFSET = {"train": 0, "test": SEEDS_PER_SPLIT}
CHECK_STEP = 0.1  # s between collision-checked robot poses
MAX_ATTEMPTS = 12
CACHE_ENV = "MANY_SENSOR_SCENE_CACHE"


def scene_seed(split: str, seed: int) -> int:
    """The scene seed of reset seed ``seed`` ∈ [0, 2³¹) in ``split`` (see module docstring)."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer in [0, 2^31), got {seed!r}")
    if not 0 <= seed < SEEDS_PER_SPLIT:
        raise ValueError(f"seed must be in [0, 2^31), got {seed}")
    return SPLIT_OFFSET[split] + int(seed)


def check_arguments(family: str, difficulty: float) -> None:
    """``ValueError`` naming the argument and its allowed values."""
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {sorted(FAMILIES)}, got {family!r}")
    if (
        isinstance(difficulty, bool)
        or not isinstance(difficulty, int | float)
        or not 0.0 <= difficulty <= 1.0
    ):
        raise ValueError(f"difficulty must be a number in [0, 1], got {difficulty!r}")


@cache
def generator_digest() -> str:
    """Digest of the sources that shape a procedural scene (this package and the gait)."""
    root = Path(__file__).resolve().parents[3]
    here = Path(__file__).resolve().parent
    files = sorted(here.glob("*.py")) + [
        root / "envs" / "scenes" / name
        for name in ("motion.py", "trajectory.py", "geometry.py", "scene.py")
    ]
    return files_digest(root, files)


def cache_dir() -> Path:
    """Folder of cached scene files: ``$MANY_SENSOR_SCENE_CACHE``, else
    ``~/.cache/many_sensor/scenes``."""
    configured = os.environ.get(CACHE_ENV)
    return Path(configured) if configured else Path.home() / ".cache" / "many_sensor" / "scenes"


def scene_key(family: str, split: str, seed: int, difficulty: float) -> str:
    """Content key of a scene: the hex digest of its arguments and the generator's sources."""
    check_arguments(family, difficulty)
    spec = [family, scene_seed(split, seed), round(float(difficulty), 3), generator_digest()]
    return hashlib.sha256(json.dumps(spec).encode()).hexdigest()[:24]


def scene_name(family: str, split: str, seed: int) -> str:
    return f"{family}_{split}_{seed}"


def draw_scene(family: str, split: str, seed: int, difficulty: float = 0.5) -> Scene:
    """Generate and check a scene (no cache; see :func:`scene_file` for the cached path)."""
    check_arguments(family, difficulty)
    entropy = [zlib.crc32(family.encode()), scene_seed(split, seed), round(1000 * difficulty)]
    rng = np.random.default_rng(entropy)
    last = None
    for _ in range(MAX_ATTEMPTS):
        draft = FAMILIES[family](rng, float(difficulty))
        description = (
            f"Procedural '{family}' scene {seed} of the {split} split at difficulty "
            f"{difficulty:g}; parameters {json.dumps(draft.parameters, sort_keys=True)}"
        )
        scene = Scene(
            scene_name(family, split, seed),
            description,
            draft.primitives,
            draft.trajectory,
            draft.object_of_interest,
        )
        scene = Scene.from_dict(json.loads(json.dumps(scene.to_dict())))  # as the file holds it
        times = np.arange(0.0, scene.trajectory.duration + 1e-9, CHECK_STEP)
        last = shared_checker().first_collision(scene.primitives, scene.trajectory, times)
        if last is None:
            return scene
    raise RuntimeError(
        f"procedural family {family!r} found no collision-free scene for seed {seed} "
        f"({split}) in {MAX_ATTEMPTS} drafts; last: {last}"
    )


def scene_text(scene: Scene) -> str:
    """The scene file's text (what is cached and compared byte for byte)."""
    return json.dumps(scene.to_dict(), indent=1, sort_keys=True) + "\n"


_MEMORY: dict[str, Path] = {}


def scene_file(family: str, split: str, seed: int, difficulty: float = 0.5) -> Path:
    """Path of the cached scene file, generated (and written atomically) on first use."""
    key = scene_key(family, split, seed, difficulty)
    path = _MEMORY.get(key)
    if path is not None and path.is_file():
        return path
    path = cache_dir() / f"{scene_name(family, split, seed)}-{key}.json"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, scene_text(draw_scene(family, split, seed, difficulty)))
    _MEMORY[key] = path
    return path
