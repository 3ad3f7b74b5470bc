"""Figures of the online team experiments: box plots per setting ([S] Figs. 14-16) and a strip
of snapshots of one episode ([S] Figs. 12-13): explored area (yellow), executed paths
(dotted), planned paths (solid), long-range points (pink) and close-range points (brown)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from envs.outdoor import GROUND  # noqa: E402
from envs.result_files import save_figure  # noqa: E402
from envs.team import TeamWorld  # noqa: E402


def box(groups: dict[str, NDArray], path: Path, ylabel: str, title: str) -> None:
    """One box (with the runs as dots) per labelled group."""
    fig, ax = plt.subplots(figsize=(max(5, 1.1 * len(groups)), 4))
    labels = list(groups)
    ax.boxplot([groups[k] for k in labels], showfliers=False)
    for j, k in enumerate(labels):
        ax.plot(np.full(len(groups[k]), j + 1.0), groups[k], "k.", alpha=0.6)
    ax.set_xticks(np.arange(1, len(labels) + 1), labels, rotation=20)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


@dataclass(frozen=True)
class Snapshot:
    step: int
    explored: NDArray[np.bool_]
    trails: tuple[NDArray[np.float64], ...]
    planned: tuple[NDArray[np.float64], ...]
    revealed: NDArray[np.bool_]
    observations: NDArray[np.float64]
    primary: float


class Recorder:
    """``on_step`` hook of :func:`agents.team.episode.run_episode` keeping a snapshot at each
    of the given steps (call :meth:`snap` for the final state)."""

    def __init__(self, steps: tuple[int, ...]) -> None:
        self.steps = set(steps)
        self.snapshots: list[Snapshot] = []

    def __call__(self, world: TeamWorld, agent) -> None:
        if world.steps in self.steps and all(s.step != world.steps for s in self.snapshots):
            self.snap(world, agent)

    def snap(self, world: TeamWorld, agent) -> None:
        planned = agent.remaining_paths(world) if hasattr(agent, "remaining_paths") else []
        self.snapshots.append(
            Snapshot(
                world.steps,
                world.explored_map().copy(),
                tuple(np.array(t) for t in world.trails),
                tuple(planned),
                world.revealed.copy(),
                world.observation_points(),
                world.primary_reward,
            )
        )


def _length(path: NDArray[np.float64]) -> float:
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T))) if len(path) > 1 else 0.0


def strip(world: TeamWorld, snaps: list[Snapshot], path: Path, title: str) -> None:
    """One panel per snapshot, stacked vertically (the world is wide)."""
    cfg = world.config
    cloud = world.layout.cloud
    is_obj = cloud.labels != GROUND
    fig, axes = plt.subplots(len(snaps), 1, figsize=(11, 4.1 * len(snaps)), squeeze=False)
    total = float(world.truth_rewards.sum())
    for ax, s in zip(axes[:, 0], snaps, strict=True):
        ax.imshow(
            s.explored,
            origin="lower",
            extent=(0, cfg.width, 0, cfg.height),
            cmap=ListedColormap(["white", "khaki"]),
            vmin=0,
            vmax=1,
        )
        ax.scatter(*cloud.points[~s.revealed & is_obj][::7, :2].T, s=0.2, c="0.75")
        seen = s.revealed & is_obj
        near = np.zeros(len(cloud), dtype=bool)
        idx = np.flatnonzero(seen)
        if len(idx):
            d, _ = cKDTree(s.observations).query(cloud.points[idx, :2])
            near[idx[d <= cfg.close_range]] = True
        ax.scatter(*cloud.points[seen & ~near][::3, :2].T, s=0.3, c="hotpink")
        ax.scatter(*cloud.points[near][::3, :2].T, s=0.3, c="saddlebrown")
        for i, t in enumerate(s.trails):
            ax.plot(t[:, 0], t[:, 1], ":", color=f"C{i}", lw=1.5)
            ax.plot(*t[0], "o", color=f"C{i}", ms=4)
        for i, p in enumerate(s.planned):
            if len(p) > 1:
                ax.plot(p[:, 0], p[:, 1], "-", color=f"C{i}", lw=1.2)
        ax.set_xlim(0, cfg.width)
        ax.set_ylim(0, cfg.height)
        ax.set_aspect("equal")
        ax.set_title(
            f"step {s.step} (mean travel {np.mean([_length(t) for t in s.trails]):.0f} m): "
            f"observed {s.primary:g}/{total:g} weighted primary parts",
            fontsize=9,
        )
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
