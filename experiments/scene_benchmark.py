"""Scene benchmark: schedulers × procedural families × held-out scenes × seeds, with headroom.

    python -m experiments.scene_benchmark                 # 7 families × 5 test scenes × 2 seeds
    python -m experiments.scene_benchmark --quick         # minutes on 2 cores
    python -m experiments.scene_benchmark --backend ray   # fan the episodes out over Ray
    python -m experiments.scene_benchmark --runs-from DIR [DIR ...] --out OUT  # summarise only

Every scene is a held-out ``test`` scene of :mod:`envs.scenes.procedural` (scene ``i`` of a
family for i = 0 … ``--scenes`` − 1), written to ``<out>/scenes/`` and run as a scene file
through the resumable harness (runs are keyed by the scene's name and recorded by its content
digest; ``ManySensor/Scene-v0`` runs the file). Writes ``results/scene_benchmark[_quick]/``:

- ``summary.csv`` / ``summary.md``: per agent and family the mean entropy reduction per step
  (bits, over scenes × seeds) with its 95 % confidence interval (Student t over the runs), the
  ratio to round-robin's and to the oracle's mean (on the runs both have), SC/S, the object's
  first-seen time (:mod:`experiments.benchmark_summary`);
- ``verdict.csv`` (and in summary.md): per family and overall, whether the best non-oracle
  scheduler's CI lies above ours' and round-robin's, and where round-robin reaches ≥ 95 % of
  the oracle ("little headroom, no win claimed");
- the **headroom** table: per family the share of the greedy oracle's entropy reduction that
  each agent reaches (where the oracle barely beats round-robin, scheduling hardly matters);
- ``curves_step.png``: entropy reduction and SC per step, one column per family.

The last line printed is ``best_vs_round_robin=X``: the best mean entropy reduction per step of
the agents that are neither the oracle, a learned policy nor round-robin itself, over
round-robin's, across all families, scenes and seeds of the run.

Agents are named in the shared catalogue :data:`agents.catalogue.AGENT_SPECS` (every
registered scheduler, the calibrated scheduler's ablations, ``metric_<m>`` for each information
metric). ``--runs-from`` runs nothing: it summarises the runs stored in several output folders
as they are, made by any code version, refusing to mix benchmark settings
(:mod:`experiments.run_folders`), and reports which code digests made them.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import envs
from agents.catalogue import AGENT_SPECS, agent_spec
from envs.cli_types import positive_float, positive_int, unit_fraction
from envs.result_files import markdown_table, results_dir, write_csv, write_text
from envs.scenes.procedural import FAMILIES, scene_file
from experiments.backends import BACKENDS
from experiments.benchmark_summary import (
    LEARNED,
    LITTLE_HEADROOM,
    NO_WIN,
    ORACLE,
    REFERENCE,
    best_vs_round_robin,
    headroom_rows,
    summary_rows,
    verdict_rows,
)
from experiments.harness import RunResult, RunSpec, run_all
from experiments.run_folders import coverage_warnings, load_run_folders
from experiments.scheduling_plots import plot_curves

DEFAULT_AGENTS = ("round_robin", "random", "ours", "calibrated", "kriegel", "greedy_oracle")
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
                agent_spec(agent),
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


def benchmark_header(benchmark: Benchmark) -> str:
    """What the run covered, for the top of summary.md."""
    return (
        f"Held-out (test split) procedural scenes 0–{benchmark.scenes - 1} of each family at "
        f"difficulty {benchmark.difficulty:g}, seeds 0–{benchmark.seeds - 1}; environment "
        f"settings {dict(benchmark.env_kwargs)}."
    )


EXPLANATION = (
    "Entropy reduction per step is H_0 − IG/S in bits (higher is better), its 95 % CI a "
    "Student-t interval over the agent's runs (scenes × seeds); the `all` rows average the "
    "families' values (CI stratified by family). `vs_*` are ratios of means on the (scene, "
    "seed) runs both agents have. `first_seen_time`: mean time (s) the object of interest was "
    "first seen over the `seen_runs` runs that saw it; `first_seen_minus_rr`: mean difference "
    "to round-robin where both saw it (negative = earlier). The greedy oracle is an upper "
    "reference no robot can run (it renders every camera)."
)
COLUMNS = (
    "family",
    "agent",
    "runs",
    "entropy_reduction_per_step",
    "ci95",
    "vs_round_robin",
    "vs_oracle",
    "sc_per_step",
    "first_seen_time",
    "seen_runs",
    "first_seen_minus_rr",
)


def write_outputs(
    header: str,
    by_family: Mapping[str, Sequence[RunResult]],
    out: Path,
    extra: str = "",
) -> list[dict[str, Any]]:
    """summary.csv/.md, verdict.csv and the curves; ``extra`` (Markdown) goes after the
    tables. The last line of summary.md names the headline's best scheduler."""
    rows = summary_rows(by_family)
    write_csv(out / "summary.csv", rows, list(COLUMNS))
    verdicts = verdict_rows(rows)
    write_csv(out / "verdict.csv", verdicts, list(verdicts[0]))
    headroom = headroom_rows(rows)
    relabelled = [dataclasses.replace(r, scene=f) for f, runs in by_family.items() for r in runs]
    plot_curves(relabelled, "step", out / "curves_step.png", from_start=True)
    best, ratio = best_vs_round_robin(by_family)
    write_text(
        out / "summary.md",
        f"# Scene benchmark\n\n{header} {EXPLANATION}\n\n"
        + markdown_table(rows, list(COLUMNS))
        + "\n## Verdict: the best non-oracle scheduler against ours and round-robin\n\n"
        f"`above_*`: its 95 % CI lies entirely above the other's. `headroom`: '{NO_WIN}' "
        f"where round-robin reaches ≥ {LITTLE_HEADROOM:.0%} of the greedy oracle.\n\n"
        + markdown_table(verdicts)
        + "\n## Headroom: share of the oracle's entropy reduction\n\n"
        + markdown_table(headroom)
        + extra
        + f"\nBest non-oracle, non-learned scheduler over round-robin: {best}, {ratio:.4f}.\n",
    )
    print(markdown_table(rows, list(COLUMNS)))
    print(markdown_table(verdicts))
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


