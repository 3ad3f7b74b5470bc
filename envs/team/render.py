"""Pictures of the team world like [S] Fig. 12 (matplotlib, off-screen).

A :class:`Frame` copies what one picture shows of a :class:`envs.team.world.TeamWorld` at one
step; :func:`draw_frame` draws it into a 2-D axes in world metres (x east, y north):

* the explored raster (khaki), the object points not yet revealed (grey), revealed by the
  long-range sensor (pink) and seen within the close range of an observation (brown);
* the known primary viewpoint regions filled by reward (colour bar) and the circular regions of
  the exploration goals not yet explored (blue outlines);
* each robot's executed path (dotted, its start a dot), planned path when the frame has one
  (solid), current pose (a triangle; grey edge when its budget is spent) and, for robots with
  budget left, its long-range (dashed) and close-range (solid) sensor circles.

:func:`render_rgb` returns such a picture as an (H, W, 3) uint8 array (the environments'
``render_mode="rgb_array"``); the experiments' strips draw several frames into one figure.
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.colors import ListedColormap, Normalize  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from envs.outdoor import GROUND  # noqa: E402
from envs.team.regions import circle_polygon  # noqa: E402
from envs.team.world import TeamWorld  # noqa: E402

__all__ = ["Frame", "draw_frame", "render_rgb"]

# Every n-th object point drawn (the full cloud holds far more points than an image has pixels).
HIDDEN_STRIDE = 7
SEEN_STRIDE = 3


@dataclass(frozen=True)
class Frame:
    """The world's state at step ``step``: explored raster (ny, nx), executed trails (R arrays
    (T, 2)), planned paths (R arrays (M, 2) or none), revealed mask over the cloud (N,), every
    observation position (K, 2), primary reward observed, robot positions (R, 2), alive (R,),
    known primary regions (polygons (V, 2) and rewards) and unexplored goal centres (G, 2)."""

    step: int
    explored: NDArray[np.bool_]
    trails: tuple[NDArray[np.float64], ...]
    planned: tuple[NDArray[np.float64], ...]
    revealed: NDArray[np.bool_]
    observations: NDArray[np.float64]
    primary: float
    positions: NDArray[np.float64]
    alive: NDArray[np.bool_]
    known: tuple[NDArray[np.float64], ...]
    known_rewards: NDArray[np.float64]
    goals: NDArray[np.float64]

    @classmethod
    def of(cls, world: TeamWorld, planned: tuple[NDArray[np.float64], ...] = ()) -> Frame:
        """A copy of ``world``'s current state, with the agent's ``planned`` paths if any."""
        return cls(
            step=world.steps,
            explored=world.explored_map().copy(),
            trails=tuple(np.array(t) for t in world.trails),
            planned=tuple(np.asarray(p, dtype=np.float64) for p in planned),
            revealed=world.revealed.copy(),
            observations=world.observation_points(),
            primary=world.primary_reward,
            positions=world.positions.copy(),
            alive=world.alive.copy(),
            known=tuple(r.polygon.copy() for r in world.known),
            known_rewards=np.array([r.reward for r in world.known], dtype=np.float64),
            goals=world.goals[~world.goal_explored].copy(),
        )


def _length(path: NDArray[np.float64]) -> float:
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T))) if len(path) > 1 else 0.0


def _points(ax: Axes, world: TeamWorld, frame: Frame) -> None:
    """Object points: hidden (grey), revealed (pink), within close range of an observation
    (brown)."""
    cloud = world.layout.cloud
    is_obj = cloud.labels != GROUND
    ax.scatter(*cloud.points[~frame.revealed & is_obj][::HIDDEN_STRIDE, :2].T, s=0.2, c="0.75")
    seen = frame.revealed & is_obj
    near = np.zeros(len(cloud), dtype=bool)
    idx = np.flatnonzero(seen)
    if len(idx):
        d, _ = cKDTree(frame.observations).query(cloud.points[idx, :2])
        near[idx[d <= world.config.close_range]] = True
    ax.scatter(*cloud.points[seen & ~near][::SEEN_STRIDE, :2].T, s=0.3, c="hotpink")
    ax.scatter(*cloud.points[near][::SEEN_STRIDE, :2].T, s=0.3, c="saddlebrown")


def _regions(ax: Axes, world: TeamWorld, frame: Frame, colorbar: bool) -> None:
    """Known primary regions filled by reward (one scale for every frame of the world: 0 to
    the largest ground-truth reward) and the unexplored goals' circular regions."""
    cfg = world.config
    if len(frame.goals):
        circles = [circle_polygon(g, cfg.close_range, cfg.goal_vertices) for g in frame.goals]
        ax.add_collection(
            PolyCollection(circles, facecolors="none", edgecolors="steelblue", lw=0.3, alpha=0.6)
        )
    norm = Normalize(0.0, float(world.truth_rewards.max()))
    polys = PolyCollection(
        list(frame.known), array=frame.known_rewards, cmap="viridis", norm=norm, alpha=0.6, lw=0.3
    )
    polys.set_edgecolor("k")
    ax.add_collection(polys)
    if colorbar:
        ax.figure.colorbar(polys, ax=ax, fraction=0.015, pad=0.01, label="region reward")


