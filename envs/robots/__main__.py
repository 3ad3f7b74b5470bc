"""``python -m envs.robots describe URDF [--output robot.yaml]``: draft a robot description.

The draft goes to standard output (or ``--output``) and what was guessed to standard error;
it is a starting point to check and edit, then validate with ``python -m envs.robots check``.
``URDF`` may be a path or ``pybullet_data:aliengo/aliengo.urdf`` (the installed package).
``python -m envs.robots stand robot.yaml [--posture NAME]`` prints the scene-file ``robot`` entry
(base pose and joint angles) that stands the robot on z = 0 in a posture.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from envs.robots.description import load_description, resolve_urdf
from envs.robots.draft import draft_description, draft_yaml


def _describe(args: argparse.Namespace) -> None:
    urdf = resolve_urdf(args.urdf, Path.cwd())
    draft = draft_description(urdf, args.output)
    text = draft_yaml(draft)
    for note in draft.notes:
        print(f"guessed: {note}", file=sys.stderr)
    if args.output is None:
        sys.stdout.write(text)
        return
    from envs.atomic_files import write_text_atomic

    write_text_atomic(args.output, text)
    load_description(args.output)  # the draft must load as written
    print(f"wrote {args.output}", file=sys.stderr)


def _check(args: argparse.Namespace) -> None:
    description = load_description(args.description)
    print(
        f"{args.description}: {description.name}, {len(description.limbs)} limbs, postures "
        f"{sorted(description.postures)}, digest {description.digest()[:16]}"
    )


def _stand(args: argparse.Namespace) -> None:
    import json

    from envs.robot import Robot
    from envs.robots.posing import standing_pose

    description = load_description(args.description)
    posture = args.posture or description.reference_posture
    with Robot(description) as robot:
        position, quaternion, angles = standing_pose(robot, posture)
    entry = {
        "base_position": [round(float(v), 6) for v in position],
        "base_quaternion": [round(float(v), 9) for v in quaternion],
        "posture": angles,
    }
    print(json.dumps(entry, indent=2))


def main(argv: Sequence[str] | None = None) -> None:
    top = argparse.ArgumentParser(prog="python -m envs.robots", description=__doc__.splitlines()[0])
    sub = top.add_subparsers(dest="command", required=True)
    describe = sub.add_parser("describe", help="draft a description from a URDF")
    describe.add_argument("urdf", help="URDF file or pybullet_data:RELATIVE/PATH.urdf")
    describe.add_argument("--output", type=Path, help="write here (default: standard output)")
    describe.set_defaults(handler=_describe)
    check = sub.add_parser("check", help="validate a description file")
    check.add_argument("description", type=Path)
    check.set_defaults(handler=_check)
    stand = sub.add_parser("stand", help="print a scene 'robot' entry standing in a posture")
    stand.add_argument("description", type=Path)
    stand.add_argument("--posture", help="default: the reference posture")
    stand.set_defaults(handler=_stand)
    args = top.parse_args(argv)
    try:
        args.handler(args)
    except (ValueError, FileNotFoundError) as error:
        top.exit(2, f"error: {error}\n")


if __name__ == "__main__":
    main()
