"""Drawing problems and plans in the style of [S] Fig. 4 (world coordinates)."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from agents.som.plan import Plan  # noqa: E402
from agents.som.problem import Problem  # noqa: E402
from envs.atomic_files import atomic_path  # noqa: E402


def draw_plan(
    problem: Problem, plan: Plan | None = None, ax: Axes | None = None, title: str | None = None
) -> Axes:
    """Regions coloured by reward (dark = low, orange = high; observed ones filled) and each
    robot's path with its waypoints; fixed starts are squares, fixed ends triangles."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    rewards = problem.rewards
    lo, hi = rewards.min(), rewards.max()
    cmap = matplotlib.colormaps["copper"]
    seen = set() if plan is None else set().union(*map(set, plan.observed))
    for k, node in enumerate(problem.nodes):
        c = cmap(0.0 if hi == lo else (node.reward - lo) / (hi - lo))
        ax.add_patch(
            PolygonPatch(
                node.polygon,
                closed=True,
                fill=k in seen,
                alpha=0.25 if k in seen else 0.9,
                facecolor=c,
                edgecolor=c,
                lw=1.0,
            )
        )
    if plan is not None:
        colours = matplotlib.colormaps["tab10"]
        for i, (robot, path) in enumerate(zip(problem.robots, plan.paths, strict=True)):
            if path.shape[0] == 0:
                continue
            pts = np.vstack([path, path[:1]]) if robot.mode.closed else path
            ax.plot(
                pts[:, 0],
                pts[:, 1],
                "-",
                color=colours(i % 10),
                lw=1.8,
                label=f"robot {i + 1}: cost {plan.costs[i]:.0f} / {robot.budget:.0f}",
            )
            ax.plot(path[:, 0], path[:, 1], "o", color=colours(i % 10), ms=3)
            if robot.start is not None:
                ax.plot(*robot.start, "s", color="k", ms=7)
            if robot.end is not None:
                ax.plot(*robot.end, "^", color="k", ms=7)
        ax.legend(loc="upper right", fontsize=7)
    xmin, ymin, xmax, ymax = problem.bounds
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    if title is None and plan is not None:
        title = f"reward {plan.reward:g} of {problem.total_reward:g}"
    if title:
        ax.set_title(title)
    return ax


def save_plan_figure(
    problem: Problem, plan: Plan | None, path: str | os.PathLike, title: str | None = None
) -> None:
    """Draw ``draw_plan`` into a 6 x 6 inch figure and write it to ``path`` at 120 dpi.

    The image is written atomically (:func:`envs.atomic_files.atomic_path`), so an interrupted
    run never leaves a truncated figure. The format follows the suffix of ``path`` (e.g.
    ``.png``, ``.pdf``).
    """
    path = Path(path)
    fig, ax = plt.subplots(figsize=(6, 6))
    try:
        draw_plan(problem, plan, ax, title)
        fig.tight_layout()
        with atomic_path(path, suffix=path.suffix) as tmp:
            fig.savefig(tmp, dpi=120)
    finally:
        plt.close(fig)
