"""Command line: ``python -m placement {candidates,optimize,select} ...``.

- ``candidates``: print the candidate and parent counts, save a picture of them on the robot and
  of each optimisation task's configurations ([P] Figs. 2-3).
- ``optimize``: NSGA-II on objective (2), checkpointed; ``--resume`` continues a killed run (a
  checkpoint made from another config, other tasks or other code is refused); over an existing
  checkpoint it refuses to start without ``--resume`` or ``--fresh`` (discard it).

``--robot robot.yaml`` (a robot description, see :mod:`envs.robots`) places sensors on another
robot; without ``--config`` everything then comes from the description.
- ``select``: pick the design with ``--sensors`` (default 20) from a run's front (with
  ``--at-most``: the one with the most sensors up to that count), write it; the design file
  refers to the run's robot description by a relative path and its digest.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from envs.cli_types import existing_file, non_negative_int, positive_int
from envs.design import save_design
from envs.result_files import results_dir, save_figure
from envs.robots.posing import standing_pose
from placement.config import load_config
from placement.optimize import RunSettings
from placement.pipeline import build, design_from_solution
from placement.plotting import configurations_figure, sensors_figure, world_poses
from placement.runs import CHECKPOINT, RunSpec, execute, load_run
from placement.select import pick_by_count
from placement.tasks import POSTURE_PREFIX, TASK_DIR


def _candidates(args: argparse.Namespace) -> None:
    config = load_config(args.config, args.robot)
    pipeline = build(config)
    try:
        out = args.out if args.out is not None else results_dir("placement_candidates")
        out.mkdir(parents=True, exist_ok=True)
        c = pipeline.candidates
        description = pipeline.robot.require_description()
        posture = "stand" if "stand" in description.postures else config.reference_posture
        standing_pose(pipeline.robot, posture)
        positions, directions = world_poses(
            pipeline.robot,
            [x.link for x in c],
            np.array([x.position for x in c]),
            np.array([x.base_rotation for x in c]),
        )
        figure = sensors_figure(
            pipeline.robot, positions, directions, f"{len(c)} candidate sensors"
        )
        save_figure(figure, out / "candidates.png")
        for task in pipeline.tasks:
            figure = configurations_figure(pipeline.robot, task)
            save_figure(figure, out / f"task_{task.name.replace(':', '_')}.png")
        print("\n".join(pipeline.report()))
        print(f"candidates={len(c)} parents={pipeline.symmetry.n_parents} -> {out}")
    finally:
        pipeline.close()


def _optimize(args: argparse.Namespace) -> None:
    spec = RunSpec(
        settings=RunSettings(args.pop, args.generations, args.seed, args.checkpoint_every),
        config_path=str(args.config.resolve()) if args.config is not None else None,
        tasks=tuple(args.tasks) if args.tasks else None,
        symmetric=not args.no_symmetry,
        robot=str(args.robot.resolve()) if args.robot is not None else None,
    )
    if args.fresh:
        for name in (CHECKPOINT, "run.json"):
            (args.out / name).unlink(missing_ok=True)
    result = execute(spec, args.out, resume=args.resume)
    print(f"generations={result.generations} wall_seconds={result.seconds:.1f} -> {args.out}")


def _select(args: argparse.Namespace) -> None:
    spec, info, populations = load_run(args.run)
    pipeline = spec.pipeline()
    try:
        index = pick_by_count(populations["f"], args.sensors, at_most=args.at_most)
        x = populations["x"][index]
        counts, coverage = pipeline.problem.coverage(x[None])
        metadata = {
            "source": "placement NSGA-II front, picked by sensor count",
            "command": info["command"],
            "select_command": (
                f"python -m placement select --run {args.run} --sensors {args.sensors}"
            ),
            "seed": info["settings"]["seed"],
            "settings": info["settings"],
            "tasks": list(pipeline.model.task_names),
            "sphere_coverage": float(coverage.sphere[0]),
            "task_coverage": float(coverage.task[0]),
            "sphere_per_task": coverage.sphere_per_task[0].tolist(),
            "task_per_task": [None if np.isnan(v) else float(v) for v in coverage.task_per_task[0]],
        }
        design = design_from_solution(pipeline, x, f"nsga2-{int(counts[0])}", metadata)
        path = save_design(design, args.output)
        print(
            f"sensors={design.n_sensors} sphere={coverage.sphere[0]:.4f} "
            f"task={'n/a' if np.isnan(coverage.task[0]) else f'{coverage.task[0]:.4f}'} -> {path}"
        )
    finally:
        pipeline.close()


def _task(text: str) -> str:
    """A shipped task name, ``posture:NAME`` or a task file (``.json``)."""
    if text.startswith(POSTURE_PREFIX):
        return text  # the posture is checked against the robot's description when built
    if text.endswith(".json"):
        if not Path(text).is_file():
            raise argparse.ArgumentTypeError(f"no such task file: {text!r}")
        return text
    shipped = sorted(p.stem for p in TASK_DIR.glob("*.json"))
    if text not in shipped:
        raise argparse.ArgumentTypeError(
            f"must be a task file (.json), posture:NAME or one of {shipped}, got {text!r}"
        )
    return text


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="python -m placement", description=__doc__.splitlines()[0])
    sub = top.add_subparsers(dest="command", required=True)
    candidates = sub.add_parser("candidates", help="count and draw the candidate sensors")
    config_help = "placement config JSON (default: shipped; with --robot: all from it)"
    robot_help = "robot description YAML/JSON (default: the config's robot, else shipped)"
    candidates.add_argument("--config", type=existing_file, help=config_help)
    candidates.add_argument("--robot", type=existing_file, help=robot_help)
    candidates.add_argument("--out", type=Path, help="default results/placement_candidates")
    candidates.set_defaults(handler=_candidates)
    optimize = sub.add_parser("optimize", help="run NSGA-II")
    optimize.add_argument("--config", type=existing_file, help=config_help)
    optimize.add_argument("--robot", type=existing_file, help=robot_help)
    optimize.add_argument("--pop", type=positive_int, default=300)
    optimize.add_argument("--generations", type=positive_int, default=1500)
    optimize.add_argument("--seed", type=non_negative_int, default=1)
    optimize.add_argument("--checkpoint-every", type=positive_int, default=50)
    optimize.add_argument(
        "--tasks", nargs="+", type=_task, help="task names or files (default: optimisation tasks)"
    )
    optimize.add_argument("--no-symmetry", action="store_true")
    again = optimize.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="continue from the checkpoint (same inputs and code)"
    )
    again.add_argument(
        "--fresh", action="store_true", help="discard an existing checkpoint and start again"
    )
    optimize.add_argument("--out", type=Path, default=Path("results/placement_run"))
    optimize.set_defaults(handler=_optimize)
    select = sub.add_parser("select", help="write the design with a given sensor count")
    select.add_argument("--run", type=Path, default=Path("results/placement_run"))
    select.add_argument("--sensors", type=positive_int, default=20)
    select.add_argument(
        "--at-most", action="store_true", help="the front design with the most sensors <= --sensors"
    )
    select.add_argument("--output", type=Path, default=Path("results/placement_run/design.json"))
    select.set_defaults(handler=_select)
    return top


def main(argv: Sequence[str] | None = None) -> None:
    top = parser()
    args = top.parse_args(argv)
    if args.command == "optimize":
        checkpoint = args.out / CHECKPOINT
        if args.resume and not checkpoint.is_file():
            top.error(f"--resume: no checkpoint {checkpoint} to resume")
        if checkpoint.is_file() and not (args.resume or args.fresh):
            top.error(
                f"--out {args.out} already holds a checkpoint ({checkpoint}); pass --resume to "
                "continue it or --fresh to discard it and start again"
            )
    if args.command == "select" and not (args.run / "run.json").is_file():
        top.error(f"--run: {args.run} holds no finished run (no run.json)")
    args.handler(args)


if __name__ == "__main__":
    main()
