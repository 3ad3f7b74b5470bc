"""[P] Tables 4-5: sensitivity to the optimised tasks (single task; all but one task).

``python -m experiments.placement_sensitivity [--quick] [--seed S] [--sensors N]`` runs NSGA-II
once per task subset, picks from each front the design with ``--sensors`` sensors (or the most
sensors below that the front offers), and evaluates it on all optimisation tasks. Writes
``results/placement_sensitivity/``: ``table4_*.csv``, ``table5_*.csv`` and ``summary.md``.
"""

from __future__ import annotations

from experiments.placement_common import (
    chosen_design,
    coverage_table,
    ensure_run,
    evaluate,
    parser,
    settings,
)
from experiments.results import markdown_table, results_dir, write_csv, write_text
from placement.config import load_config
from placement.runs import RunSpec


def main(argv: list[str] | None = None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    out = results_dir("placement_sensitivity")
    tasks = load_config().optimisation_tasks
    text = ["# Sensitivity to the optimised tasks ([P] Tables 4-5)\n"]
    text.append(
        f"Population {settings(args).pop_size}, {settings(args).generations} generations.\n"
    )
    for label, subsets in (
        ("table4", {"all tasks": tasks} | {f"only {t}": (t,) for t in tasks}),
        (
            "table5",
            {"all tasks": tasks}
            | {f"all but {t}": tuple(u for u in tasks if u != t) for t in tasks},
        ),
    ):
        names, designs = [], []
        for title, subset in subsets.items():
            # All tasks is the default run (tasks=None), the same spec as placement_pareto's.
            every = tuple(subset) == tuple(tasks)
            spec = RunSpec(settings(args), tasks=None if every else tuple(subset))
            folder = out / "runs" / ("all" if every else "_".join(subset))
            _, populations = ensure_run(folder, spec)
            design, count = chosen_design(spec, populations, args.sensors)
            names.append(f"{title} (f_n={count})")
            designs.append(design)
        results = evaluate(designs, tasks)
        for kind in ("sphere", "task"):
            rows = coverage_table(names, results, tasks, kind)
            columns = ["task", *names]
            write_csv(out / f"{label}_{kind}.csv", rows, columns)
            text.append(f"\n## {label}: {kind} coverage (%) of the designs, by evaluated task\n")
            text.append(markdown_table(rows, columns))
    write_text(out / "summary.md", "\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
