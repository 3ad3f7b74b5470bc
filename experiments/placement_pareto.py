"""[P] Fig. 6: initial and final NSGA-II populations, the Pareto front and the baseline designs.

``python -m experiments.placement_pareto [--quick] [--seed S] [--out DIR]`` writes
``results/placement_pareto[_quick]/``: ``front.csv``, ``populations.csv``, ``baselines.csv``,
``pareto.png`` and ``summary.md``: our best final-population coverage at each baseline's sensor
count or fewer, among designs with 100 % task coverage and among all, against the baseline's.
"""

from __future__ import annotations

import numpy as np

from envs.result_files import markdown_table, save_figure, write_csv, write_text
from experiments.placement_common import (
    baselines,
    ensure_run,
    evaluate,
    output_dir,
    parser,
    robot_arg,
    run_folder,
    settings,
)
from placement.plotting import front_figure
from placement.runs import RunSpec


def main(argv: list[str] | None = None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    out = output_dir(args.out, "placement_pareto", args.quick)
    spec = RunSpec(settings(args), robot=robot_arg(args))
    info, populations = ensure_run(run_folder(out, "symmetric", spec.settings), spec)
    pipeline = spec.pipeline()
    try:
        initial = _count_coverage(pipeline, populations["initial_x"])
        final = _count_coverage(pipeline, populations["x"])
    finally:
        pipeline.close()
    # NaN task coverage (tasks without task points) meets the task constraint vacuously.
    front = _best_per_count(final[~(final[:, 2] < 1.0)])
    any_front = _best_per_count(final)
    config = spec.config()
    designs = baselines(config)
    results = evaluate(designs, config.optimisation_tasks, config) if designs else []
    rows = []
    for design, result in zip(designs, results, strict=True):
        n, sphere = design.n_sensors, float(result.sphere[0])
        feasible, anything = _best_at_most(front, n), _best_at_most(any_front, n)
        rows.append(
            {
                "design": design.name,
                "n_sensors": n,
                "sphere_%": round(100 * sphere, 2),
                "task_%": round(100 * float(result.task[0]), 2),
                "ours_task100_sphere_%": round(100 * feasible, 2),
                "ours_any_sphere_%": round(100 * anything, 2),
                "ours_task100_at_least_as_high": bool(feasible >= sphere),
            }
        )
    if rows:
        write_csv(out / "baselines.csv", rows, list(rows[0]))
    write_csv(
        out / "front.csv",
        [{"n_sensors": int(n), "sphere_%": round(100 * s, 3)} for n, s in front],
        ["n_sensors", "sphere_%"],
    )
    population_rows = [
        {"population": name, "n_sensors": int(n), "sphere_%": 100 * s, "task_%": 100 * t}
        for name, data in (("initial", initial), ("final", final))
        for n, s, t in data
    ]
    write_csv(out / "populations.csv", population_rows, list(population_rows[0]))
    figure = front_figure(
        initial[:, :2] * [1, 100],
        final[:, :2] * [1, 100],
        {
            "our front (100 % task coverage)": front * [1, 100],
            "our front (any task coverage)": any_front * [1, 100],
        },
        {r["design"]: (r["n_sensors"], r["sphere_%"]) for r in rows},
    )
    save_figure(figure, out / "pareto.png")
    text = [
        "# Pareto front and baselines ([P] Fig. 6)\n",
        f"Run: population {spec.settings.pop_size}, {spec.settings.generations} generations, "
        f"seed {spec.settings.seed}; wall time {info['wall_seconds']:.1f} s "
        f"(load average before {info['load_average_before'][0]:.2f}). "
        f"{info['n_candidates']} candidates, {info['n_parents']} parents.\n",
        "Front (final population, designs with 100 % task coverage):\n",
        markdown_table(
            [{"n_sensors": int(n), "sphere_%": f"{100 * s:.2f}"} for n, s in front],
            ["n_sensors", "sphere_%"],
        ),
        "\nBaselines (all tasks' expectation) against our front at the same or fewer sensors:\n",
        markdown_table(rows) if rows else "(none: the baselines exist for the shipped robot only)",
    ]
    write_text(out / "summary.md", "\n".join(text))
    print("\n".join(text))


def _best_per_count(rows: np.ndarray) -> np.ndarray:
    """(M, 2) sensor count and best sphere coverage per count of (N, 3) rows."""
    counts = np.unique(rows[:, 0])
    return np.array([[n, rows[rows[:, 0] == n, 1].max()] for n in counts]).reshape(-1, 2)


def _best_at_most(front: np.ndarray, count: int) -> float:
    """Best coverage with at most ``count`` sensors (NaN if the front has none that small)."""
    eligible = front[front[:, 0] <= count, 1]
    return float(eligible.max()) if len(eligible) else float("nan")


def _count_coverage(pipeline, x: np.ndarray) -> np.ndarray:
    """(N, 3): sensor count, sphere coverage and task coverage (NaN: no task points) of
    variables (N, n_var)."""
    counts, result = pipeline.problem.coverage(x)
    return np.column_stack([counts, result.sphere, result.task])


if __name__ == "__main__":
    main()