RUN_OPTIONS = (
    "agents",
    "families",
    "scenes",
    "seeds",
    "difficulty",
    "episode_length",
    "k_max",
    "resolution",
    "image_scale",
    "quick",
    "backend",
)


def parse(argv: Sequence[str] | None = None) -> tuple[Benchmark | None, Path, str, list[Path]]:
    """(benchmark, out, backend, run folders): with ``--runs-from`` no benchmark (None) and
    the folders whose stored runs to summarise, else no folders."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", nargs="+", default=list(DEFAULT_AGENTS), choices=sorted(AGENT_SPECS))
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
    p.add_argument(
        "--runs-from",
        nargs="+",
        type=Path,
        default=[],
        metavar="DIR",
        help="summarise the runs stored in these benchmark output folders (read-only; runs "
        "nothing, takes only --out)",
    )
    args = p.parse_args(argv)
    if args.runs_from:
        given = [
            f"--{o.replace('_', '-')}" for o in RUN_OPTIONS if getattr(args, o) != p.get_default(o)
        ]
        if given:
            p.error(f"--runs-from summarises stored runs and takes only --out, not {given}")
        if args.out is None:
            p.error("--runs-from needs --out (a folder that is none of the run folders)")
        for folder in args.runs_from:
            if not (folder / "runs").is_dir():
                p.error(f"--runs-from: {folder} has no runs/ folder")
            out, inside = args.out.resolve(), folder.resolve()
            if out == inside or inside in out.parents:
                p.error(f"--out {args.out} lies in the run folder {folder}, which stays read-only")
        return None, args.out, args.backend, list(args.runs_from)
    if REFERENCE not in args.agents:
        p.error(f"--agents must include {REFERENCE} (the tables' reference)")
    if not set(args.agents) - {REFERENCE, ORACLE, *LEARNED}:
        # Checked before any episode runs: the headline ranks only these agents.
        p.error(
            f"--agents needs one scheduler besides {REFERENCE} that is neither the oracle nor "
            f"learned ({ORACLE}, {', '.join(LEARNED)}) for best_vs_round_robin; run learned "
            "agents into their own folder with one such scheduler, or summarise with --runs-from"
        )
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
    return benchmark, out, args.backend, []


def summarise_folders(folders: Sequence[Path], out: Path) -> dict[str, list[RunResult]]:
    """Write the benchmark's tables over the runs stored in ``folders`` (read-only) to
    ``out``, with where each agent's runs came from and the code digests that made them."""
    by_family, settings, reports = load_run_folders(list(folders))
    if REFERENCE not in {r.agent for runs in by_family.values() for r in runs}:
        raise ValueError(f"the run folders hold no {REFERENCE} runs (the tables' reference)")
    scenes = {f: len({r.scene for r in runs}) for f, runs in by_family.items()}
    header = (
        f"Stored runs of {', '.join(str(f) for f in folders)} (loaded as they are); "
        f"environment settings {settings}; held-out scenes per family {scenes}."
    )
    origin = [{**dataclasses.asdict(r), "code": ", ".join(c[:12] for c in r.code)} for r in reports]
    warnings = coverage_warnings(by_family)
    for line in warnings:
        print(f"warning: {line}")
    extra = (
        "\n## Where the runs came from\n\nCode digests: the first 12 hex digits of "
        "`envs.provenance.code_version()` recorded with each run; `duplicates`: runs already "
        "loaded from an earlier folder with the same result (not counted twice).\n\n"
        + markdown_table(origin)
        + "".join(f"\n- coverage: {line}" for line in warnings)
        + ("\n" if warnings else "")
    )
    write_outputs(header, by_family, out, extra)
    return by_family


def main(argv: Sequence[str] | None = None) -> float:
    benchmark, out, backend, folders = parse(argv)
    if benchmark is None:
        by_family = summarise_folders(folders, out)
    else:
        by_family = run_benchmark(benchmark, out, backend)
        write_outputs(benchmark_header(benchmark), by_family, out)
    best, ratio = best_vs_round_robin(by_family)
    print(f"best non-oracle, non-learned scheduler: {best}")
    print(f"best_vs_round_robin={ratio:.4f}")
    return ratio


if __name__ == "__main__":
    main()
