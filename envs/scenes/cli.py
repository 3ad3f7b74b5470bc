"""``python -m envs.scenes``: write a starter scene, check a scene file, draw it.

    python -m envs.scenes new my_corridor                 # writes my_corridor.json
    python -m envs.scenes check my_corridor.json          # validation + physical checks
    python -m envs.scenes show my_corridor.json -o my_corridor.png

``check`` loads the file as the scheduling environment does (strict keys, the robot's joints),
runs :func:`envs.scenes.checks.check_scene` with the environment's map size and episode
duration (T × Δt, settable) and the default design's cameras (or ``--design``), prints every
finding and exits with status 1 if any is an error (0 otherwise, warnings included). ``show``
draws the geometry from above and from the side with the base path and the object of interest.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from envs.atomic_files import write_text_atomic
from envs.design import load_design
from envs.rig import CameraRig, default_design_path
from envs.robot import POSTURES
from envs.scenes.checks import check_scene
from envs.scenes.scene import Scene, load_scene
from envs.scenes.scene_motion import robot_description
from envs.scheduling.config import default_config

STARTER_SPEED = 0.25  # m/s along +x, the shipped scenes' walking speed
VIEW_MARGIN = 1.5  # m shown around the base path and the object of interest


def starter_scene(name: str) -> dict[str, Any]:
    """A small valid scene: the shipped robot walks 2.5 m along +x in 10 s (the default
    episode, T × Δt = 100 × 0.1 s) past a wall with a valve behind its far end. The legs keep
    the ``stand`` posture: replace the keyframes with a gait's to make it walk."""
    stand = POSTURES["stand"]
    joints = sorted(stand.joint_angles)
    angles = [round(stand.joint_angles[j], 6) for j in joints]
    height = round(stand.base_height, 6)
    return {
        "schema_version": 1,
        "name": name,
        "description": "Starter scene: walk past a wall; a valve behind its far end.",
        "geometry": [
            {"kind": "box", "size": [14, 14, 0.1], "position": [0, 0, -0.05], "label": "ground"},
            {"kind": "box", "size": [3, 0.2, 1.2], "position": [1.2, 1.2, 0.6], "label": "wall"},
            {
                "kind": "cylinder",
                "radius": 0.15,
                "height": 0.08,
                "position": [3.0, 1.8, 0.35],
                "rpy": [1.5708, 0, 0],
                "label": "valve",
            },
        ],
        "trajectory": {
            "cyclic": False,
            "joint_names": joints,
            "keyframes": [
                {
                    "time": t,
                    "base_position": [STARTER_SPEED * t, 0.0, height],
                    "base_quaternion": [0, 0, 0, 1],
                    "joint_angles": angles,
                }
                for t in (0.0, 10.0)
            ],
        },
        "object_of_interest": "valve",
    }


def _new(args: argparse.Namespace) -> int:
    path = args.output or Path(f"{args.name}.json")
    if path.exists() and not args.force:
        print(f"{path} exists; pass --force to overwrite it", file=sys.stderr)
        return 2
    write_text_atomic(path, json.dumps(starter_scene(args.name), indent=2) + "\n")
    print(f"wrote {path}; check it with: python -m envs.scenes check {path}")
    return 0


def _check(args: argparse.Namespace) -> int:
    rig = CameraRig(load_design(args.design or default_design_path()))
    try:
        try:
            # A scene's motion is generated for the design's robot.
            scene = load_scene(args.file, rig.robot.joint_names, robot_description(rig.robot))
        except (ValueError, FileNotFoundError) as exc:
            print(f"error: {exc}")
            return 1

        def camera_centres(time: float) -> np.ndarray:
            scene.apply(rig.robot, time)
            return rig.camera_poses()[0]

        duration = args.episode_length * args.step_time
        findings = check_scene(scene, camera_centres, args.map_size, duration)
    finally:
        rig.close()
    for finding in findings:
        print(f"{args.file}: {finding}")
    errors = sum(f.severity == "error" for f in findings)
    trajectory = scene.trajectory
    print(
        f"{args.file}: scene {scene.name!r}, {len(scene.primitives)} solids, "
        f"{len(trajectory.times)} keyframes over {trajectory.duration:g} s; episode "
        f"{args.episode_length} × {args.step_time:g} s = {duration:g} s: {errors} errors, "
        f"{len(findings) - errors} warnings"
    )
    return 1 if errors else 0


