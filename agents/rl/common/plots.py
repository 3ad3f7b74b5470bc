"""Training curves of one or more runs (evaluation and training-episode entropy reduction)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.rl.common.logs import read_table
from envs.result_files import save_figure


def _column(rows: list[dict[str, str]], key: str) -> np.ndarray:
    return np.array([float(r[key]) for r in rows])


def plot_training(run_dirs: Path | Sequence[Path], path: Path, window: int = 20) -> Path:
    """Left: deterministic evaluation H_0 − IG/S (bits) vs steps, reference schedulers dashed.
    Right: the same metric over training episodes (moving mean over ``window`` episodes)."""
    folders = [run_dirs] if isinstance(run_dirs, Path) else list(run_dirs)
    figure, (left, right) = plt.subplots(1, 2, figsize=(12, 4.5))
    references: dict[str, float] = {}
    for folder in folders:
        label = folder.name
        evaluations = read_table(folder / "evaluations.csv")
        if evaluations:
            left.plot(
                _column(evaluations, "timesteps"),
                _column(evaluations, "entropy_reduction_per_step"),
                marker="o",
                label=label,
            )
        episodes = read_table(folder / "episodes.csv")
        if episodes:
            values = _column(episodes, "entropy_reduction_per_step")
            kernel = np.ones(min(window, len(values))) / min(window, len(values))
            smooth = np.convolve(values, kernel, mode="valid")
            steps = _column(episodes, "timesteps")[len(values) - len(smooth) :]
            right.plot(steps, smooth, label=label)
        if (folder / "reference.json").exists():
            for name, metrics in json.loads((folder / "reference.json").read_text()).items():
                references.setdefault(name, metrics["entropy_reduction_per_step"])
    for i, (name, value) in enumerate(references.items()):
        for axis in (left, right):
            axis.axhline(value, color=f"C{len(folders) + i}", linestyle="--", label=name)
    left.set_title("evaluation (deterministic, fixed seeds)")
    right.set_title(f"training episodes (mean of {window})")
    for axis in (left, right):
        axis.set_xlabel("environment steps")
        axis.set_ylabel("entropy reduction per step H_0 − IG/S [bits]")
        axis.legend(fontsize=8)
    save_figure(figure, path)
    plt.close(figure)
    return path
