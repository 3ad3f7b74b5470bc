"""NSGA-II runs of :class:`placement.problem.PlacementProblem` with checkpoints and resume.

The run is pymoo's ask-and-tell loop. Every ``checkpoint_every`` generations the algorithm
(population, pymoo's seeded random generator, counters; the problem detached) is pickled
atomically. :func:`run_nsga2` with ``resume=True`` continues from the checkpoint and gives the
same final population as an uninterrupted run with the same seed, because every random draw
comes from the pickled generator.
"""

from __future__ import annotations

import os
import pickle
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.termination import get_termination
from tqdm import tqdm

from envs.atomic_files import write_bytes_atomic
from envs.provenance import json_values


@dataclass(frozen=True)
class RunSettings:
    """Optimiser settings: population size, generations, seed, checkpoint period (generations)."""

    pop_size: int = 300
    generations: int = 1500
    seed: int = 1
    checkpoint_every: int = 50

    def __post_init__(self) -> None:
        for name in ("pop_size", "generations", "checkpoint_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")


@dataclass(frozen=True)
class RunResult:
    """Final and initial populations: variables (N, n_var) and objectives (N, 2)."""

    x: NDArray[np.float64]
    f: NDArray[np.float64]
    initial_x: NDArray[np.float64]
    initial_f: NDArray[np.float64]
    generations: int
    seconds: float


def _fingerprint(problem: Problem, settings: RunSettings, inputs: Mapping[str, Any]) -> dict:
    return json_values(
        {
            "n_var": problem.n_var,
            "xl": np.asarray(problem.xl).tolist(),
            "xu": np.asarray(problem.xu).tolist(),
            **asdict(settings),
            "inputs": dict(inputs),
        }
    )


def _save(path: Path, state: dict) -> None:
    write_bytes_atomic(path, pickle.dumps(state))


def run_nsga2(
    problem: Problem,
    settings: RunSettings,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = True,
    inputs: Mapping[str, Any] | None = None,
) -> RunResult:
    """Run NSGA-II (pymoo defaults: random initial population, SBX, PM, crowding survival).

    Args:
        problem: the problem to minimise.
        settings: population, generations, seed, checkpoint period.
        checkpoint: pickle file for periodic checkpoints (None: no checkpoints).
        resume: continue from ``checkpoint``; it must come from the same problem, settings and
            ``inputs``.
        progress: show a progress bar over generations.
        inputs: what the problem was built from (JSON values: config, tasks, code version);
            a checkpoint made from other inputs is not resumed.

    Raises:
        ValueError: ``resume`` without a checkpoint file, or with one of another problem, other
            settings or other inputs.
    """
    path = Path(checkpoint) if checkpoint is not None else None
    fingerprint = _fingerprint(problem, settings, inputs or {})
    if resume:
        if path is None or not path.is_file():
            raise ValueError(f"resume needs an existing checkpoint file, got {checkpoint!r}")
        with path.open("rb") as handle:
            state = pickle.load(handle)
        if state["fingerprint"] != fingerprint:
            raise ValueError(
                f"{path}: checkpoint is of another problem, other settings or other code; "
                "run without resume to start afresh"
            )
        algorithm = state["algorithm"]
        algorithm.problem = problem
    else:
        algorithm = NSGA2(pop_size=settings.pop_size)
        algorithm.setup(
            problem, termination=get_termination("n_gen", settings.generations), seed=settings.seed
        )
        state = {"fingerprint": fingerprint, "seconds": 0.0, "initial": None}
    started = time.perf_counter() - state["seconds"]
    bar = tqdm(
        total=settings.generations,
        initial=algorithm.n_gen - 1 if algorithm.n_gen else 0,
        disable=not progress,
        desc="NSGA-II",
        unit="gen",
    )
    while algorithm.has_next():
        infills = algorithm.ask()
        algorithm.evaluator.eval(problem, infills)
        algorithm.tell(infills=infills)
        if state["initial"] is None:
            state["initial"] = (algorithm.pop.get("X").copy(), algorithm.pop.get("F").copy())
        bar.update(1)
        generation = algorithm.n_gen - 1
        done = not algorithm.has_next()
        if path is not None and (generation % settings.checkpoint_every == 0 or done):
            state["seconds"] = time.perf_counter() - started
            algorithm.problem = None  # the problem is rebuilt from its inputs, not pickled
            _save(path, state | {"algorithm": algorithm})
            algorithm.problem = problem
    bar.close()
    pop = algorithm.pop
    return RunResult(
        x=pop.get("X"),
        f=pop.get("F"),
        initial_x=state["initial"][0],
        initial_f=state["initial"][1],
        generations=algorithm.n_gen - 1,
        seconds=time.perf_counter() - started,
    )
