"""Pictures of the map, the robot and its cameras (matplotlib, off-screen).

:func:`draw_world` draws into a 3-D axes: occupied voxels coloured by height, the robot's
collision mesh, every camera's optical axis and the frusta of the active ones. :func:`render_rgb`
returns such a picture of an environment as an ``(H, W, 3)`` uint8 array.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.occupancy import OccupancyMap

MAX_VOXELS = 20_000
FRUSTUM_DEPTH = 1.0  # m drawn of an active camera's viewing pyramid
VIEW_HALF_WIDTH = 3.0  # m around the robot


def _frustum_segments(
    position: NDArray[np.float64], rotation: NDArray[np.float64], k: DepthCameraIntrinsics
) -> list[NDArray[np.float64]]:
    x = np.tan(k.fov_horizontal / 2) * FRUSTUM_DEPTH
    y = np.tan(k.fov_vertical / 2) * FRUSTUM_DEPTH
    corners = np.array([[-x, -y, FRUSTUM_DEPTH], [x, -y, FRUSTUM_DEPTH], [x, y, FRUSTUM_DEPTH]])
    corners = np.vstack([corners, [-x, y, FRUSTUM_DEPTH]]) @ rotation.T + position
    edges = [np.stack([position, c]) for c in corners]
    return edges + [np.stack([corners[i], corners[(i + 1) % 4]]) for i in range(4)]


def draw_world(
    axes,  # noqa: ANN001 - a matplotlib Axes3D
    grid: OccupancyMap,
    robot_triangles: NDArray[np.float64],
    camera_positions: NDArray[np.float64],
    camera_rotations: NDArray[np.float64],
    intrinsics: DepthCameraIntrinsics,
    active: Sequence[int] = (),
    center: NDArray[np.float64] | None = None,
    seed: int = 0,
) -> None:
    """Draw occupied voxels, the robot (triangles (F, 3, 3)) and cameras (K, 3), (K, 3, 3)."""
    voxels = grid.index_to_world(np.argwhere(grid.occupied_mask()))
    if len(voxels) > MAX_VOXELS:
        voxels = voxels[np.random.default_rng(seed).choice(len(voxels), MAX_VOXELS, replace=False)]
    if len(voxels):
        axes.scatter(*voxels.T, c=voxels[:, 2], cmap="viridis", s=2, marker="s", linewidths=0)
    axes.add_collection3d(
        Poly3DCollection(robot_triangles, facecolor="0.5", edgecolor="none", alpha=0.4)
    )
    axes.quiver(*camera_positions.T, *(camera_rotations[:, :, 2] * 0.25).T, color="0.2", lw=0.8)
    segments = [
        s
        for k in active
        for s in _frustum_segments(camera_positions[k], camera_rotations[k], intrinsics)
    ]
    if segments:
        axes.add_collection3d(Line3DCollection(segments, colors="red", linewidths=1.2))
    middle = camera_positions.mean(axis=0) if center is None else center
    for setter, m in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), middle, strict=True):
        setter(m - VIEW_HALF_WIDTH, m + VIEW_HALF_WIDTH)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")


def render_rgb(model, active: Sequence[int], size: tuple[int, int] = (640, 480)) -> NDArray:  # noqa: ANN001
    """(H, W, 3) uint8 picture of a :class:`~envs.scheduling.model.SchedulingModel`."""
    figure = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_subplot(projection="3d")
    mesh, _ = model.robot.collision_mesh()
    positions, rotations = model.camera_poses()
    base, _ = model.base_pose()
    draw_world(
        axes, model.grid, mesh.triangles, positions, rotations, model.intrinsics, active, base
    )
    axes.set_title(
        f"t = {model.time:.2f} s, step {model.step_index}, active: "
        + (", ".join(model.camera_names[k] for k in active) or "none"),
        fontsize=8,
    )
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
