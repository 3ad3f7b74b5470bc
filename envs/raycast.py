"""Ray casting against the robot and a static scene: one interface, two back ends.

:class:`RayScene` (Embree through ``embreex``) is the one to use;
:class:`envs.raycast_pybullet.PyBulletRayScene` answers the same queries with
``pybullet.rayTestBatch`` and exists for cross-checks and benchmarks.

Back-end choice, measured by ``python -m experiments.bench.bench_raycast`` (200k rays, robot
standing in a small scene, 2 CPU cores): this class reaches 7-8.5 M rays/s on both cores,
trimesh's ``ray_pyembree`` ``intersects_id`` with hit locations 2.2 M rays/s,
``pybullet.rayTestBatch`` 0.3-0.4 M rays/s with all threads. Embree is called directly
(``embreex.rtcore_scene``) asking only for the hit triangle, and the distance is recomputed in
float64 from that triangle's plane. ``embreex`` releases the GIL while Embree traces, so a large
batch is split into contiguous chunks traced in parallel threads (:mod:`envs.threads`). The
static scene and the robot are separate Embree scenes for queries against one of them, and one
joint scene per robot pose answers queries against both in one pass;
:meth:`RayScene.update_robot` rebuilds the robot's and the joint one (~1.4 ms each), and
poses seen before come from a cache.

Conventions: world frame, metres. Ray directions need not be unit length; they are normalised, and
distances are Euclidean distances from the ray origin. Embree works in float32, so every query skips
the first ``min_distance`` metres of a ray (default 0.1 mm): a ray leaving a surface does not hit
that surface again, and a segment ending on a surface is not blocked by it. Reported distances are
float64-accurate for the triangle that Embree found.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Literal

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from envs.embree_mesh import EmbreeMesh, face_rows, prepare_rays_into, ray_buffers
from envs.geometry import as_finite_array
from envs.robot import Robot
from envs.threads import available_cores, chunk_bounds, run_chunks

__all__ = ["RayHits", "RayScene", "Target", "check_target", "prepare_rays", "prepare_segments"]

Target = Literal["all", "robot", "scene"]
_TARGETS = ("all", "robot", "scene")


@dataclass(frozen=True)
class RayHits:
    """First hits of N rays.

    Attributes
    ----------
    distance:
        (N,) float64 distance from the origin to the hit (m); ``np.inf`` where nothing was hit.
    hit_robot:
        (N,) bool, True where the first hit is on the robot.
    link_index:
        (N,) int64 index into ``Robot.link_names`` of the robot link hit; -1 elsewhere.
    """

    distance: NDArray[np.float64]
    hit_robot: NDArray[np.bool_]
    link_index: NDArray[np.int64]

    @property
    def hit(self) -> NDArray[np.bool_]:
        """(N,) bool, True where the ray hit anything."""
        return np.isfinite(self.distance)


_RAY_ERRORS = {
    1: "origins or directions contain NaN or infinite values",
    2: "directions contain zero-length vectors",
    3: "max_distance must be positive (inf allowed), scalar or shape (N,)",
}


def _ray_arrays(
    origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Origins (N, 3), directions (N, 3) and max distances (N,) as float64; checks shapes only."""
    o = np.ascontiguousarray(origins, dtype=np.float64)
    d = np.ascontiguousarray(directions, dtype=np.float64)
    if o.ndim != 2 or o.shape[1] != 3:
        raise ValueError(f"origins must have shape (N, 3), got {o.shape}")
    if d.shape != o.shape:
        raise ValueError(f"directions must have shape {o.shape}, got {d.shape}")
    limit = np.asarray(max_distance, dtype=np.float64)
    if limit.shape not in ((), (len(o),)):
        raise ValueError(_RAY_ERRORS[3])
    return o, d, np.ascontiguousarray(np.broadcast_to(limit, (len(o),)))


def prepare_rays(
    origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike, eps: float
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray, NDArray]:
    """Validate a ray batch for the back ends; ``ValueError`` on bad shapes or values.

    Returns origins (N, 3), unit directions (N, 3), float32 origins moved ``eps`` along the rays
    (N, 3), float32 directions (N, 3), float32 Embree far limits (N,) and max distances (N,).
    """
    o, d, limit = _ray_arrays(origins, directions, max_distance)
    unit, start32, dir32, tfar = ray_buffers(len(o))
    status = prepare_rays_into(o, d, limit, eps, unit, start32, dir32, tfar)
    if status:
        raise ValueError(_RAY_ERRORS[status])
    return o, unit, start32, dir32, tfar, limit


