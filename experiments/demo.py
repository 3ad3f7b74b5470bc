"""Demo of the simulated world: every camera of a design renders into one occupancy map.

Loads the shipped robot in a scene, renders each camera of the design once (noise on, seeded),
inserts every cloud into the map and reports per-camera and whole-map statistics. Writes to
``results/demo/``: ``cameras.csv``, ``summary.md``, ``map.png`` (occupied voxels with the robot
and cameras), ``depth.png`` (all depth images) and ``map.bt`` (OctoMap binary).

    python -m experiments.demo [--scene demo_stairs] [--design PATH] [--seed 0]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from envs.camera import DepthFrame
from envs.cli_types import non_negative_int
from envs.occupancy import OccupancyMap
from envs.octomap_io import write_bt
from envs.raycast import RayScene
from envs.result_files import markdown_table, results_dir, save_figure, write_csv, write_text
from envs.rig import CameraRig
from envs.scenes import load_scene
from envs.sensor_model import SensorModel

COLUMNS = ("camera", "link", "valid_pixels", "free_updates", "hit_updates", "entropy_change_bits")
MAX_PLOTTED_VOXELS = 40_000


def _plot_map(grid: OccupancyMap, rig: CameraRig, path: Path, seed: int) -> None:
    centres = grid.index_to_world(np.argwhere(grid.occupied_mask()))
    if len(centres) > MAX_PLOTTED_VOXELS:
        keep = np.random.default_rng(seed).choice(len(centres), MAX_PLOTTED_VOXELS, replace=False)
        centres = centres[keep]
    figure = plt.figure(figsize=(9, 7))
    axes = figure.add_subplot(projection="3d")
    axes.scatter(*centres.T, c=centres[:, 2], cmap="viridis", s=1, marker="s", linewidths=0)
    mesh, _ = rig.robot.collision_mesh()
    axes.add_collection3d(
        Poly3DCollection(mesh.triangles, facecolor="0.55", edgecolor="none", alpha=0.35)
    )
    positions, rotations = rig.camera_poses()
    axes.quiver(*positions.T, *(rotations[:, :, 2] * 0.3).T, color="red", linewidth=1)
    half = 0.5 * np.ptp(centres, axis=0).max() if len(centres) else 2.0
    middle = centres.mean(axis=0) if len(centres) else positions.mean(axis=0)
    for setter, m in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), middle, strict=True):
        setter(m - half, m + half)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")
    axes.set_title(f"Occupied voxels (P ≥ {grid.sensor_model.occupied_threshold}), cameras in red")
    save_figure(figure, path)
    plt.close(figure)


def _plot_depths(
    frames: Sequence[DepthFrame], names: Sequence[str], path: Path, far: float
) -> None:
    columns = 5
    rows = int(np.ceil(len(frames) / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(3 * columns, 2.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, frame, name in zip(axes.ravel(), frames, names, strict=False):
        ax.imshow(frame.depth, cmap="magma", vmin=0.0, vmax=far)
        ax.set_title(name, fontsize=8)
    figure.suptitle("Depth images [m] (black/blank: no return in range)")
    save_figure(figure, path)
    plt.close(figure)


def run(scene_name: str, design: str | None, seed: int, out: Path) -> dict[str, float]:
    scene = load_scene(scene_name)
    rig = CameraRig(design)
    try:
        scene.apply(rig.robot)
        static_mesh, _ = scene.mesh()
        rays = RayScene(static_mesh, rig.robot)
        start = scene.configuration(0.0).base_position
        grid = OccupancyMap(center=start, size=15.0, sensor_model=SensorModel())
        rng = np.random.default_rng(seed)
        # Compile the kernels once outside the timed loop (numba caches them on disk after).
        warm_up = rig.render(0, rays, noise=False)
        OccupancyMap(center=warm_up.origin, size=1.0).insert_depth_frame(warm_up)
        rows, frames = [], []
        render_time = insert_time = 0.0
        for k, sensor in enumerate(rig.design.sensors):
            t0 = time.perf_counter()
            frame = rig.render(k, rays, rng=rng, noise=True)
            t1 = time.perf_counter()
            result = grid.insert_depth_frame(frame)
            t2 = time.perf_counter()
            render_time += t1 - t0
            insert_time += t2 - t1
            frames.append(frame)
            rows.append(
                {
                    "camera": sensor.name,
                    "link": sensor.link,
                    "valid_pixels": len(frame.points_world),
                    "free_updates": result.n_free_updates,
                    "hit_updates": result.n_hit_updates,
                    "entropy_change_bits": result.entropy_change,
                }
            )
        stats = {
            "cameras": rig.n_cameras,
            "voxels": grid.n_voxels,
            "known_voxels": int(grid.known_mask().sum()),
            "map_entropy_bits": grid.entropy,
            "surface_voxels": grid.surface_count,
            "mean_render_ms": 1e3 * render_time / rig.n_cameras,
            "mean_insert_ms": 1e3 * insert_time / rig.n_cameras,
        }
        write_csv(out / "cameras.csv", rows, COLUMNS)
        _plot_map(grid, rig, out / "map.png", seed)
        _plot_depths(frames, rig.names, out / "depth.png", rig.design.intrinsics.max_range)
        write_bt(grid, out / "map.bt")
        summary = (
            f"# Demo: design '{rig.design.name}' in scene '{scene.name}' (seed {seed})\n\n"
            + markdown_table(rows, COLUMNS)
            + "\n"
            + markdown_table([stats], list(stats))
        )
        write_text(out / "summary.md", summary)
        print(summary)
        print(f"wrote {out}/: cameras.csv summary.md map.png depth.png map.bt")
        return stats
    finally:
        rig.close()


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="demo_stairs", help="shipped scene name or JSON path")
    parser.add_argument("--design", default=None, help="design file (default: shipped design)")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the depth noise")
    parser.add_argument("--out", type=Path, default=None, help="output folder")
    args = parser.parse_args(argv)
    run(args.scene, args.design, args.seed, args.out or results_dir("demo"))


if __name__ == "__main__":
    main()
