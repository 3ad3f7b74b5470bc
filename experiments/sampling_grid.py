"""Planner sample sizes: M cameras × F % of pixels, K_max = 1 ([P] Tables 6, 7 and 9).

    python -m experiments.sampling_grid                  # LadderScan, 3 seeds, T = 100
    python -m experiments.sampling_grid --quick          # 15 steps, 2 seeds, half resolution

Ours ([P] Alg. 2) with M ∈ {1, 5, 10, 15, 20} and F ∈ {0.01, 0.1, 1, 10} %, in fixed time
(every step lasts Δt: more samples can only help) and in compute-aware time (a step lasts
t_plan + t_acq with the measured planning time, so large samples make the robot move further
between acquisitions: the reactivity trade-off of [P] Table 6). Writes
``results/sampling_grid/``: summary.csv, summary.md and one heat map per time mode and metric
(entropy reduction per step, SC/S, planning time per step).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.harness import AgentSpec
from experiments.scheduling_common import (
    Condition,
    add_scenes_option,
    parser,
    resolve,
    run_conditions,
    scene_targets,
    write_report,
)
from experiments.scheduling_plots import plot_grid

CAMERAS = (1, 5, 10, 15, 20)  # M
PIXEL_PERCENT = (0.01, 0.1, 1.0, 10.0)  # F, % of a camera's pixels
TIME_MODES = ("fixed", "compute")
METRICS = ("entropy_reduction_per_step", "sc_per_step", "planning_time_per_step")
COLUMNS = (
    "time_mode",
    "M",
    "F_percent",
    "scene",
    "seeds",
    "entropy_reduction_per_step",
    "entropy_reduction_per_step_std",
    "sc_per_step",
    "sc_per_step_std",
    "planning_time_per_step",
)


def conditions(time_modes: Sequence[str]) -> list[Condition]:
    return [
        Condition(
            AgentSpec(
                f"M{m}_F{f:g}_{mode}",
                "ours",
                {"n_sampled_cameras": m, "pixel_fraction": f / 100.0},
            ),
            {"time_mode": mode, "k_max": 1},
            {"time_mode": mode, "M": m, "F_percent": f},
        )
        for mode in time_modes
        for m in CAMERAS
        for f in PIXEL_PERCENT
    ]


def grid_plots(rows: Sequence[Mapping[str, Any]], out: Path) -> None:
    """One M × F heat map per (scene, time mode, metric)."""
    for scene in dict.fromkeys(r["scene"] for r in rows):
        for mode in dict.fromkeys(r["time_mode"] for r in rows):
            mine = {
                (r["M"], r["F_percent"]): r
                for r in rows
                if (r["scene"], r["time_mode"]) == (scene, mode)
            }
            for metric in METRICS:
                values = np.array(
                    [
                        [mine[(m, f)][metric] if (m, f) in mine else np.nan for f in PIXEL_PERCENT]
                        for m in CAMERAS
                    ],
                    dtype=float,
                )
                plot_grid(
                    values,
                    [f"M={m}" for m in CAMERAS],
                    [f"F={f:g}%" for f in PIXEL_PERCENT],
                    f"{scene}, {mode} time: {metric}",
                    out / f"grid_{scene}_{mode}_{metric}.png",
                )


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=3, episode_length=100, quick_length=15)
    add_scenes_option(p, default=["LadderScan"])
    p.add_argument("--time-modes", nargs="+", choices=TIME_MODES, default=list(TIME_MODES))
    args = p.parse_args(argv)
    env_kwargs, seeds, out = resolve(args, "sampling_grid")
    scenes = scene_targets(args.scenes, p)
    _, rows = run_conditions(
        conditions(args.time_modes), scenes, seeds, env_kwargs, out, args.backend
    )
    grid_plots(rows, out)
    write_report(
        out,
        "Planner sample sizes (M × F, K_max = 1)",
        "Ours with M sampled cameras and F % of their pixels per step. In compute-aware time "
        "the measured planning time lengthens each step, so it depends on the machine and its "
        "load (planning_time_per_step is wall time, s).",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )


if __name__ == "__main__":
    main()
