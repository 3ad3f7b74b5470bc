"""Ray casting against the robot and a static scene: one interface, two back ends.

:class:`RayScene` (Embree through ``embreex``) is the one to use; :class:`PyBulletRayScene` answers
the same queries with ``pybullet.rayTestBatch`` and exists for cross-checks and benchmarks.

Back-end choice, measured by ``python -m experiments.bench.bench_raycast`` (2 CPU cores): Embree
called directly (``embreex.rtcore_scene``) asking only for the hit triangle, with the distance
recomputed in float64 from that triangle's plane, is faster than trimesh's ``ray_pyembree``
intersector, which returns more per ray and needs the robot and scene in one mesh (so the whole
scene would be rebuilt whenever the robot moves). Here the static scene and the robot are two Embree
scenes; :meth:`RayScene.update_robot` rebuilds only the robot's.

Conventions: world frame, metres. Ray directions need not be unit length; they are normalised, and
distances are Euclidean distances from the ray origin. Embree works in float32, so every query skips
the first ``min_distance`` metres of a ray (default 0.1 mm): a ray leaving a surface does not hit
that surface again, and a segment ending on a surface is not blocked by it. Reported distances are
float64-accurate for the triangle that Embree found.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import pybullet
import trimesh
from embreex import mesh_construction, rtcore_scene
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from envs.geometry import as_finite_array
from envs.robot import Robot

__all__ = ["PyBulletRayScene", "RayHits", "RayScene"]

Target = Literal["all", "robot", "scene"]
_TARGETS = ("all", "robot", "scene")
_FLOAT32_FAR = 1e30  # Embree's "no limit" in float32
_PRUNE_MARGIN = 1e-3  # m; float32 rounding of Embree distances is far below this
PYBULLET_BATCH = 16_383  # rayTestBatch returns nothing for exactly 16,384 rays
# Bodies accept every ray group: rays carry Bullet's default group 1 and select by their mask.
_ALL_GROUPS = 0xFFFF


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


@njit(parallel=True, cache=True)
def _prepare_rays(
    origins: NDArray[np.float64], directions: NDArray[np.float64], eps: float
) -> tuple[NDArray[np.float64], NDArray[np.float32], NDArray[np.float32], float]:
    """Unit directions (N, 3), float32 origins moved ``eps`` along them and float32 directions.

    Also returns the smallest input direction norm, so the caller can reject zero vectors.
    """
    n = len(origins)
    unit = np.empty((n, 3))
    start32 = np.empty((n, 3), dtype=np.float32)
    dir32 = np.empty((n, 3), dtype=np.float32)
    norms = np.empty(n)
    for i in prange(n):
        norm = np.sqrt(directions[i, 0] ** 2 + directions[i, 1] ** 2 + directions[i, 2] ** 2)
        norms[i] = norm
        inv = 1.0 / norm if norm > 0 else 0.0
        for k in range(3):
            u = directions[i, k] * inv
            unit[i, k] = u
            dir32[i, k] = u
            start32[i, k] = origins[i, k] + eps * u
    return unit, start32, dir32, norms.min() if n else 1.0


@njit(parallel=True, cache=True)
def _keep_closer(
    primitive: NDArray[np.int32],
    origins: NDArray[np.float64],
    unit: NDArray[np.float64],
    v0: NDArray[np.float64],
    normal: NDArray[np.float64],
    centroid: NDArray[np.float64],
    limit: NDArray[np.float64],
    distance: NDArray[np.float64],
    triangle: NDArray[np.int64],
) -> None:
    """Recompute Embree's hits in float64 and keep those closer than ``distance``.

    Where ray i hit triangle ``primitive[i]``, its distance comes from that triangle's plane; if
    within ``limit[i]`` and below ``distance[i]``, it is stored there and in ``triangle[i]``.
    """
    for i in prange(len(primitive)):
        p = primitive[i]
        if p < 0:
            continue
        denom = 0.0
        along = 0.0
        nn = 0.0
        for k in range(3):
            denom += normal[p, k] * unit[i, k]
            along += normal[p, k] * (v0[p, k] - origins[i, k])
            nn += normal[p, k] ** 2
        if abs(denom) > 1e-9 * np.sqrt(nn):
            t = along / denom
        else:
            # A grazing ray has no stable plane intersection; the centroid's depth is within a
            # triangle size of the truth.
            t = 0.0
            for k in range(3):
                t += (centroid[p, k] - origins[i, k]) * unit[i, k]
        t = max(t, 0.0)
        if t <= limit[i] and t < distance[i]:
            distance[i] = t
            triangle[i] = p


def _rays(
    origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike, eps: float
) -> tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.float32], NDArray[np.float32], NDArray
]:
    """Validated origins, unit directions, float32 shifted origins and directions, limits (N,)."""
    o = np.ascontiguousarray(as_finite_array(origins, (None, 3), "origins"))
    d = np.ascontiguousarray(as_finite_array(directions, (len(o), 3), "directions"))
    unit, start32, dir32, smallest = _prepare_rays(o, d, eps)
    if smallest < 1e-12:
        raise ValueError("directions contain zero-length vectors")
    limit = np.broadcast_to(np.asarray(max_distance, dtype=np.float64), (len(o),))
    if np.any(np.isnan(limit)) or np.any(limit <= 0):
        raise ValueError("max_distance must be positive (inf allowed), scalar or shape (N,)")
    return o, unit, start32, dir32, np.ascontiguousarray(limit)


def _segments(
    starts: ArrayLike, ends: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Validated starts (N, 3), unit directions (N, 3) (zero where degenerate) and lengths (N,)."""
    s = as_finite_array(starts, (None, 3), "starts")
    e = as_finite_array(ends, (len(s), 3), "ends")
    delta = e - s
    length = np.linalg.norm(delta, axis=1)
    safe = np.where(length > 0, length, 1.0)
    return s, delta / safe[:, None], length


