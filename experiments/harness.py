"""Evaluation harness: schedulers × scenes × seeds on the scheduling environment.

Each run is one episode of one scheduler on one environment id with one seed; its result (the
paper's metrics and per-step curves) is written atomically to ``<out>/runs/<key>.json`` with
the specification and code version that made it, so an interrupted sweep resumes where it
stopped, a stored run is reused only for the same agent settings, environment overrides and
code (:func:`experiments.provenance.code_version`), and runs can be fanned out over a Ray
cluster (``backend="ray"``). The same seeds give identical results.

Metrics per run: IG/S (mean map entropy per step, bits; lower is better), the entropy reduction
per step ``H_0 − IG/S`` (bits; higher is better), SC/S (mean surface voxels per step), the time
the object of interest was first seen, and the mean planning time per step.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import envs  # noqa: F401  (registers the environments)
from agents import make_scheduler
from agents.base import Scheduler
from experiments.backends import map_tasks
from experiments.provenance import code_version, json_values
from experiments.results import write_text
from placement.design import load_design


@dataclass(frozen=True)
class AgentSpec:
    """A scheduler by registry name (:data:`agents.SCHEDULERS`) with settings, under a label."""

    label: str
    scheduler: str
    settings: Mapping[str, Any] = field(default_factory=dict)

    def build(self) -> Scheduler:
        return make_scheduler(self.scheduler, **dict(self.settings))


@dataclass(frozen=True)
class RunSpec:
    """One episode: agent × environment id × seed, with environment overrides."""

    agent: AgentSpec
    env_id: str
    seed: int
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        scene = self.env_id.split("/")[-1]
        return f"{self.agent.label}__{scene}__seed{self.seed}"

    def provenance(self) -> dict[str, Any]:
        """What a stored run must match to be reused: the full specification (JSON values)
        and the code version. A design file is recorded by its contents, not its path, so an
        edited file is rerun and a moved checkout (or results folder) reuses its runs."""
        env_kwargs = dict(self.env_kwargs)
        if env_kwargs.get("design") is not None:
            env_kwargs["design"] = design_digest(env_kwargs["design"])
        spec = {
            "scheduler": self.agent.scheduler,
            "settings": dict(self.agent.settings),
            "env_id": self.env_id,
            "seed": self.seed,
            "env_kwargs": env_kwargs,
            "code": code_version(),
        }
        return json_values(spec)


def design_digest(path: str | Path) -> str:
    """``sha256:<hex>`` of the design file's contents as loaded (key order and formatting do
    not count); a malformed file raises :func:`placement.design.load_design`'s error."""
    text = json.dumps(load_design(path).to_dict(), sort_keys=True)
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


@dataclass
class RunResult:
    """Metrics and per-step curves of one episode."""

    agent: str
    env_id: str
    seed: int
    ig_per_step: float
    entropy_reduction_per_step: float
    sc_per_step: float
    object_first_seen_time: float | None
    planning_time_per_step: float
    map_entropy: list[float]
    surface_count: list[float]
    sim_time: list[float]
    cameras: list[list[int]]


def run_episode(spec: RunSpec, agent_factory: Callable[[], Scheduler] | None = None) -> RunResult:
    """Run one episode. The agent's planning time is measured; the env is told the agent's
    declared time, else the measured one where its config asks for ``"measured"``."""
    env = gym.make(spec.env_id, **dict(spec.env_kwargs))
    try:
        agent = agent_factory() if agent_factory is not None else spec.agent.build()
        observation, info = env.reset(seed=spec.seed)
        model = env.unwrapped.model
        agent.reset(model, seed=spec.seed)
        initial_entropy = info["map_entropy"]
        # A configured t_plan (seconds) stands unless the agent declares its own.
        measured_planning = model.config["planning_time"] == "measured"
        planning, sim_time, cameras = [], [], []
        terminated = truncated = False
        while not (terminated or truncated):
            start = time.perf_counter()
            action = agent.act(observation, model)
            measured = time.perf_counter() - start
            declared = agent.declared_planning_time()
            planning.append(measured)
            if declared is None and measured_planning:
                declared = measured  # the act alone, without the harness's own overhead
            if declared is not None:
                model.declare_planning_time(declared)
            observation, _, terminated, truncated, info = env.step(action)
            sim_time.append(info["sim_time"])
            cameras.append(list(info["cameras"]))
        summary = info["episode_summary"]
        history = env.unwrapped.history
    finally:
        env.close()
    return RunResult(
        agent=spec.agent.label,
        env_id=spec.env_id,
        seed=spec.seed,
        ig_per_step=summary["ig_per_step"],
        entropy_reduction_per_step=initial_entropy - summary["ig_per_step"],
        sc_per_step=summary["sc_per_step"],
        object_first_seen_time=summary["object_first_seen_time"],
        planning_time_per_step=float(np.mean(planning)),
        map_entropy=history["map_entropy"],
        surface_count=history["surface_count"],
        sim_time=sim_time,
        cameras=cameras,
    )


