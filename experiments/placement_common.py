"""Shared pieces of the placement experiments: settings, resumable runs, design evaluation.

Every placement experiment takes ``--quick`` (population 60, 150 generations: minutes) or runs
at paper scale (population 300, 1,500 generations), ``--seed`` and ``--out`` (default
``results/<experiment>[_quick]/``), and stores each NSGA-II run under
``<out>/runs/<run>-pop<P>-gen<G>-seed<S>/``: a finished run with the same inputs is reused, an
interrupted one is resumed from its checkpoint, and runs of other settings never share a folder.
Each takes ``--robot`` (a robot description file; default the shipped robot): its runs, tasks and
evaluations are then of that robot (the baseline designs exist for the shipped robot only).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from envs.cli_types import existing_file, non_negative_int, positive_int
from envs.design import Design
from envs.provenance import PLACEMENT_CODE, code_version
from envs.result_files import results_dir
from envs.robot import Robot
from experiments.backends import BACKENDS
from placement.baselines import BASELINES, baseline_design, evaluate_designs
from placement.config import PlacementConfig, load_config
from placement.coverage import CoverageResult
from placement.optimize import RunSettings
from placement.pipeline import design_from_solution, resolve_tolerances
from placement.runs import CHECKPOINT, RunSpec, execute, load_run
from placement.select import pareto_indices
from placement.tasks import resolve_task

QUICK = {"pop_size": 60, "generations": 150}
PAPER = {"pop_size": 300, "generations": 1500}


def parser(
    description: str, sensors: bool = False, backend: bool = False
) -> argparse.ArgumentParser:
    """The shared options; ``sensors`` adds ``--sensors``, ``backend`` adds ``--backend`` (for
    experiments whose runs are independent: wall times compared across runs stay local)."""
    out = argparse.ArgumentParser(description=description)
    out.add_argument("--quick", action="store_true", help="population 60, 150 generations")
    out.add_argument("--seed", type=non_negative_int, default=1)
    out.add_argument("--out", type=Path, default=None, help="default results/<name>[_quick]")
    out.add_argument(
        "--robot", type=existing_file, default=None, help="robot description (default: shipped)"
    )
    if sensors:
        out.add_argument(
            "--sensors", type=positive_int, default=20, help="sensor count of the chosen design"
        )
    if backend:
        out.add_argument("--backend", choices=BACKENDS, default="local", help="where runs go")
    return out


def output_dir(out: Path | None, name: str, quick: bool = False) -> Path:
    """``out`` (``--out``), else ``results/<name>`` (``results/<name>_quick`` when ``quick``),
    created if needed."""
    if out is None:
        return results_dir(name + ("_quick" if quick else ""))
    out.mkdir(parents=True, exist_ok=True)
    return out


def robot_arg(args: argparse.Namespace) -> str | None:
    """``--robot`` as an absolute path (what :class:`RunSpec` and run.json record), or None."""
    return None if args.robot is None else str(Path(args.robot).resolve())


def settings(args: argparse.Namespace) -> RunSettings:
    scale = QUICK if args.quick else PAPER
    return RunSettings(seed=args.seed, checkpoint_every=50, **scale)


def run_folder(out: Path, label: str, run: RunSettings) -> Path:
    """``out/runs/<label>-pop<P>-gen<G>-seed<S>``: one folder per run and settings, so a quick
    run or another seed never discards a stored or interrupted run."""
    return out / "runs" / f"{label}-pop{run.pop_size}-gen{run.generations}-seed{run.seed}"


def ensure_run(folder: Path, spec: RunSpec) -> tuple[dict, dict[str, np.ndarray]]:
    """``run.json`` content and populations of ``spec``, run, resumed or reused in ``folder``.

    A finished run is reused only if the same spec and code (:data:`PLACEMENT_CODE`) made it.
    Otherwise a checkpoint is resumed whenever there is one, even beside a stale ``run.json``: it
    may be an interrupted re-run under the current code. The checkpoint's fingerprint (problem,
    settings, inputs, code version) refuses any other run's, which then starts afresh.
    """
    resume = (folder / CHECKPOINT).is_file()
    if (folder / "run.json").is_file():
        stored, info, populations = load_run(folder)
        if stored == spec and info.get("code_version") == code_version(PLACEMENT_CODE):
            return info, populations
    try:
        execute(spec, folder, resume=resume)
    except ValueError as exc:
        if not resume or "another problem" not in str(exc):
            raise
        execute(spec, folder, resume=False)  # a checkpoint of other inputs: start afresh
    _, info, populations = load_run(folder)
    return info, populations


def chosen_design(spec: RunSpec, populations: dict, count: int) -> tuple[Design, int]:
    """The front design with the most sensors <= ``count`` (exactly ``count`` when available).

    A two-objective front holds at most one design per sensor count.
    """
    f = populations["f"]
    front = pareto_indices(f)
    eligible = front[f[front, 0] <= count]
    if len(eligible) == 0:
        raise ValueError(f"the front has no design with at most {count} sensors")
    best = eligible[np.argmax(f[eligible, 0])]
    pipeline = spec.pipeline()
    try:
        x = populations["x"][best]
        n = int(pipeline.problem.coverage(x[None])[0][0])
        return design_from_solution(pipeline, x, f"nsga2-{n}", {"seed": spec.settings.seed}), n
    finally:
        pipeline.close()


def evaluate(
    designs: Sequence[Design], task_names: Sequence[str], config: PlacementConfig | None = None
) -> list[CoverageResult]:
    """Coverage of ``designs`` on the named tasks on the config's robot (default: shipped)."""
    config = config or load_config()
    with Robot(config.robot) as robot:
        config = resolve_tolerances(config, robot)
        tasks = [resolve_task(name, robot, config.end_effectors) for name in task_names]
        return evaluate_designs(robot, designs, tasks, config)


def baselines(config: PlacementConfig | None = None) -> list[Design]:
    """The baseline designs; none for a robot other than the shipped one (they are placed on
    its trunk), which is said on standard output."""
    if config is not None and config.robot is not None:
        print("baselines: defined for the shipped robot only; none on this robot")
        return []
    return [baseline_design(name) for name in BASELINES]


def percent(value: float) -> str:
    """Percentage with two decimals, "n/a" for NaN (a task without task points)."""
    return "n/a" if math.isnan(value) else f"{100 * value:.2f}"


def coverage_table(
    names: Sequence[str], results: Sequence[CoverageResult], task_names: Sequence[str], kind: str
) -> list[dict[str, str]]:
    """Rows per task plus "All" (columns: designs) of sphere or task coverage, as [P] Tables 2-5."""
    rows = []
    for j, task in enumerate(task_names):
        row = {"task": task}
        for name, result in zip(names, results, strict=True):
            per_task = result.sphere_per_task if kind == "sphere" else result.task_per_task
            row[name] = percent(float(per_task[0, j]))
        rows.append(row)
    overall = {"task": "All"}
    for name, result in zip(names, results, strict=True):
        overall[name] = percent(float((result.sphere if kind == "sphere" else result.task)[0]))
    return rows + [overall]
