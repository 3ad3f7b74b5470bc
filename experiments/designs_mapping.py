"""Designs compared by mapping performance with round-robin ([P] Fig. 18, Tables 10–11).

    python -m experiments.designs_mapping                       # 3 scenes, 3 seeds, T = 100
    python -m experiments.designs_mapping --quick               # 30 steps, 2 seeds, half res
    python -m experiments.designs_mapping --design-files a.json b.json   # add any design files

Each design (the shipped default design, the six baseline designs of
:mod:`placement.baselines`, and any ``--design-files``) is mounted on the robot and scheduled
round-robin with K_max = 1, so the comparison is of the sensors, not of a planner. Baseline
designs are written to ``results/designs_mapping/designs/`` and loaded from there by the
environment. Writes ``results/designs_mapping/``: summary.csv, summary.md (IG/S and SC/S per
design and scene), bars.png and the curves.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from envs.design import load_design, save_design
from envs.rig import default_design_path
from experiments.harness import AgentSpec
from experiments.scheduling_common import (
    SCENE_NAMES,
    Condition,
    parser,
    resolve,
    run_conditions,
    write_report,
)
from experiments.scheduling_plots import plot_bars
from placement.baselines import BASELINES, baseline_design

SCENES = ("LadderScan", "StairClimb", "SurpriseValve")
COLUMNS = (
    "agent",
    "scene",
    "n_cameras",
    "seeds",
    "ig_per_step",
    "entropy_reduction_per_step",
    "entropy_reduction_per_step_std",
    "sc_per_step",
    "sc_per_step_std",
)


def design_files(folder: Path, baselines: Sequence[str], extra: Sequence[Path]) -> dict[str, Path]:
    """Design name → file: the default design, the baselines (saved to ``folder``), ``extra``.

    Stored runs record a design by its contents (:func:`experiments.harness.design_digest`),
    so an edited file's runs are redone. Names must be unique (a clash would silently drop a
    design).
    """
    files = {"default": default_design_path()}
    folder.mkdir(parents=True, exist_ok=True)
    for name in baselines:
        files[name] = save_design(baseline_design(name), folder / f"{name}.json")
    for path in extra:
        if path.stem in files:
            raise ValueError(
                f"--design-files: design name {path.stem!r} (from {path}) is already taken by "
                f"{sorted(files)}; rename the file"
            )
        load_design(path)  # a malformed file fails here, before any episode
        files[path.stem] = path
    return files


def conditions(files: dict[str, Path]) -> list[Condition]:
    return [
        Condition(
            AgentSpec(f"rr_{name}", "round_robin"),
            {"design": str(path), "k_max": 1},
            {"design": name, "n_cameras": load_design(path).n_sensors},
        )
        for name, path in files.items()
    ]


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=3, episode_length=100, quick_length=30)
    p.add_argument("--scenes", nargs="+", default=list(SCENES), choices=SCENE_NAMES)
    p.add_argument("--baselines", nargs="*", default=list(BASELINES), choices=list(BASELINES))
    p.add_argument("--design-files", nargs="*", type=Path, default=[])
    args = p.parse_args(argv)
    env_kwargs, seeds, out = resolve(args, "designs_mapping")
    files = design_files(out / "designs", args.baselines, args.design_files)
    env_ids = [f"ManySensor/{s}-v0" for s in args.scenes]
    _, rows = run_conditions(conditions(files), env_ids, seeds, env_kwargs, out, args.backend)
    plot_bars(rows, ["ig_per_step", "sc_per_step"], out / "bars.png")
    write_report(
        out,
        "Designs compared by mapping (round-robin, K_max = 1)",
        "Each design scheduled round-robin; `agent` is `rr_<design>`.",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )


if __name__ == "__main__":
    main()
