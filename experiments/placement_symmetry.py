"""[P] Table 1: NSGA-II with and without the symmetry reformulation, same budget of generations.

``python -m experiments.placement_symmetry [--quick] [--seed S] [--out DIR]`` writes
``results/placement_symmetry[_quick]/``: ``table1.csv``, ``populations.png`` (both final
populations) and ``summary.md`` (variables, wall time, and the ranges of sensor count, spherical
coverage and coverage per sensor in the final population). Coverage per sensor is in percentage
points per sensor (designs with at least one sensor). The two runs go one after the other.
"""

from __future__ import annotations

import numpy as np

from envs.result_files import markdown_table, save_figure, write_csv, write_text
from experiments.placement_common import (
    ensure_run,
    output_dir,
    parser,
    robot_arg,
    run_folder,
    settings,
)
from placement.plotting import populations_figure
from placement.runs import RunSpec

COLUMNS = ("condition", "num_vars", "time_s", "num_sensors", "coverage_%", "coverage_per_sensor")


def main(argv: list[str] | None = None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    out = output_dir(args.out, "placement_symmetry", args.quick)
    rows = []
    scatter: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    # The two runs go one after the other: the table compares their wall times.
    for condition, symmetric in (("ours", True), ("ours no symmetry", False)):
        spec = RunSpec(settings(args), symmetric=symmetric, robot=robot_arg(args))
        folder = run_folder(out, "symmetric" if symmetric else "no_symmetry", spec.settings)
        info, populations = ensure_run(folder, spec)
        pipeline = spec.pipeline()
        try:
            counts, result = pipeline.problem.coverage(populations["x"])
        finally:
            pipeline.close()
        scatter[condition] = (counts, result.sphere)
        sphere = 100 * result.sphere
        per_sensor = sphere[counts > 0] / counts[counts > 0]
        rows.append(
            {
                "condition": condition,
                "num_vars": f"{info['n_parents']}*{info['n_var'] // info['n_parents']}",
                "time_s": round(info["wall_seconds"], 1),
                "num_sensors": f"{counts.min()} to {counts.max()}",
                "coverage_%": f"{sphere.min():.2f} to {sphere.max():.2f}",
                "coverage_per_sensor": f"{_low(per_sensor):.2f} to {_high(per_sensor):.2f}",
                "max_coverage_task100_%": round(
                    float(sphere[np.nan_to_num(result.task) == 1.0].max(initial=0.0)), 2
                ),
            }
        )
    columns = [*COLUMNS, "max_coverage_task100_%"]
    write_csv(out / "table1.csv", rows, columns)
    text = (
        "# Influence of the symmetry reformulation ([P] Table 1)\n\n"
        f"Population {settings(args).pop_size}, {settings(args).generations} "
        f"generations, seed {args.seed}, same settings for both.\n\n"
        + markdown_table(rows, columns)
    )
    save_figure(populations_figure(scatter), out / "populations.png")
    write_text(out / "summary.md", text)
    print(text)


def _low(values: np.ndarray) -> float:
    return float(values.min()) if len(values) else 0.0


def _high(values: np.ndarray) -> float:
    return float(values.max()) if len(values) else 0.0


if __name__ == "__main__":
    main()
