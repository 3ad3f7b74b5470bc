"""[P] Tables 4-5: sensitivity to the optimised tasks (single task; all but one task).

``python -m experiments.placement_sensitivity [--quick] [--seed S] [--sensors N] [--out DIR]
[--backend ray]`` runs NSGA-II once per task subset (the runs are independent: ``--backend ray``
fans them out; on a cluster, ``--out`` must be on storage every node sees for runs to resume),
picks from each front the design with ``--sensors`` sensors (or the most sensors below that the
front offers), and evaluates it on all optimisation tasks. Writes
``results/placement_sensitivity[_quick]/``: ``table4_*.csv``, ``table5_*.csv``, ``coverage.png``
(each design's overall coverage) and ``summary.md``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from envs.result_files import markdown_table, save_figure, write_csv, write_text
from experiments.backends import map_tasks
from experiments.placement_common import (
    chosen_design,
    coverage_table,
    ensure_run,
    evaluate,
    output_dir,
    parser,
    robot_arg,
    run_folder,
    settings,
)
from placement.config import load_config
from placement.plotting import coverage_bars_figure
from placement.runs import RunSpec

RunTask = tuple[RunSpec, Path]


def _run(task: RunTask) -> dict[str, np.ndarray]:
    """Populations of one stored, resumed or new run (a task of :func:`map_tasks`)."""
    spec, folder = task
    return ensure_run(folder, spec)[1]


def main(argv: list[str] | None = None) -> None:
    args = parser(__doc__.splitlines()[0], sensors=True, backend=True).parse_args(argv)
    out = output_dir(args.out, "placement_sensitivity", args.quick).resolve()
    config = load_config(None, robot_arg(args))
    tasks = config.optimisation_tasks
    tables = {
        "table4": {"all tasks": tasks} | {f"only {t}": (t,) for t in tasks},
        "table5": {"all tasks": tasks}
        | {f"all but {t}": tuple(u for u in tasks if u != t) for t in tasks},
    }
    runs: dict[tuple[str, ...], RunTask] = {}
    for subsets in tables.values():
        for subset in subsets.values():
            # All tasks is the default run (tasks=None), the same spec as placement_pareto's.
            every = tuple(subset) == tuple(tasks)
            spec = RunSpec(
                settings(args), tasks=None if every else tuple(subset), robot=robot_arg(args)
            )
            label = "all" if every else "_".join(subset)
            runs[tuple(subset)] = (spec, run_folder(out, label, spec.settings))
    populations = dict(map_tasks(_run, list(runs.values()), args.backend))
    text = ["# Sensitivity to the optimised tasks ([P] Tables 4-5)\n"]
    text.append(
        f"Population {settings(args).pop_size}, {settings(args).generations} generations, "
        f"seed {args.seed}.\n"
    )
    overall: dict[str, tuple[float, float]] = {}
    for label, subsets in tables.items():
        names, designs = [], []
        for title, subset in subsets.items():
            task = runs[tuple(subset)]
            design, count = chosen_design(task[0], populations[task], args.sensors)
            names.append(f"{title} (f_n={count})")
            designs.append(design)
        results = evaluate(designs, tasks, config)
        for name, result in zip(names, results, strict=True):
            overall[name] = (float(result.sphere[0]), float(result.task[0]))
        for kind in ("sphere", "task"):
            rows = coverage_table(names, results, tasks, kind)
            columns = ["task", *names]
            write_csv(out / f"{label}_{kind}.csv", rows, columns)
            text.append(f"\n## {label}: {kind} coverage (%) of the designs, by evaluated task\n")
            text.append(markdown_table(rows, columns))
    save_figure(coverage_bars_figure(overall), out / "coverage.png")
    write_text(out / "summary.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
