"""Plots and tables shared by the scheduling experiments (per-step curves, metric bars, grids).

Every function takes harness results (:class:`~experiments.harness.RunResult`) or summary rows
(:func:`~experiments.harness.summarise`) and writes through the atomic writers of
:mod:`envs.result_files`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from envs.result_files import save_figure
from experiments.harness import RunResult


def plot_curves(
    results: Sequence[RunResult], x_axis: str, path: Path, from_start: bool = False
) -> None:
    """Entropy reduction and SC per step or per simulated time, one column per scene.

    Mean ± std over seeds; with ``x_axis="time"`` each agent's x is its seeds' mean simulated
    time at each step (s). The reduction is counted from the map after step 1, or with
    ``from_start`` from the empty map at step 0 / time 0 (needed when agents insert different
    amounts in their first step, e.g. different K_max); those curves are drawn as steps,
    since the map changes only when a step completes.
    """
    scenes = list(dict.fromkeys(r.scene for r in results))
    agents = list(dict.fromkeys(r.agent for r in results))
    figure, axes = plt.subplots(
        2, len(scenes), figsize=(5 * len(scenes), 7), squeeze=False, layout="constrained"
    )
    for col, scene in enumerate(scenes):
        for agent in agents:
            runs = [r for r in results if r.scene == scene and r.agent == agent]
            if not runs:
                continue
            start = 0 if from_start else 1  # x of the first point: step 0 / t = 0, or step 1
            entropy = np.array([_entropy_curve(r, from_start) for r in runs])
            reduction = entropy[:, :1] - entropy
            surface = np.array([[0.0] * from_start + r.surface_count for r in runs])
            if x_axis == "step":
                x = np.arange(start, start + reduction.shape[1])
            else:
                x = np.mean([[0.0] * from_start + r.sim_time for r in runs], axis=0)
            for row, values in enumerate((reduction, surface)):
                mean, std = values.mean(axis=0), values.std(axis=0)
                style = "steps-post" if from_start else "default"
                axes[row, col].plot(x, mean, label=agent, drawstyle=style)
                axes[row, col].fill_between(
                    x, mean - std, mean + std, alpha=0.2, step="post" if from_start else None
                )
        axes[0, col].set_title(scene)
        since = "the start" if from_start else "step 1"
        axes[0, col].set_ylabel(f"entropy reduction since {since} [bits]")
        axes[1, col].set_ylabel("surface voxels SC_t")
        axes[1, col].set_xlabel("step" if x_axis == "step" else "simulated time [s]")
    axes[0, 0].legend(fontsize="small")
    save_figure(figure, path)
    plt.close(figure)


def _entropy_curve(run: RunResult, from_start: bool) -> list[float]:
    """IG_t per step, preceded by H_0 (= reduction per step + IG/S) with ``from_start``."""
    initial = run.entropy_reduction_per_step + run.ig_per_step
    return [initial] * from_start + list(run.map_entropy)


def curve_rows(results: Sequence[RunResult]) -> list[dict[str, Any]]:
    """One CSV row per (run, step): IG_t (bits), SC_t (voxels), sim time (s), cameras."""
    return [
        {
            "agent": r.agent,
            "scene": r.scene,
            "seed": r.seed,
            "step": t + 1,
            "sim_time": r.sim_time[t],
            "map_entropy": r.map_entropy[t],
            "surface_count": r.surface_count[t],
            "cameras": " ".join(map(str, r.cameras[t])),
        }
        for r in results
        for t in range(len(r.map_entropy))
    ]


def plot_bars(rows: Sequence[Mapping[str, Any]], metrics: Sequence[str], path: Path) -> None:
    """Mean ± std of summary ``metrics`` per agent (bars), one panel per (metric, scene)."""
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    figure, axes = plt.subplots(
        len(metrics), len(scenes), figsize=(1 + 4.5 * len(scenes), 3.2 * len(metrics))
    )
    axes = np.atleast_2d(axes).reshape(len(metrics), len(scenes))
    for col, scene in enumerate(scenes):
        mine = [r for r in rows if r["scene"] == scene]
        labels = [r["agent"] for r in mine]
        for row, metric in enumerate(metrics):
            ax = axes[row, col]
            values = [np.nan if r[metric] is None else r[metric] for r in mine]
            errors = [r.get(f"{metric}_std") or 0.0 for r in mine]
            ax.bar(range(len(mine)), values, yerr=errors, capsize=3)
            ax.set_xticks(range(len(mine)), labels, rotation=45, ha="right", fontsize="small")
            ax.set_ylabel(metric.replace("_", " "))
            if row == 0:
                ax.set_title(scene)
    save_figure(figure, path)
    plt.close(figure)


def plot_grid(
    values: NDArray[np.float64],
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    title: str,
    path: Path,
) -> None:
    """Heat map of a (rows, cols) table of numbers (NaN = missing), each cell annotated."""
    figure, ax = plt.subplots(figsize=(1.5 + 1.2 * len(col_labels), 1 + 0.6 * len(row_labels)))
    image = ax.imshow(values, cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(col_labels)), col_labels)
    ax.set_yticks(range(len(row_labels)), row_labels)
    for (i, j), v in np.ndenumerate(values):
        if np.isfinite(v):
            ax.text(j, i, f"{v:.4g}", ha="center", va="center", color="w", fontsize="small")
    ax.set_title(title)
    figure.colorbar(image, ax=ax)
    save_figure(figure, path)
    plt.close(figure)
