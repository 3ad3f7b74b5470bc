"""Figures of the online team experiments: box plots per setting ([S] Figs. 14-16) and a strip
of snapshots of one episode ([S] Figs. 12-13), each panel drawn by
:func:`envs.team.render.draw_frame` (explored area, executed and planned paths, known regions
by reward, exploration goals, sensor circles, long- and close-range points)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from envs.result_files import save_figure  # noqa: E402
from envs.team import TeamWorld  # noqa: E402
from envs.team.render import Frame, draw_frame  # noqa: E402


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


class Recorder:
    """``on_step`` hook of :func:`agents.team.episode.run_episode` keeping a
    :class:`envs.team.render.Frame` (with the agent's planned paths) at each of the given steps
    (call :meth:`snap` for the final state)."""

    def __init__(self, steps: tuple[int, ...]) -> None:
        self.steps = set(steps)
        self.snapshots: list[Frame] = []

    def __call__(self, world: TeamWorld, agent) -> None:
        if world.steps in self.steps and all(s.step != world.steps for s in self.snapshots):
            self.snap(world, agent)

    def snap(self, world: TeamWorld, agent) -> None:
        planned = agent.remaining_paths(world) if hasattr(agent, "remaining_paths") else []
        self.snapshots.append(Frame.of(world, tuple(planned)))


def strip(world: TeamWorld, snaps: list[Frame], path: Path, title: str) -> None:
    """One panel per snapshot (:func:`envs.team.render.draw_frame`), stacked vertically (the
    world is wide)."""
    fig, axes = plt.subplots(len(snaps), 1, figsize=(11, 4.1 * len(snaps)), squeeze=False)
    for ax, s in zip(axes[:, 0], snaps, strict=True):
        draw_frame(ax, world, s)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
