"""Benchmark: one depth camera's cloud into a 0.05 m map, ours vs. OctoMap, same run.

The cloud is rendered by the pico flexx model (224 × 171 pixels, noise on) from a camera facing
a wall 3 m away with a box and a pillar in front of it, so every pixel returns a point at 2–4 m.
Each insertion starts from an empty map (ours: a 15 m cube; OctoMap: a new tree), with OctoMap's
fixed hit/miss model in both so the work is the same. Prints the cloud, both timings (median of
repeats) and, last, ``map_insert_speedup_vs_octomap=X``.

    python -m experiments.bench.bench_map [--repeats 15]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable, Sequence

import numba
import numpy as np
import octomap

from envs.camera import DepthCamera, look_at
from envs.occupancy import OccupancyMap
from envs.raycast import RayScene
from envs.scenes.geometry import Primitive, scene_mesh
from envs.sensor_model import SensorModel
from experiments.bench.timing import call_times

CAMERA_POSITION = np.array([0.0, 0.0, 1.5])
CAMERA_TARGET = np.array([3.0, 0.0, 1.5])
BENCH_SCENE = (
    Primitive("box", (0.2, 8.0, 4.0), (3.1, 0.0, 2.0), (0.0, 0.0, 0.0), "wall"),
    Primitive("box", (0.4, 0.5, 0.6), (2.2, -0.6, 1.2), (0.0, 0.0, 0.3), "box"),
    Primitive("cylinder", (0.2, 3.0), (2.5, 0.8, 1.5), (0.0, 0.0, 0.0), "pillar"),
)


def render_cloud(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Optical centre (3,) and world points (N, 3) of one noisy frame of the bench camera."""
    mesh, _ = scene_mesh(BENCH_SCENE)
    rotation = look_at(CAMERA_POSITION, CAMERA_TARGET)
    frame = DepthCamera().render(
        CAMERA_POSITION, rotation, RayScene(mesh), rng=np.random.default_rng(seed)
    )
    return frame.origin, frame.points_world


def median_time(fn: Callable[[], object], repeats: int) -> float:
    return statistics.median(call_times(fn, repeats))


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args(argv)

    origin, points = render_cloud()
    ranges = np.linalg.norm(points - origin, axis=1)
    print(f"cloud: {len(points)} points, range {ranges.min():.2f}–{ranges.max():.2f} m")
    print(f"cores: {os.cpu_count()}, numba threads: {numba.get_num_threads()}")

    grid = OccupancyMap(center=origin, size=15.0, sensor_model=SensorModel(endpoint_model="fixed"))
    result = grid.insert_point_cloud(origin, points)  # compiles (or loads) the kernels
    print(f"voxel updates per cloud: {result.n_free_updates} free, {result.n_hit_updates} hit")

    def ours() -> float:
        grid.reset()  # not part of the insertion: timed separately below
        start = time.perf_counter()
        grid.insert_point_cloud(origin, points)
        return time.perf_counter() - start

    def theirs() -> None:
        octomap.OcTree(0.05).insertPointCloud(points, origin, maxrange=-1.0)

    reset_time = median_time(grid.reset, args.repeats)
    ours_time = statistics.median(ours() for _ in range(args.repeats))
    octomap_time = median_time(theirs, max(3, args.repeats // 3))
    print(f"ours:    {1e3 * ours_time:8.2f} ms per cloud (map reset {1e3 * reset_time:.1f} ms)")
    print(f"octomap: {1e3 * octomap_time:8.2f} ms per cloud")
    print(f"map_insert_speedup_vs_octomap={octomap_time / ours_time:.1f}")


if __name__ == "__main__":
    main()
