"""Scene benchmark: schedulers × procedural families × held-out scenes × seeds, with headroom.

    python -m experiments.scene_benchmark                 # 7 families × 5 test scenes × 2 seeds
    python -m experiments.scene_benchmark --quick         # minutes on 2 cores
    python -m experiments.scene_benchmark --backend ray   # fan the episodes out over Ray

Every scene is a held-out ``test`` scene of :mod:`envs.scenes.procedural` (scene ``i`` of a
family for i = 0 … ``--scenes`` − 1), written to ``<out>/scenes/`` and run as a scene file
through the resumable harness (runs are keyed by the scene's name and recorded by its content
digest; ``ManySensor/Scene-v0`` runs the file). Writes ``results/scene_benchmark[_quick]/``:

- ``summary.csv`` / ``summary.md``: per agent and family the mean entropy reduction per step
  (bits, over scenes × seeds) with its 95 % confidence interval (Student t over the runs), the
  ratio to round-robin's and to the oracle's mean, SC/S;
- the **headroom** table: per family the share of the greedy oracle's entropy reduction that
  each agent reaches (where the oracle barely beats round-robin, scheduling hardly matters);
- ``curves_step.png``: entropy reduction and SC per step, one column per family.

The last line printed is ``best_vs_round_robin=X``: the best mean entropy reduction per step of
the agents that are neither the oracle, a learned policy nor round-robin itself, over
round-robin's, across all families, scenes and seeds of the run.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

import envs
from agents import SCHEDULERS
from envs.cli_types import positive_float, positive_int, unit_fraction
from envs.result_files import markdown_table, results_dir, write_csv, write_text
from envs.scenes.procedural import FAMILIES, scene_file
from experiments.backends import BACKENDS
from experiments.harness import AgentSpec, RunResult, RunSpec, run_all
from experiments.scheduling_plots import plot_curves

DEFAULT_AGENTS = ("round_robin", "random", "ours", "calibrated", "kriegel", "greedy_oracle")
REFERENCE, ORACLE = "round_robin", "greedy_oracle"
LEARNED = ("rl", "learned", "learned_sampled")
HEADROOM_AGENTS = ("round_robin", "random", "ours", "calibrated")
CARRIER_ENV = envs.SCENE_FILE_ENV_ID  # the environment of any scene file
QUICK = {"scenes": 2, "seeds": 1, "episode_length": 40, "resolution": 0.1, "image_scale": 0.25}


@dataclasses.dataclass(frozen=True)
class Benchmark:
    """What one benchmark run covers (validated by the command line)."""

    agents: tuple[str, ...]
    families: tuple[str, ...]
    scenes: int
    seeds: int
    difficulty: float
    env_kwargs: Mapping[str, Any]


def scene_files(benchmark: Benchmark, out: Path) -> dict[str, list[Path]]:
    """Held-out scene files per family, copied under ``out/scenes`` (the run's own record)."""
    folder = out / "scenes"
    folder.mkdir(parents=True, exist_ok=True)
    files: dict[str, list[Path]] = {}
    for family in benchmark.families:
        files[family] = []
        for i in range(benchmark.scenes):
            cached = scene_file(family, "test", i, benchmark.difficulty)
            target = folder / f"{family}_test_{i}.json"
            if not target.is_file() or target.read_text() != cached.read_text():
                write_text(target, cached.read_text())
            files[family].append(target)
    return files


def run_benchmark(
    benchmark: Benchmark, out: Path, backend: str = "local"
) -> dict[str, list[RunResult]]:
    """Every agent × family × held-out scene × seed; results per family."""
    files = scene_files(benchmark, out)
    specs = {
        family: [
            RunSpec(
                AgentSpec(agent, agent),
                CARRIER_ENV,
                seed,
                {**benchmark.env_kwargs, "scene": str(path)},
            )
            for path in paths
            for agent in benchmark.agents
            for seed in range(benchmark.seeds)
        ]
        for family, paths in files.items()
    }
    flat = [s for family in benchmark.families for s in specs[family]]
    results = run_all(flat, out, backend=backend)
    by_family, i = {}, 0
    for family in benchmark.families:
        by_family[family] = results[i : i + len(specs[family])]
        i += len(specs[family])
    return by_family


def _interval(values: np.ndarray) -> float:
    """Half-width of the 95 % Student-t confidence interval of the mean (nan for one value)."""
    if len(values) < 2:
        return float("nan")
    return float(stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / np.sqrt(len(values)))


def summary_rows(by_family: Mapping[str, Sequence[RunResult]]) -> list[dict[str, Any]]:
    """One row per (family, agent) plus an ``all`` row per agent (means of the family ratios)."""
    rows = []
    for family, results in by_family.items():
        agents = list(dict.fromkeys(r.agent for r in results))
        means = {
            a: float(np.mean([r.entropy_reduction_per_step for r in results if r.agent == a]))
            for a in agents
        }
        for agent in agents:
            runs = [r for r in results if r.agent == agent]
            values = np.array([r.entropy_reduction_per_step for r in runs])
            rows.append(
                {
                    "family": family,
                    "agent": agent,
                    "runs": len(runs),
                    "entropy_reduction_per_step": means[agent],
                    "ci95": _interval(values),
                    "vs_round_robin": means[agent] / means[REFERENCE]
                    if means.get(REFERENCE)
                    else float("nan"),
                    "vs_oracle": means[agent] / means[ORACLE]
                    if means.get(ORACLE)
                    else float("nan"),
                    "sc_per_step": float(np.mean([r.sc_per_step for r in runs])),
                }
            )
    for agent in dict.fromkeys(r["agent"] for r in rows):
        own = [r for r in rows if r["agent"] == agent]
        rows.append(
            {
                "family": "all",
                "agent": agent,
                "runs": sum(r["runs"] for r in own),
                **{
                    key: float(np.mean([r[key] for r in own]))
                    for key in (
                        "entropy_reduction_per_step",
                        "vs_round_robin",
                        "vs_oracle",
                        "sc_per_step",
                    )
                },
                "ci95": float("nan"),
            }
        )
    return rows


def headroom_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per family: the oracle's entropy reduction per step and each agent's share of it."""
    table = []
    for family in dict.fromkeys(r["family"] for r in rows):
        own = {r["agent"]: r for r in rows if r["family"] == family}
        if ORACLE not in own:
            continue
        entry: dict[str, Any] = {
            "family": family,
            "oracle [bits/step]": own[ORACLE]["entropy_reduction_per_step"],
        }
        for agent in HEADROOM_AGENTS + tuple(a for a in own if a not in (*HEADROOM_AGENTS, ORACLE)):
            if agent in own:
                entry[f"{agent} share"] = own[agent]["vs_oracle"]
        table.append(entry)
    return table


def best_vs_round_robin(by_family: Mapping[str, Sequence[RunResult]]) -> tuple[str, float]:
    """The best eligible agent (not the oracle, a learned policy or round-robin) and its mean
    entropy reduction per step over round-robin's, over every run."""
    results = [r for runs in by_family.values() for r in runs]
    means = {}
    for agent in dict.fromkeys(r.agent for r in results):
        means[agent] = float(
            np.mean([r.entropy_reduction_per_step for r in results if r.agent == agent])
        )
    eligible = [a for a in means if a not in (ORACLE, REFERENCE, *LEARNED)]
    if REFERENCE not in means or not eligible:
        raise ValueError(f"best_vs_round_robin needs {REFERENCE} and another eligible agent")
    best = max(eligible, key=lambda a: means[a])
    return best, means[best] / means[REFERENCE]


def write_outputs(
    benchmark: Benchmark, by_family: Mapping[str, Sequence[RunResult]], out: Path
) -> list[dict[str, Any]]:
    rows = summary_rows(by_family)
    write_csv(out / "summary.csv", rows, list(rows[0]))
    headroom = headroom_rows(rows)
    relabelled = [dataclasses.replace(r, scene=f) for f, runs in by_family.items() for r in runs]
    plot_curves(relabelled, "step", out / "curves_step.png", from_start=True)
    best, ratio = best_vs_round_robin(by_family)
    columns = [
        "family",
        "agent",
        "runs",
        "entropy_reduction_per_step",
        "ci95",
        "vs_round_robin",
        "vs_oracle",
        "sc_per_step",
    ]
    write_text(
        out / "summary.md",
        "# Scene benchmark\n\n"
        f"Held-out (test split) procedural scenes 0–{benchmark.scenes - 1} of each family at "
        f"difficulty {benchmark.difficulty:g}, seeds 0–{benchmark.seeds - 1}; environment "
        f"settings {dict(benchmark.env_kwargs)}. Entropy reduction per step is H_0 − IG/S in "
        "bits (higher is better), its 95 % CI a Student-t interval over the runs (scenes × "
        "seeds); `vs_*` are ratios of means; the `all` rows average the families' values. "
        "The greedy oracle is an upper reference no robot can run (it renders every camera).\n\n"
        + markdown_table(rows, columns)
        + "\n## Headroom: share of the oracle's entropy reduction\n\n"
        + markdown_table(headroom)
        + f"\nBest non-oracle, non-learned scheduler over round-robin: {best}, {ratio:.4f}.\n",
    )
    print(markdown_table(rows, columns))
    print(markdown_table(headroom))
    return rows


def difficulty(text: str) -> float:
    """A family difficulty in [0, 1] (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 1], got {text!r}")
    return value


def parse(argv: Sequence[str] | None = None) -> tuple[Benchmark, Path, str]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", nargs="+", default=list(DEFAULT_AGENTS), choices=sorted(SCHEDULERS))
    p.add_argument("--families", nargs="+", default=sorted(FAMILIES), choices=sorted(FAMILIES))
    p.add_argument("--scenes", type=positive_int, default=5, help="held-out scenes per family")
    p.add_argument("--seeds", type=positive_int, default=2, help="seeds per scene (0, 1, ...)")
    p.add_argument("--difficulty", type=difficulty, default=0.5, help="in [0, 1]")
    p.add_argument("--episode-length", type=positive_int, default=100)
    p.add_argument("--k-max", type=positive_int, default=1)
    p.add_argument("--resolution", type=positive_float, default=0.05, help="voxel edge (m)")
    p.add_argument("--image-scale", type=unit_fraction, default=1.0)
    p.add_argument("--quick", action="store_true", help=f"settings {QUICK}")
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    if REFERENCE not in args.agents:
        p.error(f"--agents must include {REFERENCE} (the tables' reference)")
    settings = {
        "scenes": args.scenes,
        "seeds": args.seeds,
        "episode_length": args.episode_length,
        "resolution": args.resolution,
        "image_scale": args.image_scale,
    }
    if args.quick:
        settings = {**settings, **QUICK}
    benchmark = Benchmark(
        agents=tuple(args.agents),
        families=tuple(args.families),
        scenes=settings["scenes"],
        seeds=settings["seeds"],
        difficulty=args.difficulty,
        env_kwargs={
            "episode_length": settings["episode_length"],
            "k_max": args.k_max,
            "resolution": settings["resolution"],
            "image_scale": settings["image_scale"],
        },
    )
    out = args.out or results_dir("scene_benchmark" + ("_quick" if args.quick else ""))
    return benchmark, out, args.backend


def main(argv: Sequence[str] | None = None) -> float:
    benchmark, out, backend = parse(argv)
    by_family = run_benchmark(benchmark, out, backend)
    write_outputs(benchmark, by_family, out)
    best, ratio = best_vs_round_robin(by_family)
    print(f"best non-oracle, non-learned scheduler: {best}")
    print(f"best_vs_round_robin={ratio:.4f}")
    return ratio


if __name__ == "__main__":
    main()
