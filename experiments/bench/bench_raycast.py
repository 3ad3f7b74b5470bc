"""Ray-casting benchmark: our RayScene (Embree) against pybullet.rayTestBatch, same rays, same run.

Run ``python -m experiments.bench.bench_raycast [--rays N] [--seed S]``. The scene is the shipped
robot standing on a ground plate between a wall and a staircase; half the rays come from outside and
aim at the robot, half leave points on and around the robot in random directions (as cameras on the
robot do). Also measured, for the back-end choice: trimesh's ``ray_pyembree`` intersector on the
combined mesh. Times are the best of a few repeats after a warm-up; the last line is
``raycast_speedup_vs_pybullet=X`` with PyBullet using all threads (``numThreads=0``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np
import pybullet
import trimesh
from trimesh.ray.ray_pyembree import RayMeshIntersector

from envs.raycast import RayScene
from envs.raycast_pybullet import PYBULLET_BATCH, PyBulletRayScene
from envs.robot import POSTURES, Robot
from experiments.bench.timing import call_times


def bench_scene() -> trimesh.Trimesh:
    """Ground plate, a wall in front of the robot and a five-step staircase behind it."""
    boxes = [
        trimesh.creation.box(
            (10, 10, 0.1), trimesh.transformations.translation_matrix((0, 0, -0.05))
        ),
        trimesh.creation.box((0.2, 4, 2), trimesh.transformations.translation_matrix((2.5, 0, 1))),
    ]
    for step in range(5):
        centre = (-2.0 - 0.3 * step, 0, 0.09 * (step + 1))
        boxes.append(
            trimesh.creation.box(
                (0.3, 2, 0.18 * (step + 1)), trimesh.transformations.translation_matrix(centre)
            )
        )
    return trimesh.util.concatenate(boxes)


def bench_rays(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Origins (n, 3) and unit directions (n, 3): half aimed at the robot, half leaving it."""
    half = n // 2
    outside = rng.normal(size=(half, 3))
    outside *= rng.uniform(1.5, 3.0, (half, 1)) / np.linalg.norm(outside, axis=1, keepdims=True)
    outside[:, 2] = np.abs(outside[:, 2]) + 0.05
    targets = rng.uniform([-1.1, -0.5, 0.0], [1.1, 0.5, 0.6], (half, 3))
    inside = rng.uniform([-1.2, -0.6, 0.05], [1.2, 0.6, 0.7], (n - half, 3))
    origins = np.concatenate([outside, inside])
    directions = np.concatenate([targets - outside, rng.normal(size=(n - half, 3))])
    return origins, directions / np.linalg.norm(directions, axis=1, keepdims=True)


def best_time(run: Callable[[], object], repeats: int) -> float:
    """Smallest wall time (s) of ``repeats`` calls."""
    return min(call_times(run, repeats))


def pybullet_raw(
    reference: PyBulletRayScene, starts: np.ndarray, ends: np.ndarray, threads: int
) -> int:
    """Plain rayTestBatch calls (no result conversion); returns the number of hits."""
    hits = 0
    for lo in range(0, len(starts), PYBULLET_BATCH):
        results = pybullet.rayTestBatch(
            starts[lo : lo + PYBULLET_BATCH],
            ends[lo : lo + PYBULLET_BATCH],
            numThreads=threads,
            physicsClientId=reference.physics_client,
        )
        if len(results) != len(starts[lo : lo + PYBULLET_BATCH]):
            raise RuntimeError("rayTestBatch returned a truncated result")
        hits += sum(r[0] >= 0 for r in results)
    return hits


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.rays < 100_000:
        parser.error("use at least 100,000 rays")

    with Robot() as robot:
        posture = POSTURES["stand"]
        robot.set_configuration((0, 0, posture.base_height), (0, 0, 0, 1), posture.joint_angles)
        static = bench_scene()
        origins, directions = bench_rays(args.rays, np.random.default_rng(args.seed))
        far = 20.0  # beyond every surface of the scene, so every back end sees the same hits
        ours = RayScene(static, robot)
        ours.first_hit(origins[:100], directions[:100])  # compile the numba kernels
        t_ours = best_time(lambda: ours.first_hit(origins, directions, far), 5)
        hits = ours.first_hit(origins, directions, far)

        robot_mesh, _ = robot.collision_mesh()
        combined = trimesh.util.concatenate([static, robot_mesh])
        intersector = RayMeshIntersector(combined)
        t_trimesh = best_time(
            lambda: intersector.intersects_id(
                origins, directions, multiple_hits=False, return_locations=True
            ),
            3,
        )
        uncached = RayScene(static, robot, robot_cache_size=0)
        t_update = best_time(uncached.update_robot, 20)
        single = RayScene(static, robot, threads=1)
        t_single = best_time(lambda: single.first_hit(origins, directions, far), 3)

        reference = PyBulletRayScene(static, robot, min_distance=0.0, far=far)
        try:
            ends = origins + far * directions
            t_pb = {
                t: best_time(lambda t=t: pybullet_raw(reference, origins, ends, t), 2)
                for t in (0, 1)
            }
            pb_hits = reference.first_hit(origins, directions, far)
        finally:
            reference.close()

    n = args.rays
    print(
        f"rays: {n}, robot triangles: {len(robot_mesh.faces)}, scene triangles: {len(static.faces)}"
    )
    agreement = np.mean(hits.hit == pb_hits.hit)
    print(f"hit fraction: {hits.hit.mean():.3f}; hit/miss agreement with pybullet: {agreement:.4f}")
    print(f"RayScene.first_hit (embreex, all cores):         {n / t_ours / 1e6:8.3f} M rays/s")
    print(f"RayScene.first_hit, one thread:                  {n / t_single / 1e6:8.3f} M rays/s")
    print(f"trimesh ray_pyembree intersects_id (locations):  {n / t_trimesh / 1e6:8.3f} M rays/s")
    print(f"pybullet.rayTestBatch numThreads=0 (all):        {n / t_pb[0] / 1e6:8.3f} M rays/s")
    print(f"pybullet.rayTestBatch numThreads=1:              {n / t_pb[1] / 1e6:8.3f} M rays/s")
    print(f"RayScene.update_robot (new pose, no cache): {t_update * 1e3:.2f} ms")
    print(f"raycast_speedup_vs_pybullet={t_pb[0] / t_ours:.1f}")


if __name__ == "__main__":
    main()
