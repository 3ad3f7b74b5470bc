"""Compare schedulers on the scheduling scenes ([P] Figs. 14–15, IG/S and SC/S tables).

    python -m experiments.compare_schedulers                    # LadderScan, 3 seeds (main job)
    python -m experiments.compare_schedulers --scenes all --seeds 10      # the paper's protocol
    python -m experiments.compare_schedulers --quick            # a minute-scale smoke run

Writes ``results/compare_schedulers/``: ``runs/*.json`` (one per episode, resumable),
``summary.csv``, ``curves.csv``, ``curves_step.png`` / ``curves_time.png`` (entropy reduction and
surface coverage per step and per simulated second, mean ± std over seeds) and ``summary.md``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import envs
from experiments.harness import BACKENDS, AgentSpec, RunResult, RunSpec, run_all, summarise
from experiments.results import markdown_table, results_dir, save_figure, write_csv, write_text

DEFAULT_AGENTS = ("ours", "round_robin", "kriegel", "random")
SUMMARY_COLUMNS = (
    "agent",
    "scene",
    "seeds",
    "entropy_reduction_per_step",
    "entropy_reduction_per_step_std",
    "ig_per_step",
    "sc_per_step",
    "sc_per_step_std",
    "object_first_seen_time",
    "object_seen_runs",
    "planning_time_per_step",
)
QUICK = {"episode_length": 40, "seeds": 2, "env_kwargs": {"image_scale": 0.5}}


def _scene_ids(names: Sequence[str]) -> list[str]:
    scenes = list(envs.SCHEDULING_SCENES) if list(names) == ["all"] else list(names)
    unknown = [s for s in scenes if s not in envs.SCHEDULING_SCENES]
    if unknown:
        raise ValueError(f"unknown scenes {unknown}; choose from {list(envs.SCHEDULING_SCENES)}")
    return [f"ManySensor/{s}-v0" for s in scenes]


def plot_curves(results: Sequence[RunResult], x_axis: str, path: Path) -> None:
    """Entropy reduction and SC per step or per simulated time, one column per scene."""
    scenes = list(dict.fromkeys(r.env_id for r in results))
    agents = list(dict.fromkeys(r.agent for r in results))
    figure, axes = plt.subplots(2, len(scenes), figsize=(5 * len(scenes), 7), squeeze=False)
    for col, env_id in enumerate(scenes):
        for agent in agents:
            runs = [r for r in results if r.env_id == env_id and r.agent == agent]
            reduction = np.array([r.map_entropy[0] - np.array(r.map_entropy) for r in runs])
            surface = np.array([r.surface_count for r in runs])
            if x_axis == "step":
                x = np.arange(1, reduction.shape[1] + 1)
            else:
                x = np.mean([r.sim_time for r in runs], axis=0)
            for row, values in enumerate((reduction, surface)):
                mean, std = values.mean(axis=0), values.std(axis=0)
                axes[row, col].plot(x, mean, label=agent)
                axes[row, col].fill_between(x, mean - std, mean + std, alpha=0.2)
        axes[0, col].set_title(env_id.split("/")[-1])
        axes[0, col].set_ylabel("entropy reduction since step 1 [bits]")
        axes[1, col].set_ylabel("surface voxels SC_t")
        axes[1, col].set_xlabel("step" if x_axis == "step" else "simulated time [s]")
    axes[0, 0].legend()
    save_figure(figure, path)
    plt.close(figure)


def _curve_rows(results: Sequence[RunResult]) -> list[dict[str, Any]]:
    return [
        {
            "agent": r.agent,
            "scene": r.env_id.split("/")[-1],
            "seed": r.seed,
            "step": t + 1,
            "sim_time": r.sim_time[t],
            "map_entropy": r.map_entropy[t],
            "surface_count": r.surface_count[t],
            "cameras": " ".join(map(str, r.cameras[t])),
        }
        for r in results
        for t in range(len(r.map_entropy))
    ]


def run(
    agents: Sequence[AgentSpec],
    scenes: Sequence[str],
    seeds: Sequence[int],
    env_kwargs: dict[str, Any],
    out: Path,
    backend: str = "local",
) -> list[dict[str, Any]]:
    specs = [
        RunSpec(agent, env_id, seed, env_kwargs)
        for env_id in _scene_ids(scenes)
        for agent in agents
        for seed in seeds
    ]
    results = run_all(specs, out, backend=backend)
    rows = summarise(results)
    write_csv(out / "summary.csv", rows, list(rows[0]))
    curves = _curve_rows(results)
    write_csv(out / "curves.csv", curves, list(curves[0]))
    plot_curves(results, "step", out / "curves_step.png")
    plot_curves(results, "time", out / "curves_time.png")
    table = markdown_table(rows, SUMMARY_COLUMNS)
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
    parser.add_argument("--scenes", nargs="+", default=["LadderScan"], help="names or 'all'")
    parser.add_argument("--agents", nargs="+", default=list(DEFAULT_AGENTS))
    parser.add_argument("--seeds", type=int, default=3, help="number of seeds (0, 1, ...)")
    parser.add_argument("--episode-length", type=int, default=100)
    parser.add_argument("--k-max", type=int, default=1)
    parser.add_argument("--time-mode", choices=("fixed", "compute"), default="fixed")
    parser.add_argument("--quick", action="store_true", help="40 steps, 2 seeds, half pixels")
    parser.add_argument("--backend", choices=BACKENDS, default="local")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    env_kwargs: dict[str, Any] = {
        "episode_length": args.episode_length,
        "k_max": args.k_max,
        "time_mode": args.time_mode,
    }
    seeds = args.seeds
    if args.quick:
        env_kwargs |= {"episode_length": QUICK["episode_length"], **QUICK["env_kwargs"]}
        seeds = min(seeds, QUICK["seeds"])
    agents = [AgentSpec(name, name) for name in args.agents]
    out = args.out or results_dir("compare_schedulers" + ("_quick" if args.quick else ""))
    run(agents, args.scenes, range(seeds), env_kwargs, out, args.backend)


if __name__ == "__main__":
    main()