def _stored(path: Path, provenance: dict[str, Any]) -> RunResult | None:
    """The run stored at ``path`` if it has this ``provenance`` (:meth:`RunSpec.provenance`),
    else None."""
    try:
        stored = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(stored, dict) or stored.get("provenance") != provenance:
        return None
    return RunResult(**stored["result"])


def load_runs(out: Path) -> list[RunResult]:
    """Every run stored under ``out/runs`` (sorted by key), whatever made it, files from before
    runs carried their provenance included: for analysis of a finished sweep; :func:`run_all`
    is what checks that stored runs match their specs."""
    records = [json.loads(path.read_text()) for path in sorted((out / "runs").glob("*.json"))]
    return [RunResult(**record.get("result", record)) for record in records]


def run_all(
    specs: Iterable[RunSpec], out: Path, backend: str = "local", progress: bool = True
) -> list[RunResult]:
    """Run every spec not already stored under ``out/runs`` and return all results in order.

    A stored run made by another specification or another code version under the same key is
    recomputed and overwritten (the count is printed).
    """
    specs = list(specs)
    provenance: dict[str, dict[str, Any]] = {}  # by key
    for spec in specs:
        record = spec.provenance()
        if provenance.setdefault(spec.key, record) != record:
            raise ValueError(f"two different runs share the key {spec.key!r}: relabel an agent")
    runs_dir = out / "runs"
    paths = [runs_dir / f"{s.key}.json" for s in specs]
    found = [_stored(path, provenance[s.key]) for path, s in zip(paths, specs, strict=True)]
    missing = [(s, path) for s, path, r in zip(specs, paths, found, strict=True) if r is None]
    todo = list({s.key: s for s, _ in missing}.values())
    finished = map_tasks(run_episode, todo, backend)  # checks the backend before any run
    runs_dir.mkdir(parents=True, exist_ok=True)
    outdated = sum(path.exists() for path in {path for _, path in missing})
    if outdated:
        print(f"{outdated} stored runs in {runs_dir} came from other settings or code: rerunning")

    def store(spec: RunSpec, result: RunResult) -> None:
        record = {"provenance": provenance[spec.key], "result": asdict(result)}
        write_text(runs_dir / f"{spec.key}.json", json.dumps(record))

    bar = tqdm(total=len(todo), desc="episodes", disable=not progress or not todo)
    for spec, result in finished:
        store(spec, result)
        bar.set_postfix_str(spec.key)
        bar.update()
    bar.close()
    # The new runs are read back, so fresh and reused runs come out alike (JSON types).
    results = [
        r if r is not None else _stored(path, provenance[s.key])
        for s, path, r in zip(specs, paths, found, strict=True)
    ]
    lost = [s.key for s, r in zip(specs, results, strict=True) if r is None]
    if lost:
        raise RuntimeError(f"runs {lost} were not stored under {runs_dir}")
    return results  # type: ignore[return-value]


def summarise(results: Iterable[RunResult]) -> list[dict[str, Any]]:
    """Mean ± std over seeds per (agent, env id), in first-seen order."""
    groups: dict[tuple[str, str], list[RunResult]] = {}
    for r in results:
        groups.setdefault((r.agent, r.env_id), []).append(r)
    rows = []
    for (agent, env_id), runs in groups.items():
        row: dict[str, Any] = {"agent": agent, "scene": env_id.split("/")[-1], "seeds": len(runs)}
        for metric in (
            "ig_per_step",
            "entropy_reduction_per_step",
            "sc_per_step",
            "planning_time_per_step",
        ):
            values = np.array([getattr(r, metric) for r in runs])
            row[metric] = float(values.mean())
            row[f"{metric}_std"] = float(values.std())
        seen = [r.object_first_seen_time for r in runs if r.object_first_seen_time is not None]
        row["object_first_seen_time"] = float(np.mean(seen)) if seen else None
        row["object_seen_runs"] = len(seen)
        rows.append(row)
    return rows
