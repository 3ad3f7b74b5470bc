"""Stored scene-benchmark runs from several run folders, loaded as they are (read-only).

Runs are stored by :func:`experiments.harness.run_all` under ``<folder>/runs/<key>.json`` with
their provenance (:meth:`agents.episodes.RunSpec.provenance`: scheduler and settings,
environment id and overrides, the scene file's content digest, the code digest). Runs made by
another code version cannot be resumed into one folder, but they can be summarised together
when they measured the same benchmark. :func:`load_run_folders` refuses to mix:

- environment settings (environment id, episode length, resolution, image scale, k_max, …:
  every override except the scene);
- scenes: a scene name must have one content digest everywhere (the difficulty, the split and
  the generator's code are in the scene file);
- agents: a label must name one scheduler with one settings everywhere;
- runs: the same (agent, scene, seed) in two folders must have the same result (then one is
  kept; only the planning time, a wall-clock measurement, may differ), else it is an error.

Code digests may differ (they are reported per folder and agent, see :class:`FolderReport`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from experiments.harness import RunResult

WALL_CLOCK_FIELDS = ("planning_time_per_step",)


@dataclass(frozen=True)
class FolderReport:
    """Which runs of one agent came from one folder, made by which code."""

    folder: str
    agent: str
    scheduler: str
    settings: str
    runs: int
    code: tuple[str, ...]  # code digests (SHA-256 hex)
    duplicates: int  # runs already loaded from an earlier folder (identical results)


def family_of(scene: str) -> str:
    """The procedural family of a benchmark scene name ``<family>_test_<i>``."""
    family, sep, index = scene.rpartition("_test_")
    if not sep or not family or not index.isdigit():
        raise ValueError(f"scene {scene!r} is not a benchmark scene ('<family>_test_<i>')")
    return family


def _records(folder: Path) -> list[tuple[Path, dict[str, Any]]]:
    runs = folder / "runs"
    if not runs.is_dir():
        raise ValueError(f"{folder}: no runs/ folder (not a scene benchmark's output)")
    records = []
    for path in sorted(runs.glob("*.json")):
        record = json.loads(path.read_text())
        if not isinstance(record, dict) or not {"provenance", "result"} <= set(record):
            raise ValueError(f"{path}: no provenance (stored before runs carried it)")
        records.append((path, record))
    if not records:
        raise ValueError(f"{folder}: no stored runs under runs/")
    return records


def _settings(provenance: dict[str, Any]) -> dict[str, Any]:
    kwargs = {k: v for k, v in provenance["env_kwargs"].items() if k != "scene"}
    return {"env_id": provenance["env_id"], **kwargs}


def _same_result(a: RunResult, b: RunResult) -> bool:
    x, y = asdict(a), asdict(b)
    return all(x[k] == y[k] for k in x if k not in WALL_CLOCK_FIELDS)


def load_run_folders(
    folders: list[Path],
) -> tuple[dict[str, list[RunResult]], dict[str, Any], list[FolderReport]]:
    """Runs per family (families and scenes sorted), the common environment settings, and
    per (folder, agent) what was loaded. Raises ValueError naming the conflict (module
    docstring)."""
    settings: tuple[dict[str, Any], str] | None = None
    scenes: dict[str, tuple[str, str]] = {}  # name -> (digest, folder)
    agents: dict[str, tuple[str, str, str]] = {}  # label -> (scheduler, settings, folder)
    loaded: dict[tuple[str, str, int], tuple[RunResult, str]] = {}
    reports = []
    for folder in folders:
        counts: dict[str, dict[str, Any]] = {}
        for path, record in _records(folder):
            provenance = record["provenance"]
            result = RunResult(**record["result"])
            mine = _settings(provenance)
            if settings is None:
                settings = (mine, str(folder))
            elif mine != settings[0]:
                raise ValueError(
                    f"{path}: settings {mine} differ from {settings[0]} of {settings[1]}: "
                    "runs of different benchmark settings cannot be summarised together"
                )
            digest = provenance["env_kwargs"].get("scene")
            known = scenes.setdefault(result.scene, (digest, str(folder)))
            if known[0] != digest:
                raise ValueError(
                    f"{path}: scene {result.scene!r} has other contents ({digest}) than in "
                    f"{known[1]} ({known[0]}): another difficulty or generator version"
                )
            agent = (provenance["scheduler"], json.dumps(provenance["settings"], sort_keys=True))
            label = agents.setdefault(result.agent, (*agent, str(folder)))
            if label[:2] != agent:
                raise ValueError(
                    f"{path}: agent {result.agent!r} is {agent} here but {label[:2]} in {label[2]}"
                )
            count = counts.setdefault(
                result.agent, {"runs": 0, "code": set(), "duplicates": 0, "agent": agent}
            )
            count["runs"] += 1
            count["code"].add(provenance["code"])
            key = (result.agent, result.scene, result.seed)
            if key in loaded:
                if not _same_result(loaded[key][0], result):
                    raise ValueError(
                        f"{path}: run {key} differs from the one in {loaded[key][1]} "
                        "(same specification, other result: the code changed it)"
                    )
                count["duplicates"] += 1
                continue
            loaded[key] = (result, str(folder))
        reports += [
            FolderReport(
                str(folder),
                label,
                c["agent"][0],
                c["agent"][1],
                c["runs"],
                tuple(sorted(c["code"])),
                c["duplicates"],
            )
            for label, c in counts.items()
        ]
    by_family: dict[str, list[RunResult]] = {}
    for key in sorted(loaded, key=lambda k: (family_of(k[1]), k[1], k[0], k[2])):
        by_family.setdefault(family_of(key[1]), []).append(loaded[key][0])
    assert settings is not None  # _records refuses empty folders
    return by_family, settings[0], reports


def coverage_warnings(by_family: dict[str, list[RunResult]]) -> list[str]:
    """One line per (family, agent) whose (scene, seed) keys are not round-robin's (its
    ratios are then taken on the common keys only) or that has no runs in the family (its
    ``all`` row then averages fewer families)."""
    lines = []
    everyone = {r.agent for runs in by_family.values() for r in runs}
    for family, runs in by_family.items():
        keys: dict[str, set[tuple[str, int]]] = {}
        for r in runs:
            keys.setdefault(r.agent, set()).add((r.scene, r.seed))
        reference = keys.get("round_robin", set())
        lines += [f"{family}: no {agent} runs" for agent in sorted(everyone - set(keys))]
        for agent, own in keys.items():
            if own != reference:
                lines.append(
                    f"{family}: {agent} has {len(own)} runs, {len(own & reference)} of them on "
                    f"round-robin's {len(reference)} (scene, seed) keys"
                )
    return lines
