"""Command line, runs and outputs shared by the scheduling experiments.

An experiment is a list of :class:`Condition` (an agent under a unique label, environment
overrides and the parameters shown in its tables) run on some scenes and seeds through the
resumable harness. :func:`run_conditions` writes the files every experiment has under
``results/<name>/``: ``runs/*.json``, ``summary.csv`` (one row per condition and scene, with
the condition's parameters), ``curves.csv`` and the per-step / per-time curve plots.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import envs
from envs.cli_types import existing_file, positive_int, unit_fraction
from envs.result_files import markdown_table, results_dir, write_csv, write_text
from envs.scenes import load_scene
from experiments.backends import BACKENDS
from experiments.harness import AgentSpec, RunResult, RunSpec, run_all, summarise
from experiments.scheduling_plots import curve_rows, plot_curves

QUICK_SEEDS = 2
QUICK_IMAGE_SCALE = 0.5
# Registered scene names the ``--scenes`` options accept, next to scene files (*.json).
SCENE_NAMES = tuple(envs.SCHEDULING_SCENES)
SCENE_HELP = (
    f"registered scenes ({', '.join(SCENE_NAMES)}) and/or scene files (*.json, see README "
    "'Your own scene'); runs are labelled by each scene file's own name"
)


@dataclass(frozen=True)
class SceneTarget:
    """What one ``--scenes`` entry runs: an environment id and its scene override (a scene
    file through :data:`envs.SCENE_FILE_ENV_ID`, none for a registered scene)."""

    env_id: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """What tables call it (:attr:`agents.episodes.RunSpec.scene`)."""
        return RunSpec(AgentSpec("", ""), self.env_id, 0, self.env_kwargs).scene


def add_scenes_option(
    p: argparse.ArgumentParser, default: Sequence[str], allow_all: bool = False
) -> None:
    """``--scenes NAME_OR_FILE ...`` (resolve with :func:`scene_targets`)."""
    extra = "; 'all' for every registered scene" if allow_all else ""
    p.add_argument(
        "--scenes", nargs="+", default=list(default), metavar="SCENE", help=SCENE_HELP + extra
    )


def scene_targets(
    values: Sequence[str], p: argparse.ArgumentParser, allow_all: bool = False
) -> list[SceneTarget]:
    """``--scenes`` entries (registered names, ``all`` where allowed, scene files) as targets;
    a scene file that does not load, or an unknown name, is a usage error naming it."""
    targets = []
    for value in values:
        if value == "all" and allow_all:
            targets += [SceneTarget(f"ManySensor/{name}-v0") for name in SCENE_NAMES]
        elif value in SCENE_NAMES:
            targets.append(SceneTarget(f"ManySensor/{value}-v0"))
        elif value.endswith(".json"):
            try:
                load_scene(value)
            except (ValueError, FileNotFoundError) as exc:
                p.error(f"--scenes: {exc}")
            # Absolute, so Ray workers started elsewhere find the file.
            targets.append(
                SceneTarget(envs.SCENE_FILE_ENV_ID, {"scene": str(Path(value).resolve())})
            )
        else:
            p.error(
                f"--scenes: {value!r} is neither one of {SCENE_NAMES} nor a scene file (*.json)"
            )
    labels = [t.label for t in targets]
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        p.error(f"--scenes: several scenes are named {repeated}: give each file its own 'name'")
    return targets


@dataclass(frozen=True)
class Condition:
    """One experimental condition: agent (label unique in the experiment), env overrides, and
    the parameters that identify it in tables (e.g. ``{"M": 5, "F_percent": 1.0}``)."""

    agent: AgentSpec
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)


def parser(
    description: str, seeds: int, episode_length: int | None, quick_length: int | None
) -> argparse.ArgumentParser:
    """Argument parser with the options every scheduling experiment takes.

    ``episode_length`` None: the experiment sets the steps itself (no ``--episode-length``);
    ``quick_length`` None: ``--quick`` keeps the episode length.
    """
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--seeds", type=positive_int, default=seeds, help="number of seeds (0, 1, ...)")
    if episode_length is not None:
        p.add_argument(
            "--episode-length", type=positive_int, default=episode_length, help="steps T"
        )
    p.add_argument(
        "--image-scale", type=unit_fraction, default=1.0, help="camera resolution factor"
    )
    steps = "" if quick_length is None else f"{quick_length} steps, "
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"{steps}{QUICK_SEEDS} seeds, image scale {QUICK_IMAGE_SCALE}",
    )
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--design", type=existing_file, help="design file (default: shipped)")
    p.add_argument("--out", type=Path, default=None, help="default results/<name>[_quick]")
    p.set_defaults(quick_length=quick_length)
    return p


def resolve(args: argparse.Namespace, name: str) -> tuple[dict[str, Any], list[int], Path]:
    """Base env overrides, seeds and output folder of a parsed command line."""
    env_kwargs: dict[str, Any] = {"image_scale": args.image_scale}
    if getattr(args, "design", None) is not None:
        env_kwargs["design"] = str(args.design.resolve())
    if "episode_length" in args:
        env_kwargs["episode_length"] = args.episode_length
    seeds = args.seeds
    if args.quick:
        env_kwargs["image_scale"] = QUICK_IMAGE_SCALE
        if args.quick_length is not None:
            env_kwargs["episode_length"] = args.quick_length
        seeds = min(seeds, QUICK_SEEDS)
    out = args.out or results_dir(name + ("_quick" if args.quick else ""))
    return env_kwargs, list(range(seeds)), out


def run_conditions(
    conditions: Sequence[Condition],
    scenes: Sequence[SceneTarget],
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any],
    out: Path,
    backend: str = "local",
    curves_from_start: bool = True,
) -> tuple[list[RunResult], list[dict[str, Any]]]:
    """Run every condition × scene × seed; write runs, summary.csv, curves.csv and plots.

    A condition's own env overrides win over the scene's, which win over ``env_kwargs``.

    Returns the results and the summary rows (:func:`~experiments.harness.summarise`) with
    each condition's ``params`` merged in. ``curves_from_start``: see
    :func:`~experiments.scheduling_plots.plot_curves` (``from_start``).
    """
    labels = [c.agent.label for c in conditions]
    if len(set(labels)) != len(labels):
        raise ValueError(f"condition labels must be unique, got {labels}")
    specs = [
        RunSpec(c.agent, scene.env_id, seed, {**env_kwargs, **scene.env_kwargs, **c.env_kwargs})
        for scene in scenes
        for c in conditions
        for seed in seeds
    ]
    results = run_all(specs, out, backend=backend)
    params = {c.agent.label: dict(c.params) for c in conditions}
    rows = [{**params[r["agent"]], **r} for r in summarise(results)]
    write_csv(out / "summary.csv", rows, list(rows[0]))
    curves = curve_rows(results)
    write_csv(out / "curves.csv", curves, list(curves[0]))
    plot_curves(results, "step", out / "curves_step.png", from_start=curves_from_start)
    plot_curves(results, "time", out / "curves_time.png", from_start=curves_from_start)
    return results, rows


def runs_of(results: Sequence[RunResult], row: Mapping[str, Any]) -> list[RunResult]:
    """The runs a summary row aggregates (same agent label and scene)."""
    return [r for r in results if r.agent == row["agent"] and r.scene == row["scene"]]


def write_report(
    out: Path,
    title: str,
    intro: str,
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str],
    env_kwargs: Mapping[str, Any],
    seeds: Sequence[int],
) -> str:
    """``summary.md``: title, what was run, the table; printed as well. Returns the table."""
    table = markdown_table(rows, columns)
    write_text(
        out / "summary.md",
        f"# {title}\n\n{intro}\n\nEnvironment settings: {dict(env_kwargs)}; seeds "
        f"{list(seeds)}. IG/S is the mean map entropy per step (bits, lower is better); "
        "entropy reduction per step is H_0 − IG/S (higher is better); SC/S the mean number of "
        "surface voxels per step; `_std` columns are the standard deviation over seeds.\n\n"
        + table,
    )
    print(table)
    return table
