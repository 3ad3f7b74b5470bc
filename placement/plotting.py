"""Pictures: the robot with candidate mounts, task configurations, Pareto fronts with baselines,
populations and designs' coverage."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from envs.robot import Robot  # noqa: E402
from placement.tasks import Task  # noqa: E402


def draw_robot(ax, robot: Robot, alpha: float = 0.35) -> None:
    """Robot collision mesh at its current configuration on a 3-D axis, equal aspect."""
    mesh, _ = robot.collision_mesh()
    triangles = mesh.vertices[mesh.faces]
    ax.add_collection3d(Poly3DCollection(triangles, facecolor="0.6", edgecolor="none", alpha=alpha))
    low, high = mesh.bounds
    centre, half = (low + high) / 2, (high - low).max() / 2 + 0.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def draw_sensors(
    ax, positions: NDArray, directions: NDArray, colour: str = "tab:red", length: float = 0.12
) -> None:
    """Sensor positions (K, 3) with view-direction arrows (K, 3) on a 3-D axis."""
    ax.scatter(*positions.T, color=colour, s=12, depthshade=False)
    ax.quiver(*positions.T, *(directions * length).T, color=colour, linewidth=1)


def configurations_figure(robot: Robot, task: Task) -> Figure:
    """One 3-D panel per configuration of ``task``; lifted end-effectors named in the title."""
    count = len(task.configurations)
    columns = min(count, 5)
    rows = -(-count // columns)
    figure = plt.figure(figsize=(3.2 * columns, 3.2 * rows))
    for t, configuration in enumerate(task.configurations):
        configuration.apply(robot)
        ax = figure.add_subplot(rows, columns, t + 1, projection="3d")
        draw_robot(ax, robot, alpha=0.6)
        free = [e for e, c in zip(task.end_effectors, configuration.contacts, strict=True) if not c]
        ax.set_title(f"{task.name} {t + 1}" + (f" (lifted: {', '.join(free)})" if free else ""))
        ax.view_init(elev=20, azim=-60)
    figure.tight_layout()
    return figure


def front_figure(
    initial: NDArray,
    final: NDArray,
    fronts: Mapping[str, NDArray],
    baselines: Mapping[str, tuple[int, float]],
) -> Figure:
    """[P] Fig. 6: populations (N, 2: count, sphere %), fronts (M, 2), baselines."""
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    left.scatter(initial[:, 0], initial[:, 1], s=8, color="0.6", label="initial population")
    left.scatter(final[:, 0], final[:, 1], s=8, color="tab:blue", label="final population")
    for (label, front), style in zip(fronts.items(), ("o-", "x--", ":"), strict=False):
        right.plot(front[:, 0], front[:, 1], style, ms=3, color="tab:blue", label=label)
    for (name, (count, coverage)), marker in zip(baselines.items(), "s^vD<>ph", strict=False):
        right.scatter([count], [coverage], marker=marker, s=40, label=name)
    for ax in (left, right):
        ax.set_xlabel("number of sensors")
        ax.set_ylabel("spherical coverage (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    figure.tight_layout()
    return figure


def sensors_figure(robot: Robot, positions: NDArray, directions: NDArray, title: str) -> Figure:
    """The robot at its current posture with sensors (world (K, 3) each), two viewpoints."""
    figure = plt.figure(figsize=(10, 5))
    for i, (elev, azim) in enumerate(((25, -60), (-25, 120))):
        ax = figure.add_subplot(1, 2, i + 1, projection="3d")
        draw_robot(ax, robot)
        draw_sensors(ax, positions, directions)
        ax.view_init(elev=elev, azim=azim)
    figure.suptitle(title)
    figure.tight_layout()
    return figure


def world_poses(
    robot: Robot, links: Sequence[str], positions: NDArray, rotations: NDArray
) -> tuple[NDArray, NDArray]:
    """World positions (K, 3) and view directions (K, 3) of link-frame mounts at the posture."""
    out_p, out_d = [], []
    for link, position, rotation in zip(links, positions, rotations, strict=True):
        origin, frame = robot.link_pose(link)
        out_p.append(origin + frame @ position)
        out_d.append(frame @ rotation[:, 2])
    return np.array(out_p), np.array(out_d)


def coverage_bars_figure(overall: Mapping[str, tuple[float, float]]) -> Figure:
    """Horizontal bars of each named design's (spherical, task) coverage, fractions in [0, 1]."""
    names = list(overall)
    values = 100 * np.array([overall[n] for n in names], dtype=float).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(names) + 1.5))
    y = np.arange(len(names))
    ax.barh(y - 0.2, values[:, 0], 0.4, label="spherical")
    ax.barh(y + 0.2, values[:, 1], 0.4, label="task")
    ax.set_yticks(y, names)
    ax.invert_yaxis()
    ax.set_xlabel("coverage (%)")
    ax.legend()
    fig.tight_layout()
    return fig


def populations_figure(populations: Mapping[str, tuple[NDArray, NDArray]]) -> Figure:
    """Scatter of final populations: per name, sensor counts (N,) and spherical coverage (N,)
    as a fraction in [0, 1]."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, (counts, sphere) in populations.items():
        ax.scatter(counts, 100 * np.asarray(sphere), s=10, alpha=0.6, label=name)
    ax.set_xlabel("number of sensors")
    ax.set_ylabel("spherical coverage (%)")
    ax.legend()
    fig.tight_layout()
    return fig
