"""[P] Tables 2-3: coverage of the chosen design against the baselines, optimised and new tasks.

``python -m experiments.placement_coverage [--design PATH] [--robot R.yaml] [--out DIR]`` writes
``results/placement_coverage/``: ``table2_sphere.csv``, ``table2_task.csv``, ``table3_sphere.csv``
and ``summary.md``. The chosen design defaults to the shipped one
(``envs/assets/default_design.json``, made by the paper-scale run); ``--design`` takes another
design file (``--robot`` with it for a design of another robot; no baselines then). Per-task
values average a task's configurations; "All" is the expectation over tasks (spherical) or the
pooled task points (task coverage); "n/a" marks tasks without points.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from envs.cli_types import existing_file
from envs.design import load_design
from envs.result_files import markdown_table, save_figure, write_csv, write_text
from envs.rig import default_design_path
from envs.robot import Robot
from envs.robots.posing import standing_pose
from experiments.placement_common import baselines, coverage_table, evaluate, output_dir
from placement.config import load_config
from placement.plotting import sensors_figure, world_poses


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--design", type=existing_file, default=default_design_path())
    parser.add_argument("--robot", type=existing_file, help="robot description (default: shipped)")
    parser.add_argument("--out", type=Path, default=None, help="default results/<name>")
    args = parser.parse_args(argv)
    out = output_dir(args.out, "placement_coverage")
    config = load_config(None, args.robot)
    chosen = load_design(args.design)
    designs = [chosen, *baselines(config)]
    names = [f"ours (f_n={chosen.n_sensors})"] + [
        f"{d.name} (f_n={d.n_sensors})" for d in designs[1:]
    ]
    text = ["# Coverage of the chosen design and the baselines ([P] Tables 2-3)\n"]
    text.append(f"Chosen design: {args.design} ({chosen.metadata.get('command', 'no command')}).\n")
    for label, tasks, kinds in (
        ("table2", config.optimisation_tasks, ("sphere", "task")),
        ("table3", config.evaluation_tasks, ("sphere",)),
    ):
        if not tasks:
            continue
        results = evaluate(designs, tasks, config)
        for kind in kinds:
            rows = coverage_table(names, results, tasks, kind)
            columns = ["task", *names]
            write_csv(out / f"{label}_{kind}.csv", rows, columns)
            title = "optimised" if label == "table2" else "new (evaluation)"
            text.append(f"\n## {label}: {kind} coverage (%) on {title} tasks\n")
            text.append(markdown_table(rows, columns))
    with Robot(config.robot) as robot:
        postures = robot.require_description().postures
        standing_pose(robot, "stand" if "stand" in postures else config.reference_posture)
        positions, directions = world_poses(
            robot,
            [s.link for s in chosen.sensors],
            np.array([s.position for s in chosen.sensors]),
            np.array([s.rotation for s in chosen.sensors]),
        )
        title = f"{chosen.name}: {chosen.n_sensors} sensors"
        save_figure(sensors_figure(robot, positions, directions, title), out / "design.png")
    write_text(out / "summary.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
