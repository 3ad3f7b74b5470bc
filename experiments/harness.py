"""Evaluation harness: schedulers × scenes × seeds on the scheduling environment.

Each run is one episode of one scheduler on one environment id with one seed; its result (the
paper's metrics and per-step curves) is written atomically to ``<out>/runs/<key>.json`` with
the specification and code version that made it, so an interrupted sweep resumes where it
stopped, a stored run is reused only for the same agent settings, environment overrides, design
and scene file contents (content digests, not paths) and code
(:func:`envs.provenance.code_version`), and runs can be fanned out over a Ray
cluster (``backend="ray"``). The same seeds give identical results.

Metrics per run: IG/S (mean map entropy per step, bits; lower is better), the entropy reduction
per step ``H_0 − IG/S`` (bits; higher is better), SC/S (mean surface voxels per step), the time
the object of interest was first seen, and the mean planning time per step.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from agents.episodes import AgentSpec, RunResult, RunSpec, design_digest, run_episode
from envs.result_files import write_text
from experiments.backends import map_tasks

__all__ = [
    "AgentSpec",
    "RunResult",
    "RunSpec",
    "design_digest",
    "load_runs",
    "run_all",
    "run_episode",
    "summarise",
]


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


def _differences(a: dict[str, Any], b: dict[str, Any], prefix: str = "") -> str:
    """Comma-separated dotted paths of the entries where two provenance records differ."""
    paths = []
    for key in sorted(set(a) | set(b)):
        x, y = a.get(key), b.get(key)
        if isinstance(x, dict) and isinstance(y, dict):
            paths.append(_differences(x, y, f"{prefix}{key}."))
        elif x != y:
            paths.append(f"{prefix}{key} ({x!r} vs {y!r})")
    return ", ".join(p for p in paths if p)


def load_runs(out: Path) -> list[RunResult]:
    """Every run stored under ``out/runs`` (sorted by key), whatever made it, files from before
    runs carried their provenance included: for analysis of a finished sweep; :func:`run_all`
    is what checks that stored runs match their specs."""
    records = [json.loads(path.read_text()) for path in sorted((out / "runs").glob("*.json"))]
    results = [record.get("result", record) for record in records]
    # Runs stored before results named their scene ran a registered environment's own scene.
    return [RunResult(**{"scene": r["env_id"].split("/")[-1], **r}) for r in results]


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
        known = provenance.setdefault(spec.key, record)
        if known != record:
            raise ValueError(
                f"two different runs share the key {spec.key!r} (agent label, scene name, seed); "
                f"they differ in {_differences(known, record)}: give the agents distinct labels "
                "or the scene files distinct 'name's"
            )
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
    """Mean ± std over seeds per (agent, scene), in first-seen order."""
    groups: dict[tuple[str, str], list[RunResult]] = {}
    for r in results:
        groups.setdefault((r.agent, r.scene), []).append(r)
    rows = []
    for (agent, scene), runs in groups.items():
        row: dict[str, Any] = {"agent": agent, "scene": scene, "seeds": len(runs)}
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
