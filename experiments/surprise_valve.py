"""Time to first see the valve in the surprise-valve scene ([P] Fig. 22: ours 11 s, RR 15 s).

    python -m experiments.surprise_valve              # 5 seeds, ours / round-robin / lookahead
    python -m experiments.surprise_valve --quick      # 2 seeds, half-resolution cameras

The robot walks past a wall (16 s); the valve behind its far end becomes visible part-way. Each
agent runs in fixed time (Δt = 0.1 s per step) and in compute-aware time (Δt = t_plan +
t_acq), each episode covering the whole walk. The valve counts as seen once the configured
share of its voxels is believed occupied (``object_seen_fraction``). Writes
``results/surprise_valve/``: summary.csv / summary.md (mean first-seen time over the runs that
saw it, and every run's time), curves and ``first_seen.png``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from agents import SCHEDULERS
from envs.scenes import load_scene
from experiments.harness import AgentSpec, RunResult
from experiments.scheduling_common import (
    Condition,
    parser,
    resolve,
    run_conditions,
    scene_targets,
    write_report,
)
from experiments.scheduling_plots import plot_bars

WALK = 16.0  # s, the scene's trajectory
FIXED_STEP = 0.1  # s per step in fixed time (env default)
ACQUISITION = 0.45  # s per acquisition in compute-aware time (env default, [P] Table 8)
COLUMNS = (
    "agent",
    "time_mode",
    "seeds",
    "object_first_seen_time",
    "object_seen_runs",
    "first_seen_per_seed",
    "entropy_reduction_per_step",
    "planning_time_per_step",
)


def conditions(agents: Sequence[str], walk: float = WALK) -> list[Condition]:
    """Each agent in fixed and compute-aware time, with enough steps to finish the ``walk``
    (the scene trajectory's duration, s)."""
    steps = {
        "fixed": math.ceil(walk / FIXED_STEP),
        "compute": math.ceil(walk / ACQUISITION),  # t_plan > 0 only shortens the steps
    }
    return [
        Condition(
            AgentSpec(f"{agent}-{mode}", agent),
            {"time_mode": mode, "episode_length": steps[mode]},
            {"time_mode": mode},
        )
        for mode in ("fixed", "compute")
        for agent in agents
    ]


def _per_seed(results: Sequence[RunResult], label: str) -> str:
    times = [r.object_first_seen_time for r in results if r.agent == label]
    return " ".join("-" if t is None else f"{t:.2f}" for t in times)


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=5, episode_length=None, quick_length=None)
    p.add_argument(
        "--agents",
        nargs="+",
        default=["ours", "round_robin", "lookahead"],
        choices=sorted(SCHEDULERS),
    )
    p.add_argument(
        "--scene",
        default="SurpriseValve",
        metavar="SCENE",
        help="the registered SurpriseValve or a scene file (*.json) with an object_of_interest",
    )
    args = p.parse_args(argv)
    (scene,) = scene_targets([args.scene], p)
    walk = WALK
    if "scene" in scene.env_kwargs:
        loaded = load_scene(scene.env_kwargs["scene"])
        if loaded.object_of_interest is None:
            p.error(f"--scene: {args.scene} names no object_of_interest to time")
        walk = loaded.trajectory.duration
    env_kwargs, seeds, out = resolve(args, "surprise_valve")
    results, rows = run_conditions(
        conditions(args.agents, walk), [scene], seeds, env_kwargs, out, args.backend
    )
    for row in rows:
        row["first_seen_per_seed"] = _per_seed(results, row["agent"])
    plot_bars(
        [{**r, "object_first_seen_time_std": _std_seen(results, r["agent"])} for r in rows],
        ["object_first_seen_time"],
        out / "first_seen.png",
    )
    write_report(
        out,
        "Surprise valve: time to first see the valve",
        "Simulated seconds until the valve is first seen (mean over the runs that saw it; "
        "`first_seen_per_seed` lists every seed, `-` = never). [P] saw 11 s (ours) vs 15 s "
        "(round-robin) on its robot.",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )


def _std_seen(results: Sequence[RunResult], label: str) -> float:
    times = [r.object_first_seen_time for r in results if r.agent == label]
    seen = [t for t in times if t is not None]
    return float(np.std(seen)) if seen else 0.0


if __name__ == "__main__":
    main()
