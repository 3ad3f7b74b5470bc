"""The calibrated scheduler against [P]'s and the baselines, its ablation, and its calibration.

    python -m experiments.calibration                       # 3 shipped scenes, 3 seeds, T = 100
    python -m experiments.calibration --agents calibrated round_robin ours --seeds 10
    python -m experiments.calibration --quick               # 30 steps, 2 seeds, half resolution

Agents (named in :data:`agents.catalogue.AGENT_SPECS`): ``calibrated`` (:mod:`agents.calibrated`)
and one ablation per switch (visibility, return model, footprint, information ties,
exploration; Thompson sampling instead of the spread bonus), ``calibrated_lookahead``
(:mod:`agents.calibrated_lookahead`), ``ours`` ([P]), round-robin, random, Kriegel et al., and
every volumetric information
metric of :mod:`agents.info_gain` as a scheduler (``information_gain`` with that metric in
place of eq. 13, otherwise ours' settings). The table gives the entropy reduction per step with
a 95 % confidence interval of the mean over seeds (Student t), its ratio to round-robin, SC/S
and the object's first-seen time.

Calibration: for ``ours`` and ``calibrated`` (``--calibration-seeds`` episodes per scene, not
stored), the Spearman rank correlation over the steps of an episode between the chosen
cameras' predicted information (ours: eq. 9's score; calibrated: bits) and the entropy the step
realised; the calibrated scheduler's median realised/predicted ratio as well (1 = calibrated in
bits). Writes ``results/calibration/`` (summary.md, summary.csv, calibration.csv, curves).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from agents import make_scheduler
from agents.base import Scheduler
from agents.catalogue import AGENT_SPECS, CALIBRATED_ABLATIONS, METRIC_AGENTS
from envs.result_files import markdown_table, write_csv, write_text
from envs.scheduling.model import SchedulingModel
from experiments.harness import RunResult, RunSpec, run_episode
from experiments.scheduling_common import (
    SCENE_NAMES,
    Condition,
    SceneTarget,
    parser,
    resolve,
    run_conditions,
    runs_of,
    write_report,
)

# A selection of the shared catalogue (labels, schedulers and settings defined there).
AGENTS = {
    name: AGENT_SPECS[name]
    for name in (
        "calibrated",
        *CALIBRATED_ABLATIONS,
        "calibrated_lookahead",
        "ours",
        "round_robin",
        "random",
        "kriegel",
        *METRIC_AGENTS,
    )
}
DEFAULT_AGENTS = ("calibrated", "ours", "round_robin", "random", "kriegel")
CALIBRATION_AGENTS = ("ours", "calibrated")
COLUMNS = (
    "agent",
    "scene",
    "seeds",
    "entropy_reduction_per_step",
    "ci95",
    "vs_round_robin",
    "sc_per_step",
    "object_first_seen_time",
    "object_seen_runs",
    "planning_time_per_step",
)


def confidence_interval(values: Sequence[float], level: float = 0.95) -> float:
    """Half-width of the ``level`` confidence interval of the mean (Student t; 0 for 1 run)."""
    x = np.asarray(values, dtype=float)
    if len(x) < 2:
        return 0.0
    return float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x)))


class PredictionRecorder(Scheduler):
    """Delegates to ``inner`` and records the predicted information of what it chose each
    step (``inner.last_information``, NaN-free over the chosen cameras)."""

    def __init__(self, inner: Scheduler) -> None:
        super().__init__()
        self.inner = inner
        self.name = inner.name
        self.predicted: list[float] = []

    def reset(self, model: SchedulingModel, seed: int | None = None) -> None:
        super().reset(model, seed)
        self.inner.reset(model, seed)
        self.predicted = []

    def act(self, observation: dict[str, Any], model: SchedulingModel) -> NDArray[np.int8]:
        mask = self.inner.act(observation, model)
        information = self.inner.last_information  # type: ignore[attr-defined]
        self.predicted.append(float(np.sum(information[np.flatnonzero(mask)])))
        return mask


def realised_gains(result: RunResult) -> NDArray[np.float64]:
    """(T,) entropy the map lost at each step (bits)."""
    initial = result.ig_per_step + result.entropy_reduction_per_step
    entropy = np.r_[initial, result.map_entropy]
    return entropy[:-1] - entropy[1:]


def calibration_rows(
    env_ids: Sequence[str], seeds: Sequence[int], env_kwargs: dict[str, Any]
) -> list[dict[str, Any]]:
    """Rank correlation of predicted and realised gain per (agent, scene), mean over seeds."""
    rows = []
    for env_id in env_ids:
        for name in CALIBRATION_AGENTS:
            correlations, ratios = [], []
            for seed in seeds:
                recorder = PredictionRecorder(make_scheduler(name))
                spec = RunSpec(AGENTS[name], env_id, seed, env_kwargs)
                realised = realised_gains(run_episode(spec, agent_factory=lambda r=recorder: r))
                predicted = np.array(recorder.predicted)
                correlations.append(float(stats.spearmanr(predicted, realised).statistic))
                positive = predicted > 0
                ratios.append(float(np.median(realised[positive] / predicted[positive])))
            rows.append(
                {
                    "agent": name,
                    "scene": env_id.split("/")[-1],
                    "seeds": len(seeds),
                    "spearman": float(np.mean(correlations)),
                    "spearman_min": float(np.min(correlations)),
                    "median_realised_over_predicted": float(np.mean(ratios)),
                }
            )
    return rows


def add_comparisons(rows: list[dict[str, Any]], results: Sequence[RunResult]) -> None:
    """Add the 95 % CI half-width and the ratio to round-robin to each summary row."""
    baseline = {
        r["scene"]: r["entropy_reduction_per_step"] for r in rows if r["agent"] == "round_robin"
    }
    for row in rows:
        values = [r.entropy_reduction_per_step for r in runs_of(results, row)]
        row["ci95"] = confidence_interval(values)
        base = baseline.get(row["scene"])
        row["vs_round_robin"] = row["entropy_reduction_per_step"] / base if base else None


def main(argv: Sequence[str] | None = None) -> None:
    p = parser(__doc__.splitlines()[0], seeds=3, episode_length=100, quick_length=30)
    p.add_argument("--scenes", nargs="+", default=list(SCENE_NAMES), choices=SCENE_NAMES)
    p.add_argument("--agents", nargs="+", default=list(DEFAULT_AGENTS), choices=list(AGENTS))
    p.add_argument(
        "--calibration-seeds",
        type=int,
        default=1,
        help="episodes per scene for the rank correlation (0: skip)",
    )
    args = p.parse_args(argv)
    if args.calibration_seeds < 0:
        p.error(f"--calibration-seeds must be >= 0, got {args.calibration_seeds}")
    env_kwargs, seeds, out = resolve(args, "calibration")
    env_ids = [f"ManySensor/{s}-v0" for s in args.scenes]
    conditions = [Condition(AGENTS[name]) for name in args.agents]
    scenes = [SceneTarget(env_id) for env_id in env_ids]
    results, rows = run_conditions(conditions, scenes, seeds, env_kwargs, out, args.backend)
    add_comparisons(rows, results)
    write_csv(out / "summary.csv", rows, list(rows[0]))  # with the comparisons
    write_report(
        out,
        "Calibrated scheduler",
        "Entropy reduction per step (bits, mean over seeds) with the half-width of its 95 % "
        "confidence interval (Student t), its ratio to round-robin in the same scene, SC/S, "
        "and the first time the object of interest was seen (mean over the runs that saw it).",
        rows,
        COLUMNS,
        env_kwargs,
        seeds,
    )
    if args.calibration_seeds:
        calibration = calibration_rows(env_ids, list(range(args.calibration_seeds)), env_kwargs)
        write_csv(out / "calibration.csv", calibration, list(calibration[0]))
        table = markdown_table(calibration)
        write_text(out / "calibration.md", "# Predicted vs realised gain\n\n" + table)
        print(table)


if __name__ == "__main__":
    main()
