"""Writes the scheduling scenes (geometry + robot motion) as scene files, for any robot.

    python -m envs.scenes.generate          # rewrites envs/scenes/{ladder_scan,...}.json
    python -m envs.scenes.generate --robot aliengo.yaml --out scenes/aliengo

Without ``--robot`` the shipped robot's scenes are rewritten with its own joint-offset motions
(:mod:`envs.scenes.motion`), so the stored files stay exactly as they are (the generator below
would give other joint angles). With ``--robot`` the same geometry gets motion from the gait
generator and IK of :mod:`envs.motion` for the described robot
(:mod:`envs.scenes.scene_motion`): a leg wave at a low stance, a crawl along +x, and a crawl up
the stairs following the scene's own ground.

- ``ladder_scan``: the robot crawls low in front of a steep ladder whose treads it is too low to
  see; its front-right leg waves up and down (a 1.5 s cycle) so the leg cameras glimpse the treads
  from above. No walls or ceiling: most cameras see nothing in range most of the time.
- ``surprise_valve``: the robot walks past a wall; a valve behind the wall's far end comes into
  view only after about 6.5 s.
- ``stair_climb``: the robot walks up five steps onto a platform strewn with rubble.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from envs.atomic_files import write_text_atomic
from envs.motion.gait import GaitSpec, generate
from envs.motion.ik import IKError
from envs.motion.model import MotionModel
from envs.motion.path import Path as BasePath
from envs.motion.terrain import MeshTerrain
from envs.robots.description import load_description
from envs.scenes.geometry import Primitive, scene_mesh
from envs.scenes.motion import CrawlGait, LegWave
from envs.scenes.scene import Scene
from envs.scenes.scene_motion import leg_wave, motion_trajectory
from envs.scenes.trajectory import Trajectory

SCENE_DIR = Path(__file__).parent
GROUND = Primitive("box", (14.0, 14.0, 0.1), (0.0, 0.0, -0.05), (0.0, 0.0, 0.0), "ground")


def _box(size: Sequence[float], position: Sequence[float], label: str, yaw: float = 0.0):
    return Primitive("box", tuple(size), tuple(position), (0.0, 0.0, yaw), label)


def ladder_scan(model: MotionModel | None = None) -> Scene:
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
        LegWave().trajectory() if model is None else _wave(model),
    )


def surprise_valve(model: MotionModel | None = None) -> Scene:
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
        CrawlGait(duration=16.0).trajectory() if model is None else _walk(model, parts),
        object_of_interest="valve",
    )


def stair_climb(model: MotionModel | None = None, seed: int = 0) -> Scene:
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
        CrawlGait(duration=16.0, height_profile=climb).trajectory()
        if model is None
        else _walk(model, parts, length=3.3, crouch=0.8),  # stops before the rubble
    )


def _wave(model: MotionModel) -> Trajectory:
    """The front-right limb waving at a low stance (0.65 of the stance height), as high as it
    reaches: 0.6 of the stance, else 0.5, 0.4, 0.3."""
    xy = model.footholds
    limb = max((k for k in model.limbs if xy[k][1] <= 0), key=lambda k: xy[k][0])
    low = 0.65 * model.stance_height
    for fraction in (0.6, 0.5, 0.4):
        try:
            return leg_wave(model, limb, height=fraction * low, stance_height=low)
        except IKError:
            continue
    return leg_wave(model, limb, height=0.3 * low, stance_height=low)


def _walk(
    model: MotionModel, parts: Sequence[Primitive], length: float = 4.0, crouch: float = 1.0
) -> Trajectory:
    """A crawl along +x for ``length`` m at 0.25 m/s over the scene's own ground, the base at
    ``crouch`` times the stance height (lower leaves the legs reach for stairs)."""
    ground = MeshTerrain(scene_mesh(parts)[0])
    path = BasePath(np.array([[0.0, 0.0], [length, 0.0]]))
    height = crouch * model.stance_height
    spec = GaitSpec("crawl", speed=0.25, step_length=0.2, stance_height=height)
    return motion_trajectory(generate(model, path, ground, spec))


def _scene(
    name: str,
    description: str,
    parts: Sequence[Primitive],
    trajectory: Trajectory,
    object_of_interest: str | None = None,
) -> Scene:
    return Scene(name, description, tuple(parts), trajectory, object_of_interest)


def write_scene(scene: Scene, folder: Path = SCENE_DIR) -> Path:
    """Write ``scene`` as ``folder/<name>.json``, unless the file there already holds the same
    scene (same values, perhaps in an older spelling such as ``base_yaw``): stored files change
    only when their content does."""
    path = folder / f"{scene.name}.json"
    content = scene.to_dict()
    if path.is_file():
        try:
            if Scene.from_dict(json.loads(path.read_text())).to_dict() == content:
                return path
        except ValueError:
            pass  # unreadable as a scene: rewrite it
    return write_text_atomic(path, json.dumps(content, indent=1) + "\n")


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m envs.scenes.generate", description=__doc__)
    parser.add_argument("--robot", type=Path, help="robot description file (YAML or JSON)")
    parser.add_argument("--out", type=Path, help="folder for the scene files (with --robot)")
    args = parser.parse_args(argv)
    if args.robot is None:
        if args.out is not None:
            parser.error("--out needs --robot (the shipped scenes go to envs/scenes)")
        for make in (ladder_scan, surprise_valve, stair_climb):
            print(f"wrote {write_scene(make())}")
        return
    if args.out is None:
        parser.error("--robot needs --out: the shipped scenes in envs/scenes stay as stored")
    try:
        model = MotionModel(load_description(args.robot))
    except (ValueError, FileNotFoundError) as exc:
        parser.error(str(exc))
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        for make in (ladder_scan, surprise_valve, stair_climb):
            try:
                scene = make(model)
            except ValueError as exc:  # out of reach: say which scene, write the others
                print(f"{make.__name__}: not generated for {model.description.name}: {exc}")
                continue
            print(f"wrote {write_scene(scene, args.out)}")
    finally:
        model.close()


if __name__ == "__main__":
    main()
