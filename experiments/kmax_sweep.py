"""Cameras acquired per step: K_max ∈ {1, 5, 10, 15, 20} in compute-aware time ([P] Table 8,
Fig. 19).

    python -m experiments.kmax_sweep                 # LadderScan, 3 seeds, 30 s per episode
    python -m experiments.kmax_sweep --quick         # 20 s, 2 seeds, half resolution

Ours with M = 20 and F = 1 % in compute-aware time: a step lasts t_plan + K_max·t_acq
(t_acq = 0.45 s, [P] Table 8), so more cameras per step mean fewer, slower steps. Each K_max
runs for the same simulated duration (steps = ⌈duration / (K_max·t_acq)⌉) and is compared per
simulated second: the table gives the entropy reduction reached at a quarter, half and all of
the duration, and ``curves_time.png`` is [P] Fig. 19. Writes ``results/kmax_sweep/``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from envs.cli_types import positive_float
from experiments.harness import AgentSpec, RunResult
from experiments.scheduling_common import (
    Condition,
    add_scenes_option,
    parser,
    resolve,
    run_conditions,
    runs_of,
    scene_targets,
    write_report,
)

K_MAX = (1, 5, 10, 15, 20)
ACQUISITION = 0.45  # s per camera, the env's compute-aware default ([P] Table 8)
CHECKPOINTS = (0.25, 0.5, 1.0)  # shares of the duration at which the reduction is read
QUICK_DURATION = 20.0  # s (K_max = 20 completes two 9 s steps)


def conditions(duration: float) -> list[Condition]:
    return [
        Condition(
            AgentSpec(f"ours_K{k}", "ours", {"n_sampled_cameras": 20, "pixel_fraction": 0.01}),
            {
                "k_max": k,
                "time_mode": "compute",
                "episode_length": math.ceil(duration / (k * ACQUISITION)),
            },
            {"K_max": k},
        )
        for k in K_MAX
    ]


def reduction_at(run: RunResult, time: float) -> float:
    """Entropy reduction (bits) since the start, reached by simulated ``time`` (s)."""
    initial = run.entropy_reduction_per_step + run.ig_per_step  # H_0
    times = np.concatenate([[0.0], run.sim_time])
    entropy = np.concatenate([[initial], run.map_entropy])
    # The map only changes at steps: take the last value at or before ``time``.
    return float(initial - entropy[np.searchsorted(times, time, side="right") - 1])


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=3, episode_length=None, quick_length=None)
    add_scenes_option(p, default=["LadderScan"])
    p.add_argument(
        "--duration", type=positive_float, default=30.0, help="simulated seconds per episode"
    )
    args = p.parse_args(argv)
    env_kwargs, seeds, out = resolve(args, "kmax_sweep")
    duration = QUICK_DURATION if args.quick else args.duration
    scenes = scene_targets(args.scenes, p)
    results, rows = run_conditions(
        conditions(duration), scenes, seeds, env_kwargs, out, args.backend
    )
    columns = ["K_max", "scene", "seeds"]
    for share in CHECKPOINTS:
        column = f"reduction_at_{share * duration:g}s"
        columns += [column, f"{column}_std"]
        for row in rows:
            values = [reduction_at(r, share * duration) for r in runs_of(results, row)]
            row[column], row[f"{column}_std"] = float(np.mean(values)), float(np.std(values))
    columns += ["sc_per_step", "planning_time_per_step"]
    write_report(
        out,
        "Cameras per step (K_max) in compute-aware time",
        f"Ours (M = 20, F = 1 %); each K_max runs {duration:g} simulated seconds. "
        "`reduction_at_Xs`: entropy reduction (bits) reached by X simulated seconds.",
        rows,
        columns,
        env_kwargs,
        seeds,
    )


if __name__ == "__main__":
    main()