def _robots(ax: Axes, world: TeamWorld, frame: Frame) -> None:
    cfg = world.config
    for i, t in enumerate(frame.trails):
        colour = f"C{i}"
        ax.plot(t[:, 0], t[:, 1], ":", color=colour, lw=1.5)
        ax.plot(*t[0], "o", color=colour, ms=4)
        if i < len(frame.planned) and len(frame.planned[i]) > 1:
            ax.plot(*frame.planned[i].T, "-", color=colour, lw=1.2)
        pos = frame.positions[i]
        live = bool(frame.alive[i])
        ax.plot(*pos, "^", color=colour, ms=7, mec="k" if live else "0.6", mew=0.8)
        if live:
            for radius, style in ((cfg.long_range, "--"), (cfg.close_range, "-")):
                ax.add_patch(Circle(pos, radius, fill=False, ec=colour, ls=style, lw=0.8))


def draw_frame(ax: Axes, world: TeamWorld, frame: Frame, colorbar: bool = True) -> None:
    """Draw ``frame`` of ``world`` into ``ax`` (the whole world, equal aspect) with a title of
    the step, mean travel and weighted primary parts observed."""
    cfg = world.config
    ax.imshow(
        frame.explored,
        origin="lower",
        extent=(0, cfg.width, 0, cfg.height),
        cmap=ListedColormap(["white", "khaki"]),
        vmin=0,
        vmax=1,
    )
    _points(ax, world, frame)
    _regions(ax, world, frame, colorbar)
    _robots(ax, world, frame)
    ax.set_xlim(0, cfg.width)
    ax.set_ylim(0, cfg.height)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    travel = np.mean([_length(t) for t in frame.trails])
    ax.set_title(
        f"step {frame.step} (mean travel {travel:.0f} m): observed {frame.primary:g}/"
        f"{float(world.truth_rewards.sum()):g} weighted primary parts, {len(frame.known)} known "
        f"regions, {len(frame.goals)} goals left",
        fontsize=9,
    )


def render_rgb(
    world: TeamWorld,
    planned: tuple[NDArray[np.float64], ...] = (),
    width: int = 1200,
) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 picture of ``world`` now, ``width`` pixels wide (H follows the world's
    aspect ratio)."""
    cfg = world.config
    dpi = 100
    w_in = width / dpi
    h_in = max(2.0, w_in * cfg.height / cfg.width + 1.0)  # + title and axis labels
    figure = Figure(figsize=(w_in, h_in), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    draw_frame(ax, world, Frame.of(world, planned))
    figure.tight_layout()
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
