"""Figures of the perception model: a part's viewpoint region ([S] Fig. 8) and plans drawn over
the perceived point cloud ([S] Fig. 10). Top views, world coordinates in metres."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from agents.som.perception.pipeline import Perception  # noqa: E402
from agents.som.perception.regions import occlusion_angles  # noqa: E402
from agents.som.plan import Plan  # noqa: E402
from agents.som.plotting import draw_plan  # noqa: E402
from agents.som.problem import Problem  # noqa: E402

__all__ = ["draw_cloud", "part_region_figure", "plan_over_cloud"]


def draw_cloud(ax: Axes, perception: Perception, max_points: int = 20_000, seed: int = 0) -> None:
    """Non-ground voxel centroids from above, coloured by part (grey: not in any object)."""
    seg = perception.segmentation
    rng = np.random.default_rng(seed)
    idx = rng.permutation(len(seg.points))[:max_points]
    pts, part = seg.points[idx], seg.part_of[idx]
    cmap = matplotlib.colormaps["tab20"]
    colours = np.where(part[:, None] >= 0, cmap(np.mod(part, 20)), (0.6, 0.6, 0.6, 1.0))
    ax.scatter(pts[:, 0], pts[:, 1], s=0.3, c=colours, linewidths=0)


def plan_over_cloud(
    problem: Problem, plan: Plan | None, perception: Perception, title: str | None = None
) -> Figure:
    """[S] Fig. 10: the point cloud, viewpoint regions coloured by reward and the team's paths."""
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_cloud(ax, perception)
    draw_plan(problem, plan, ax, title)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig


def part_region_figure(perception: Perception, part: int, n_vectors: int = 150) -> Figure:
    """[S] Fig. 8 for one part: left, its object from above with the part in purple, a subset of
    the occlusion vectors (black) and the viewing angle (dashed red); right, the region."""
    seg, cfg = perception.segmentation, perception.config
    p = perception.parts[part]
    obj = p.object
    others = seg.points[(seg.object_of == obj) & (seg.part_of != part)]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.5))
    rng = np.random.default_rng(cfg.seed)
    for ax in (left, right):
        ax.scatter(others[:, 0], others[:, 1], s=2, c="0.6", linewidths=0)
        ax.scatter(p.points[:, 0], p.points[:, 1], s=4, c="purple", linewidths=0)
        ax.set_aspect("equal")
    a = p.points[rng.integers(len(p.points), size=n_vectors * 4)]
    b = others[rng.integers(len(others), size=n_vectors * 4)] if len(others) else a
    d = b - a
    flat = np.abs(d[:, 2]) <= np.tan(cfg.vertical_limit) * np.hypot(d[:, 0], d[:, 1])
    for s, e in zip(a[flat][:n_vectors], b[flat][:n_vectors], strict=False):
        left.plot([s[0], e[0]], [s[1], e[1]], "k-", lw=0.3, alpha=0.6)
    c = p.centroid
    for ang in p.view:
        left.plot(
            [c[0], c[0] + cfg.range_max * np.cos(ang)],
            [c[1], c[1] + cfg.range_max * np.sin(ang)],
            "r--",
            lw=1.5,
        )
    n_occ = len(occlusion_angles(p.points, others, cfg.vertical_limit))
    left.set_title(f"part {part} of object {obj}: {n_occ} occlusion vectors kept")
    right.add_patch(PolygonPatch(p.polygon, closed=True, alpha=0.4, facecolor="purple"))
    right.plot(*np.vstack([p.polygon, p.polygon[:1]]).T, "-", color="purple")
    width = np.degrees(p.view[1] - p.view[0])
    right.set_title(f"viewpoint region: {width:.0f} deg, {cfg.range_min:g}-{cfg.range_max:g} m")
    right.autoscale_view()
    fig.tight_layout()
    return fig