def _draw(axes, scene: Scene, drop: int) -> None:  # noqa: ANN001 - a matplotlib Axes
    """Draw ``scene`` projected along world axis ``drop`` (2: top view, 1: side view)."""
    from matplotlib.patches import Polygon
    from scipy.spatial import ConvexHull

    keep = [a for a in range(3) if a != drop]
    for primitive in scene.primitives:
        points = primitive.mesh().vertices[:, keep]
        hull = points[ConvexHull(points).vertices]
        special = primitive.label == scene.object_of_interest
        axes.add_patch(
            Polygon(
                hull,
                closed=True,
                facecolor="tab:red" if special else "0.8",
                edgecolor="tab:red" if special else "0.4",
                alpha=0.9 if special else 0.5,
                label=f"object of interest ({primitive.label})" if special else None,
            )
        )
    trajectory = scene.trajectory
    times = np.linspace(0.0, trajectory.duration, 200)
    path = np.array([trajectory.at(float(t)).base_position for t in times])[:, keep]
    axes.plot(path[:, 0], path[:, 1], color="tab:blue", label="base path")
    axes.plot(*path[0], "o", color="tab:green", label="start")
    axes.plot(*path[-1], "s", color="tab:blue", label="end")
    # The view: the base path and the object of interest with VIEW_MARGIN around them (a
    # ground plate would otherwise shrink everything else to a dot).
    shown = [path]
    if scene.object_of_interest is not None:
        for primitive in scene.object_primitives(scene.object_of_interest):
            shown.append(primitive.mesh().vertices[:, keep])
    low = np.min([s.min(axis=0) for s in shown], axis=0) - VIEW_MARGIN
    high = np.max([s.max(axis=0) for s in shown], axis=0) + VIEW_MARGIN
    axes.set_xlim(low[0], high[0])
    axes.set_ylim(low[1], high[1])
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]" if drop == 2 else "z [m]")
    axes.set_aspect("equal")


def _show(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    try:
        scene = load_scene(args.file)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}")
        return 1
    figure = Figure(figsize=(12, 6), layout="constrained")
    top, side = figure.subplots(1, 2)
    _draw(top, scene, drop=2)
    _draw(side, scene, drop=1)
    figure.suptitle(f"scene {scene.name!r}")
    top.set_title("top view")
    side.set_title("side view")
    top.legend(fontsize="small", loc="best")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.output, dpi=100)
    print(f"wrote {args.output}")
    return 0


def parser() -> argparse.ArgumentParser:
    config = default_config()
    p = argparse.ArgumentParser(
        prog="python -m envs.scenes",
        description="Write a starter scene, check a scene file, draw it.",
    )
    commands = p.add_subparsers(dest="command", required=True)
    new = commands.add_parser("new", help="write a small valid starter scene")
    new.add_argument("name", help="the scene's name (labels its results)")
    new.add_argument("-o", "--output", type=Path, help="file to write (default NAME.json)")
    new.add_argument("--force", action="store_true", help="overwrite an existing file")
    new.set_defaults(run=_new)
    check = commands.add_parser("check", help="validate a scene file and check it physically")
    check.add_argument("file", help="scene file (or shipped scene name)")
    check.add_argument("--design", help="design file whose robot and cameras to check with")
    check.add_argument("--episode-length", type=int, default=config["episode_length"])
    check.add_argument("--step-time", type=float, default=config["step_time"])
    check.add_argument("--map-size", type=float, default=config["map_size"])
    check.set_defaults(run=_check)
    show = commands.add_parser("show", help="draw a scene (top and side views) as a PNG")
    show.add_argument("file", help="scene file (or shipped scene name)")
    show.add_argument("-o", "--output", type=Path, required=True, help="PNG file to write")
    show.set_defaults(run=_show)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if getattr(args, "episode_length", 1) < 1 or getattr(args, "step_time", 1.0) <= 0:
        parser().error("--episode-length must be >= 1 and --step-time > 0")
    return args.run(args)
