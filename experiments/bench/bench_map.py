"""Benchmark: one depth camera's cloud into a 0.05 m map, ours vs. OctoMap, same run.

The cloud is rendered by the pico flexx model (224 × 171 pixels, noise on) from a camera facing
a wall 3 m away with a box and a pillar in front of it, so every pixel returns a point at 2–4 m.
Each insertion starts from an empty map (ours: a 15 m cube; OctoMap: a new tree), with OctoMap's
fixed hit/miss model in both so the work is the same. Ours is the depth-frame insertion the
environments use (:meth:`~envs.occupancy.OccupancyMap.insert_depth_frame`, voxel by voxel); the
ray walk of :meth:`~envs.occupancy.OccupancyMap.insert_point_cloud` (any cloud) is timed too,
and both must give the same map. Timings are medians of repeats taken in turn. Prints the
cloud, the timings and, last, ``map_insert_speedup_vs_octomap=X`` (OctoMap / depth frame).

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

from envs.camera import DepthCamera, DepthFrame, look_at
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


def render_frame(seed: int = 0) -> DepthFrame:
    """One noisy frame of the bench camera."""
    mesh, _ = scene_mesh(BENCH_SCENE)
    rotation = look_at(CAMERA_POSITION, CAMERA_TARGET)
    return DepthCamera().render(
        CAMERA_POSITION, rotation, RayScene(mesh), rng=np.random.default_rng(seed)
    )


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args(argv)

    frame = render_frame()
    origin, points = frame.origin, frame.points_world
    ranges = np.linalg.norm(points - origin, axis=1)
    print(f"cloud: {len(points)} points, range {ranges.min():.2f}–{ranges.max():.2f} m")
    print(f"cores: {os.cpu_count()}, numba threads: {numba.get_num_threads()}")

    model = SensorModel(endpoint_model="fixed")
    frame_map = OccupancyMap(center=origin, size=15.0, sensor_model=model)
    walk_map = OccupancyMap(center=origin, size=15.0, sensor_model=model)
    result = frame_map.insert_depth_frame(frame)  # compiles (or loads) the kernels
    walk_map.insert_point_cloud(origin, points)
    if not np.array_equal(frame_map.log_odds, walk_map.log_odds):
        raise RuntimeError("depth-frame and ray-walk insertion gave different maps")
    print(f"voxel updates per cloud: {result.n_free_updates} free, {result.n_hit_updates} hit")

    def timed(grid: OccupancyMap, insert: Callable[[], object]) -> Callable[[], float]:
        def run() -> float:
            grid.reset()  # not part of the insertion: timed separately below
            start = time.perf_counter()
            insert()
            return time.perf_counter() - start

        return run

    def octomap_insert() -> float:
        start = time.perf_counter()
        octomap.OcTree(0.05).insertPointCloud(points, origin, maxrange=-1.0)
        return time.perf_counter() - start

    runs: dict[str, Callable[[], float]] = {
        "frame": timed(frame_map, lambda: frame_map.insert_depth_frame(frame)),
        "walk": timed(walk_map, lambda: walk_map.insert_point_cloud(origin, points)),
        "octomap": octomap_insert,
    }
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(args.repeats):
        for name, run in runs.items():
            times[name].append(run())
    median = {name: statistics.median(values) for name, values in times.items()}
    reset_time = statistics.median(call_times(frame_map.reset, 5))
    print(
        f"ours, depth frame: {1e3 * median['frame']:8.2f} ms per cloud "
        f"(map reset {1e3 * reset_time:.1f} ms)"
    )
    print(f"ours, ray walk:    {1e3 * median['walk']:8.2f} ms per cloud")
    print(f"octomap:           {1e3 * median['octomap']:8.2f} ms per cloud")
    print(f"ray walk / depth frame: {median['walk'] / median['frame']:.1f}")
    print(f"map_insert_speedup_vs_octomap={median['octomap'] / median['frame']:.1f}")


if __name__ == "__main__":
    main()