def prepare_segments(
    starts: ArrayLike, ends: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Validated starts (N, 3), unit directions (N, 3) (zero where degenerate) and lengths (N,)."""
    s = as_finite_array(starts, (None, 3), "starts")
    e = as_finite_array(ends, (len(s), 3), "ends")
    delta = e - s
    length = np.linalg.norm(delta, axis=1)
    safe = np.where(length > 0, length, 1.0)
    return s, delta / safe[:, None], length


def check_target(target: str) -> None:
    """Raise ``ValueError`` unless ``target`` is one of ``"all"``, ``"robot"``, ``"scene"``."""
    if target not in _TARGETS:
        raise ValueError(f"target must be one of {_TARGETS}, got {target!r}")


class _PosedRobot:
    """The robot's Embree mesh at one pose and, when there is a static scene, one Embree mesh of
    the robot and the static scene together (a query against both then traces once)."""

    def __init__(self, robot: EmbreeMesh, combined: EmbreeMesh | None) -> None:
        self.robot = robot
        self.combined = combined


class RayScene:
    """Embree ray caster over a static triangle mesh and the current pose of a robot.

    Parameters
    ----------
    static_mesh:
        World-frame scene geometry, built into its own Embree scene once; ``None`` for none.
    robot:
        Robot whose collision mesh is included; call :meth:`update_robot` after each
        ``robot.set_configuration``. ``None`` for none.
    min_distance:
        Length (m) skipped at the start of every ray and at both ends of every segment.
    threads:
        Threads a large batch is split over (``None``: the cores this process may use); batches
        of under ``2 * MIN_RAYS_PER_THREAD`` rays run in the calling thread.
    robot_cache_size:
        Robot poses whose Embree scenes are kept, least recently used dropped first. A scripted
        motion revisits the same configurations every episode, and a cached pose costs no
        rebuild. Each entry holds about 0.3 MB for the shipped robot alone, 0.6 MB with a static
        scene (robot and joint meshes); 0 disables the cache.
    """

    MIN_RAYS_PER_THREAD = 2048

    def __init__(
        self,
        static_mesh: trimesh.Trimesh | None = None,
        robot: Robot | None = None,
        min_distance: float = 1e-4,
        threads: int | None = None,
        robot_cache_size: int = 128,
    ) -> None:
        if not np.isfinite(min_distance) or min_distance < 0:
            raise ValueError(f"min_distance must be finite and >= 0, got {min_distance}")
        if threads is not None and threads < 1:
            raise ValueError(f"threads must be None or >= 1, got {threads}")
        if robot_cache_size < 0:
            raise ValueError(f"robot_cache_size must be >= 0, got {robot_cache_size}")
        self.min_distance = float(min_distance)
        self.threads = available_cores() if threads is None else int(threads)
        self.robot = robot
        self._static = None
        if static_mesh is not None and len(static_mesh.faces):
            vertices = as_finite_array(static_mesh.vertices, (None, 3), "static_mesh.vertices")
            self._static = EmbreeMesh(vertices, np.asarray(static_mesh.faces, dtype=np.int64))
            self._static_label = np.full(len(static_mesh.faces), -1, dtype=np.int64)
        self._buffers: list[tuple[NDArray, ...]] = []
        self._buffers_lock = threading.Lock()
        self._posed: _PosedRobot | None = None
        self._robot_cache: OrderedDict[bytes, _PosedRobot] = OrderedDict()
        self._robot_cache_size = int(robot_cache_size)
        self._face_link = np.zeros(0, dtype=np.int64)
        if robot is not None:
            self._face_link = np.ascontiguousarray(robot.face_link)
            self._robot_faces = np.ascontiguousarray(robot.collision_faces, dtype=np.int64)
            self._robot_rows = face_rows(self._robot_faces)
            if self._static is not None:
                offset = len(self._static.vertices)
                self._combined_faces = np.concatenate(
                    [self._static.faces, self._robot_faces + offset]
                )
                self._combined_rows = face_rows(self._combined_faces)
                self._combined_label = np.concatenate([self._static_label, self._face_link])
        self.update_robot()

    def update_robot(self) -> None:
        """Re-pose the robot geometry at the robot's current configuration (static part kept)."""
        robot = self.robot
        if robot is None or len(robot.collision_faces) == 0:
            return
        key = b"".join(
            a.tobytes() for a in (robot.base_position, robot.base_orientation, robot.joint_angles)
        )
        posed = self._robot_cache.pop(key, None)
        if posed is None:
            mesh = EmbreeMesh(robot.collision_vertices(), self._robot_faces, self._robot_rows)
            combined = None
            if self._static is not None:
                vertices = np.concatenate([self._static.vertices, mesh.vertices])
                combined = EmbreeMesh(vertices, self._combined_faces, self._combined_rows)
            posed = _PosedRobot(mesh, combined)
        if self._robot_cache_size:
            self._robot_cache[key] = posed
            while len(self._robot_cache) > self._robot_cache_size:
                self._robot_cache.popitem(last=False)
        self._posed = posed

    def _meshes(self, target: Target) -> list[tuple[EmbreeMesh, NDArray[np.int64]]]:
        """The Embree meshes ``target`` selects, each with its per-triangle label."""
        check_target(target)
        static, posed = self._static, self._posed
        if target == "all" and posed is not None and posed.combined is not None:
            return [(posed.combined, self._combined_label)]
        meshes = []
        if static is not None and target != "robot":
            meshes.append((static, self._static_label))
        if posed is not None and target != "scene":
            meshes.append((posed.robot, self._face_link))
        return meshes

    def _chunks(self, n: int) -> list[tuple[int, int]]:
        return chunk_bounds(n, self.threads, self.MIN_RAYS_PER_THREAD)

    def _scratch(self, bounds: list[tuple[int, int]]) -> dict[int, tuple[NDArray, ...]]:
        """Per-chunk ray buffers (:func:`envs.embree_mesh.ray_buffers`), kept between queries:
        fresh arrays of this size would cost page faults comparable to preparing the rays."""
        buffers = {}
        for index, (lo, hi) in enumerate(bounds):
            kept = self._buffers[index] if index < len(self._buffers) else None
            if kept is None or len(kept[3]) < hi - lo:
                kept = ray_buffers(hi - lo)
                if index < len(self._buffers):
                    self._buffers[index] = kept
                else:
                    self._buffers.append(kept)
            buffers[lo] = kept
        return buffers

    def first_hit(
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        max_distance: float | ArrayLike = np.inf,
        target: Target = "all",
    ) -> RayHits:
        """First hit along each ray within ``max_distance`` (m, scalar or (N,)).

        ``origins`` and ``directions`` are (N, 3) in the world frame; directions are normalised.
        ``target`` restricts the query to ``"robot"`` or ``"scene"`` geometry.
        """
        meshes = self._meshes(target)
        eps = self.min_distance
        o, d, limit = _ray_arrays(origins, directions, max_distance)
        distance = np.full(len(o), np.inf)
        # -1 marks the static scene (and misses), robot triangles carry their link index.
        label = np.full(len(o), -1, dtype=np.int64)

        bounds = self._chunks(len(o))
        buffers: dict[int, tuple[NDArray, ...]] = {}

        def trace(lo: int, hi: int) -> int:
            unit, start32, dir32, tfar = (b[: hi - lo] for b in buffers[lo])
            status = prepare_rays_into(
                o[lo:hi], d[lo:hi], limit[lo:hi], eps, unit, start32, dir32, tfar
            )
            if status:
                return status
            rays = (o[lo:hi], unit, start32, dir32, tfar, limit[lo:hi])
            for mesh, triangle_label in meshes:
                mesh.keep_closer(rays, triangle_label, distance[lo:hi], label[lo:hi], eps)
            return 0

        with self._buffers_lock:  # the buffers are shared by all callers of this scene
            buffers.update(self._scratch(bounds))
            status = max(run_chunks(trace, bounds))
        if status:
            raise ValueError(_RAY_ERRORS[status])
        return RayHits(distance, label >= 0, label)

    def any_hit(
        self, starts: ArrayLike, ends: ArrayLike, target: Target = "all"
    ) -> NDArray[np.bool_]:
        """(N,) bool: does anything block the open segment from ``starts`` to ``ends`` (N, 3)?

        ``target`` restricts the test to ``"robot"`` or ``"scene"`` geometry. Segments shorter
        than ``2 * min_distance`` are never blocked.
        """
        meshes = [mesh for mesh, _ in self._meshes(target)]
        s, d, length = prepare_segments(starts, ends)
        eps = self.min_distance
        start32 = (s + eps * d).astype(np.float32)
        dir32 = d.astype(np.float32)
        tfar = (length - 2 * eps).astype(np.float32)
        blocked = np.zeros(len(s), dtype=bool)

        def trace(lo: int, hi: int) -> None:
            todo = lo + np.flatnonzero(tfar[lo:hi] > 0)
            for mesh in meshes:
                if len(todo) == 0:
                    break
                hit = mesh.occluded(start32[todo], dir32[todo], tfar[todo])
                blocked[todo[hit]] = True
                todo = todo[~hit]

        run_chunks(trace, self._chunks(len(s)))
        return blocked
