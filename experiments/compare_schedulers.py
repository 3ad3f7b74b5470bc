"""Compare schedulers on the scheduling scenes ([P] Figs. 14–15, IG/S and SC/S tables).

    python -m experiments.compare_schedulers                    # LadderScan, 3 seeds (main job)
    python -m experiments.compare_schedulers --scenes all --seeds 10      # the paper's protocol
    python -m experiments.compare_schedulers --quick            # a minute-scale smoke run
    python -m experiments.compare_schedulers --scenes LadderScan my_scene.json   # your own
    python -m experiments.compare_schedulers --design my_design.json   # another design/robot

Writes ``results/compare_schedulers/``: ``runs/*.json`` (one per episode, resumable),
``summary.csv``, ``curves.csv``, ``curves_step.png`` / ``curves_time.png`` (entropy reduction and
surface coverage per step and per simulated second, mean ± std over seeds) and ``summary.md``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from agents import SCHEDULERS
from envs.cli_types import existing_file, positive_int
from envs.design import load_design
from envs.result_files import markdown_table, results_dir, write_text
from envs.rig import default_design_path
from experiments.backends import BACKENDS
from experiments.harness import AgentSpec
from experiments.scheduling_common import (
    Condition,
    SceneTarget,
    add_scenes_option,
    run_conditions,
    scene_targets,
)

DEFAULT_AGENTS = ("ours", "calibrated", "round_robin", "kriegel", "random")
DISPLAY_COLUMNS = (
    "agent",
    "scene",
    "seeds",
    "entropy reduction/step [bits]",
    "SC/S [voxels]",
    "IG/S [bits]",
    "object first seen [s]",
    "planning [ms/step]",
)
QUICK = {"episode_length": 40, "seeds": 2, "env_kwargs": {"image_scale": 0.5}}


def display_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, str]]:
    """The summary rows as the printed table shows them (mean ± std over seeds)."""
    shown = []
    for r in rows:
        seen = r["object_first_seen_time"]
        shown.append(
            {
                "agent": r["agent"],
                "scene": r["scene"],
                "seeds": str(r["seeds"]),
                "entropy reduction/step [bits]": f"{r['entropy_reduction_per_step']:.0f} ± "
                f"{r['entropy_reduction_per_step_std']:.0f}",
                "SC/S [voxels]": f"{r['sc_per_step']:.0f} ± {r['sc_per_step_std']:.0f}",
                "IG/S [bits]": f"{r['ig_per_step']:.6g}",
                "object first seen [s]": "-"
                if seen is None
                else f"{seen:.2f} ({r['object_seen_runs']}/{r['seeds']} runs)",
                "planning [ms/step]": f"{1e3 * r['planning_time_per_step']:.1f}",
            }
        )
    return shown


def run(
    agents: Sequence[AgentSpec],
    scenes: Sequence[SceneTarget],
    seeds: Sequence[int],
    env_kwargs: dict[str, Any],
    out: Path,
    backend: str = "local",
) -> list[dict[str, Any]]:
    conditions = [Condition(agent) for agent in agents]
    _, rows = run_conditions(
        conditions, scenes, seeds, env_kwargs, out, backend, curves_from_start=False
    )
    table = markdown_table(display_rows(rows), DISPLAY_COLUMNS)
    write_text(
        out / "summary.md",
        "# Scheduler comparison\n\n"
        f"Environment settings: {env_kwargs or 'defaults'}; seeds {list(seeds)}.\n"
        "IG/S is the mean map entropy per step (bits, lower is better); entropy reduction per "
        "step is H_0 − IG/S (higher is better); SC/S the mean number of surface voxels.\n\n"
        + table,
    )
    print(table)
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_scenes_option(parser, default=["LadderScan"], allow_all=True)
    parser.add_argument(
        "--agents", nargs="+", default=list(DEFAULT_AGENTS), choices=sorted(SCHEDULERS)
    )
    parser.add_argument("--seeds", type=positive_int, default=3, help="number of seeds (0, 1, ...)")
    parser.add_argument("--episode-length", type=positive_int, default=100)
    parser.add_argument("--k-max", type=positive_int, default=1)
    parser.add_argument("--time-mode", choices=("fixed", "compute"), default="fixed")
    parser.add_argument("--quick", action="store_true", help="40 steps, 2 seeds, half pixels")
    parser.add_argument("--backend", choices=BACKENDS, default="local")
    parser.add_argument("--design", type=existing_file, help="design file (default: shipped)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    scenes = scene_targets(args.scenes, parser, allow_all=True)
    # Refused here as the env refuses it, before any run is set up.
    n_cameras = load_design(args.design or default_design_path()).n_sensors
    if args.k_max > n_cameras:
        parser.error(f"--k-max must be at most the design's {n_cameras} cameras, got {args.k_max}")
    env_kwargs: dict[str, Any] = {
        "episode_length": args.episode_length,
        "k_max": args.k_max,
        "time_mode": args.time_mode,
    }
    if args.design is not None:
        env_kwargs["design"] = str(args.design.resolve())
    seeds = args.seeds
    if args.quick:
        env_kwargs |= {"episode_length": QUICK["episode_length"], **QUICK["env_kwargs"]}
        seeds = min(seeds, QUICK["seeds"])
    agents = [AgentSpec(name, name) for name in args.agents]
    out = args.out or results_dir("compare_schedulers" + ("_quick" if args.quick else ""))
    run(agents, scenes, range(seeds), env_kwargs, out, args.backend)


if __name__ == "__main__":
    main()
