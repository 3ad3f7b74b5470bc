"""Writes the shipped scheduling scenes (geometry + robot motion) as scene files.

    python -m envs.scenes.generate          # rewrites envs/scenes/{ladder_scan,...}.json

- ``ladder_scan``: the robot crawls low in front of a steep ladder whose treads it is too low to
  see; its front-right leg waves up and down (a 1.5 s cycle) so the leg cameras glimpse the treads
  from above. No walls or ceiling: most cameras see nothing in range most of the time.
- ``surprise_valve``: the robot walks past a wall; a valve behind the wall's far end comes into
  view only after about 6.5 s.
- ``stair_climb``: the robot walks up five steps onto a platform strewn with rubble.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from envs.scenes.geometry import Primitive
from envs.scenes.motion import CrawlGait, LegWave
from envs.scenes.scene import Scene
from envs.scenes.trajectory import Trajectory

SCENE_DIR = Path(__file__).parent
GROUND = Primitive("box", (14.0, 14.0, 0.1), (0.0, 0.0, -0.05), (0.0, 0.0, 0.0), "ground")


def _box(size: Sequence[float], position: Sequence[float], label: str, yaw: float = 0.0):
    return Primitive("box", tuple(size), tuple(position), (0.0, 0.0, yaw), label)


def ladder_scan() -> Scene:
    rise, run, first_x = 0.3, 0.2, 1.0  # a 56° ladder
    parts = [GROUND]
    for i in range(5):
        parts.append(_box((0.22, 0.9, 0.04), (first_x + run * i, 0.0, 0.35 + rise * i), "ladder"))
    slope = np.arctan2(rise, run)
    length = 5 * np.hypot(rise, run) + 0.3
    centre = (first_x + 2 * run, 0.0, 0.35 + 2 * rise)
    for side in (-1, 1):
        parts.append(
            Primitive(
                "box",
                (length, 0.05, 0.1),
                (centre[0], side * 0.475, centre[2]),
                (0.0, -float(slope), 0.0),
                "ladder",
            )
        )
    return _scene(
        "ladder_scan",
        "Low crawl in front of a steep ladder; the front-right leg waves so its cameras see "
        "the treads from above. No walls or ceiling.",
        parts,
        LegWave().trajectory(),
    )


def surprise_valve() -> Scene:
    parts = [
        GROUND,
        _box((4.6, 0.2, 1.2), (1.3, 1.2, 0.6), "wall"),
        Primitive("cylinder", (0.15, 0.08), (4.4, 1.8, 0.35), (np.pi / 2, 0.0, 0.0), "valve"),
        _box((0.34, 0.04, 0.04), (4.4, 1.76, 0.35), "valve"),
        _box((0.04, 0.04, 0.34), (4.4, 1.76, 0.35), "valve"),
        _box((0.1, 0.1, 0.35), (4.4, 1.9, 0.175), "post"),
    ]
    return _scene(
        "surprise_valve",
        "Walk along +x past a wall; a valve hidden behind the wall's far end becomes visible "
        "part-way through.",
        parts,
        CrawlGait(duration=16.0).trajectory(),
        object_of_interest="valve",
    )


def stair_climb(seed: int = 0) -> Scene:
    rise, run, first_x, width = 0.12, 0.35, 1.5, 1.6
    parts = [GROUND]
    for i in range(5):
        h = rise * (i + 1)
        parts.append(_box((run, width, h), (first_x + run * (i + 0.5), 0.0, h / 2), "stairs"))
    top = 5 * rise
    platform_x = first_x + 5 * run
    parts.append(_box((3.0, width, top), (platform_x + 1.5, 0.0, top / 2), "platform"))
    rng = np.random.default_rng(seed)
    for _ in range(12):
        size = rng.uniform(0.08, 0.3, 3)
        x = rng.uniform(platform_x + 0.4, platform_x + 2.8)
        y = rng.uniform(-0.7, 0.7)
        parts.append(
            _box(size, (x, y, top + size[2] / 2), "rubble", yaw=float(rng.uniform(0, np.pi)))
        )
    front_feet_ahead = 0.95  # m from the base to the front feet in the stand posture

    def climb(x: float) -> float:
        return top * float(np.clip((x + front_feet_ahead - first_x) / (5 * run), 0.0, 1.0))

    return _scene(
        "stair_climb",
        "Walk up five steps onto a platform strewn with rubble; the legs occlude some cameras.",
        parts,
        CrawlGait(duration=16.0, height_profile=climb).trajectory(),
    )


def _scene(
    name: str,
    description: str,
    parts: Sequence[Primitive],
    trajectory: Trajectory,
    object_of_interest: str | None = None,
) -> Scene:
    return Scene(name, description, tuple(parts), trajectory, object_of_interest)


def write_scene(scene: Scene, folder: Path = SCENE_DIR) -> Path:
    path = folder / f"{scene.name}.json"
    path.write_text(json.dumps(scene.to_dict(), indent=1) + "\n")
    return path


def main() -> None:
    for make in (ladder_scan, surprise_valve, stair_climb):
        print(f"wrote {write_scene(make())}")


if __name__ == "__main__":
    main()