def _check_target(target: str) -> None:
    if target not in _TARGETS:
        raise ValueError(f"target must be one of {_TARGETS}, got {target!r}")


class _EmbreeMesh:
    """One Embree scene over a triangle mesh plus float64 triangle planes for exact distances."""

    def __init__(self, vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> None:
        self.scene = rtcore_scene.EmbreeScene()
        # Keep the float32 buffers alive for as long as the scene exists.
        self._vertices32 = np.ascontiguousarray(vertices, dtype=np.float32)
        self._faces32 = np.ascontiguousarray(faces, dtype=np.int32)
        mesh_construction.TriangleMesh(self.scene, self._vertices32, self._faces32)
        triangles = vertices[faces]
        self.v0 = np.ascontiguousarray(triangles[:, 0])
        self.normal = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        self.centroid = triangles.mean(axis=1)

    def keep_closer(
        self,
        origins: NDArray[np.float64],
        unit: NDArray[np.float64],
        start32: NDArray[np.float32],
        dir32: NDArray[np.float32],
        tfar: NDArray[np.float32],
        limit: NDArray[np.float64],
        distance: NDArray[np.float64],
        triangle: NDArray[np.int64],
    ) -> None:
        """Cast the rays; update ``distance`` and ``triangle`` (N,) where this mesh is closer."""
        primitive = self.scene.run(start32, dir32, dists=tfar)
        _keep_closer(
            primitive, origins, unit, self.v0, self.normal, self.centroid, limit, distance, triangle
        )

    def occluded(
        self, start32: NDArray[np.float32], dir32: NDArray[np.float32], tfar: NDArray[np.float32]
    ) -> NDArray[np.bool_]:
        """(N,) bool: does the mesh intersect each ray before ``tfar``?"""
        return self.scene.run(start32, dir32, dists=tfar, query="OCCLUDED") != -1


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
    """

    def __init__(
        self,
        static_mesh: trimesh.Trimesh | None = None,
        robot: Robot | None = None,
        min_distance: float = 1e-4,
    ) -> None:
        if not np.isfinite(min_distance) or min_distance < 0:
            raise ValueError(f"min_distance must be finite and >= 0, got {min_distance}")
        self.min_distance = float(min_distance)
        self.robot = robot
        self._static = None
        if static_mesh is not None and len(static_mesh.faces):
            vertices = as_finite_array(static_mesh.vertices, (None, 3), "static_mesh.vertices")
            self._static = _EmbreeMesh(vertices, np.asarray(static_mesh.faces, dtype=np.int64))
        self._robot_mesh: _EmbreeMesh | None = None
        self._face_link = np.zeros(0, dtype=np.int64)
        self.update_robot()

    def update_robot(self) -> None:
        """Re-pose the robot geometry at the robot's current configuration (static part kept)."""
        if self.robot is None or len(self.robot.collision_faces) == 0:
            return
        self._robot_mesh = _EmbreeMesh(self.robot.collision_vertices(), self.robot.collision_faces)
        self._face_link = np.asarray(self.robot.face_link)

    def first_hit(
        self, origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike = np.inf
    ) -> RayHits:
        """First hit along each ray within ``max_distance`` (m, scalar or (N,)).

        ``origins`` and ``directions`` are (N, 3) in the world frame; directions are normalised.
        """
        eps = self.min_distance
        o, unit, start32, dir32, limit = _rays(origins, directions, max_distance, eps)
        tfar = np.minimum(limit - eps, _FLOAT32_FAR).astype(np.float32)
        distance = np.full(len(o), np.inf)
        static_triangle = np.full(len(o), -1, dtype=np.int64)
        robot_triangle = np.full(len(o), -1, dtype=np.int64)
        if self._static is not None:
            self._static.keep_closer(
                o, unit, start32, dir32, tfar, limit, distance, static_triangle
            )
            # Nothing behind the static hit can be first; the margin covers float32 rounding.
            np.minimum(tfar, (distance - eps + _PRUNE_MARGIN).astype(np.float32), out=tfar)
        if self._robot_mesh is not None:
            self._robot_mesh.keep_closer(
                o, unit, start32, dir32, tfar, limit, distance, robot_triangle
            )
        hit_robot = robot_triangle >= 0
        link_index = np.full(len(o), -1, dtype=np.int64)
        link_index[hit_robot] = self._face_link[robot_triangle[hit_robot]]
        return RayHits(distance, hit_robot, link_index)

    def any_hit(
        self, starts: ArrayLike, ends: ArrayLike, target: Target = "all"
    ) -> NDArray[np.bool_]:
        """(N,) bool: does anything block the open segment from ``starts`` to ``ends`` (N, 3)?

        ``target`` restricts the test to ``"robot"`` or ``"scene"`` geometry. Segments shorter
        than ``2 * min_distance`` are never blocked.
        """
        _check_target(target)
        s, d, length = _segments(starts, ends)
        eps = self.min_distance
        start32 = (s + eps * d).astype(np.float32)
        dir32 = d.astype(np.float32)
        tfar = (length - 2 * eps).astype(np.float32)
        blocked = np.zeros(len(s), dtype=bool)
        todo = np.flatnonzero(tfar > 0)
        meshes = []
        if target in ("all", "scene") and self._static is not None:
            meshes.append(self._static)
        if target in ("all", "robot") and self._robot_mesh is not None:
            meshes.append(self._robot_mesh)
        for mesh in meshes:
            if len(todo) == 0:
                break
            hit = mesh.occluded(start32[todo], dir32[todo], tfar[todo])
            blocked[todo[hit]] = True
            todo = todo[~hit]
        return blocked


class PyBulletRayScene:
    """The same queries as :class:`RayScene`, answered by ``pybullet.rayTestBatch``.

    It loads a twin of ``robot`` (same URDF, exact primitives) and the static mesh as a concave
    triangle mesh into the twin's PyBullet client. Differences from :class:`RayScene`: infinite
    rays are cut at ``far`` metres, hit fractions are float32, and a ray that starts inside a
    robot shape does not see that shape (PyBullet's behaviour). Close with :meth:`close`.
    """

    def __init__(
        self,
        static_mesh: trimesh.Trimesh | None = None,
        robot: Robot | None = None,
        min_distance: float = 1e-4,
        far: float = 100.0,
        num_threads: int = 0,
    ) -> None:
        self.min_distance = float(min_distance)
        self.far = float(far)
        self.num_threads = int(num_threads)
        self.robot = robot
        # The twin owns the client; without a robot an empty URDF-less client is used.
        self._twin = Robot(robot.urdf_path) if robot is not None else None
        self._client = (
            self._twin.physics_client if self._twin else pybullet.connect(pybullet.DIRECT)
        )
        if self._twin is not None:
            for link in range(-1, len(self._twin.link_names) - 1):
                pybullet.setCollisionFilterGroupMask(
                    self._twin.body_id, link, 1, _ALL_GROUPS, physicsClientId=self._client
                )
        self._static_body = -2
        if static_mesh is not None and len(static_mesh.faces):
            shape = pybullet.createCollisionShape(
                pybullet.GEOM_MESH,
                vertices=np.asarray(static_mesh.vertices, dtype=np.float64).tolist(),
                indices=np.asarray(static_mesh.faces, dtype=np.int64).ravel().tolist(),
                flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH,
                physicsClientId=self._client,
            )
            self._static_body = pybullet.createMultiBody(0.0, shape, physicsClientId=self._client)
            pybullet.setCollisionFilterGroupMask(
                self._static_body, -1, 2, _ALL_GROUPS, physicsClientId=self._client
            )
        self.update_robot()

    @property
    def physics_client(self) -> int:
        """Id of the PyBullet client holding the twin robot and the static mesh."""
        if self._client is None:
            raise RuntimeError("PyBulletRayScene is closed")
        return self._client

    def update_robot(self) -> None:
        """Copy the robot's current configuration into the twin."""
        if self._twin is not None and self.robot is not None:
            self._twin.set_configuration(
                self.robot.base_position, self.robot.base_orientation, self.robot.joint_angles
            )

    def _cast(
        self, starts: NDArray[np.float64], ends: NDArray[np.float64], mask: int
    ) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
        """Hit fraction (N,) (inf if none), body id (N,) and PyBullet link index (N,)."""
        fraction = np.full(len(starts), np.inf)
        body = np.full(len(starts), -1, dtype=np.int64)
        link = np.full(len(starts), -1, dtype=np.int64)
        for lo in range(0, len(starts), PYBULLET_BATCH):
            hi = min(lo + PYBULLET_BATCH, len(starts))
            results = pybullet.rayTestBatch(
                starts[lo:hi],
                ends[lo:hi],
                numThreads=self.num_threads,
                collisionFilterMask=mask,
                physicsClientId=self._client,
            )
            if len(results) != hi - lo:
                raise RuntimeError(
                    f"rayTestBatch returned {len(results)} results for {hi - lo} rays"
                )
            for k, (uid, index, frac, _, _) in enumerate(results, start=lo):
                if uid >= 0:
                    fraction[k], body[k], link[k] = frac, uid, index
        return fraction, body, link

    def first_hit(
        self, origins: ArrayLike, directions: ArrayLike, max_distance: float | ArrayLike = np.inf
    ) -> RayHits:
        """As :meth:`RayScene.first_hit`."""
        o, d, _, _, limit = _rays(origins, directions, max_distance, 0.0)
        length = np.minimum(limit, self.far) - self.min_distance
        starts = o + self.min_distance * d
        fraction, body, link = self._cast(starts, starts + length[:, None] * d, 3)
        distance = fraction * length + self.min_distance
        hit_robot = (body >= 0) & (body == (self._twin.body_id if self._twin else -3))
        return RayHits(distance, hit_robot, np.where(hit_robot, link + 1, -1))

    def any_hit(
        self, starts: ArrayLike, ends: ArrayLike, target: Target = "all"
    ) -> NDArray[np.bool_]:
        """As :meth:`RayScene.any_hit`."""
        _check_target(target)
        s, d, length = _segments(starts, ends)
        inner = length - 2 * self.min_distance
        todo = np.flatnonzero(inner > 0)
        blocked = np.zeros(len(s), dtype=bool)
        if len(todo):
            a = s[todo] + self.min_distance * d[todo]
            mask = {"all": 3, "robot": 1, "scene": 2}[target]
            fraction, _, _ = self._cast(a, a + inner[todo, None] * d[todo], mask)
            blocked[todo] = np.isfinite(fraction)
        return blocked

    def close(self) -> None:
        """Release the PyBullet client."""
        if self._twin is not None:
            self._twin.close()
        elif self._client is not None:
            pybullet.disconnect(self._client)
        self._client = None
