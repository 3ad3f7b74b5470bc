"""Optimisation runs on disk: ``run.json`` (inputs, code version, wall time, machine load),
``population.npz`` (initial and final populations), ``front.csv`` and the checkpoint, all
written atomically."""

from __future__ import annotations

import io
import json
import os
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from envs.atomic_files import write_bytes_atomic
from envs.provenance import PLACEMENT_CODE, code_version
from envs.result_files import write_csv, write_text
from placement.config import PlacementConfig, load_config, robot_description
from placement.optimize import RunResult, RunSettings, run_nsga2
from placement.pipeline import Pipeline, build
from placement.select import pareto_indices

FRONT_COLUMNS = ("n_sensors", "sphere", "task", "objective")


CHECKPOINT = "checkpoint.pkl"  # a run folder's NSGA-II checkpoint (see run_nsga2)


@dataclass(frozen=True)
class RunSpec:
    """Inputs of a run: config file (None: shipped), tasks (None: optimisation tasks), symmetry,
    robot description file (None: the config's robot; given, it replaces the config's)."""

    settings: RunSettings
    config_path: str | None = None
    tasks: tuple[str, ...] | None = None
    symmetric: bool = True
    robot: str | None = None

    def config(self) -> PlacementConfig:
        return load_config(self.config_path, self.robot)

    def pipeline(self) -> Pipeline:
        return build(self.config(), self.tasks, self.symmetric)

    def inputs(self, config: PlacementConfig) -> dict[str, Any]:
        """What the run's problem is built from, for its checkpoint: ``config``, the content
        of :attr:`config_path` as the pipeline loaded it (not only its path), the tasks,
        symmetry and the code version of :data:`PLACEMENT_CODE`."""
        return {
            "config": asdict(config),
            "robot_digest": robot_description(config.robot).digest(),
            "tasks": list(self.tasks) if self.tasks else None,
            "symmetric": self.symmetric,
            "code_version": code_version(PLACEMENT_CODE),
        }


def execute(
    spec: RunSpec, folder: str | os.PathLike[str], resume: bool, progress: bool = True
) -> RunResult:
    """Run (or resume) ``spec`` and store it under ``folder``; returns the result."""
    out = Path(folder)
    pipeline = spec.pipeline()
    try:
        load_before = os.getloadavg()
        result = run_nsga2(
            pipeline.problem,
            spec.settings,
            out / CHECKPOINT,
            resume=resume,
            progress=progress,
            inputs=spec.inputs(pipeline.config),
        )
        store(out, spec, pipeline, result, load_before)
    finally:
        pipeline.close()
    return result


def store(
    out: Path, spec: RunSpec, pipeline: Pipeline, result: RunResult, load_before: tuple
) -> None:
    # run.json marks a finished run: gone while the other files change, written last, so a
    # kill in between never pairs an older run.json with newer populations.
    (out / "run.json").unlink(missing_ok=True)
    buffer = io.BytesIO()
    np.savez(buffer, x=result.x, f=result.f, initial_x=result.initial_x, initial_f=result.initial_f)
    write_bytes_atomic(out / "population.npz", buffer.getvalue())
    front = pareto_indices(result.f)
    counts, coverage = pipeline.problem.coverage(result.x[front])
    rows = [
        {"n_sensors": int(n), "sphere": float(s), "task": float(t), "objective": float(o)}
        for n, s, t, o in zip(
            counts, coverage.sphere, coverage.task, result.f[front, 1], strict=True
        )
    ]
    write_csv(out / "front.csv", rows, FRONT_COLUMNS)
    info: dict[str, Any] = {
        # The command line as typed (python -m placement, or an experiment that called it).
        "command": " ".join(["python", *sys.orig_argv[1:]]),
        "settings": asdict(spec.settings),
        "config_path": spec.config_path,
        "tasks": list(spec.tasks) if spec.tasks else None,
        "symmetric": spec.symmetric,
        "robot_arg": spec.robot,
        "robot": robot_record(pipeline),
        "code_version": code_version(PLACEMENT_CODE),
        "n_candidates": len(pipeline.candidates),
        "n_parents": pipeline.symmetry.n_parents,
        "dropped_candidates": [
            {"candidate": c.name, "link": b.link, "distance": b.distance, "inside": b.inside}
            for c, b in pipeline.blocked
        ],
        "symmetry_report": [asdict(plane) for plane in pipeline.symmetry.report],
        "unseeable_task_points": [
            {"task": t, "configuration": k, "end_effector": e} for t, k, e in pipeline.unseeable
        ],
        "n_var": pipeline.problem.n_var,
        "n_task_points": pipeline.model.n_task_points,
        "generations": result.generations,
        "wall_seconds": result.seconds,
        "load_average_before": list(load_before),
        "load_average_after": list(os.getloadavg()),
        "cpu_count": os.cpu_count(),
    }
    write_text(out / "run.json", json.dumps(info, indent=2) + "\n")


def robot_record(pipeline: Pipeline) -> dict[str, Any]:
    """The robot a run used: description file (None: shipped), name, URDF and digest."""
    description = pipeline.robot.require_description()
    return {
        "description": pipeline.config.robot,
        "name": description.name,
        "urdf": str(description.urdf),
        "digest": description.digest(),
    }


def load_run(
    folder: str | os.PathLike[str],
) -> tuple[RunSpec, dict[str, Any], dict[str, np.ndarray]]:
    """Spec, ``run.json`` content and populations of a stored run; clear error if incomplete."""
    out = Path(folder)
    for name in ("run.json", "population.npz"):
        if not (out / name).is_file():
            raise ValueError(f"{out} is not a finished run: {name} is missing")
    info = json.loads((out / "run.json").read_text())
    spec = RunSpec(
        settings=RunSettings(**info["settings"]),
        config_path=info["config_path"],
        tasks=tuple(info["tasks"]) if info["tasks"] else None,
        symmetric=info["symmetric"],
        robot=info.get("robot_arg"),
    )
    with np.load(out / "population.npz") as data:
        populations = {key: data[key] for key in data.files}
    return spec, info, populations
