"""PyBullet back end of the ray-casting interface, for cross-checks and benchmarks.

:class:`PyBulletRayScene` answers :class:`envs.raycast.RayScene`'s queries with
``pybullet.rayTestBatch`` on the same robot (its exact primitives) and static mesh.
"""

from __future__ import annotations

import numpy as np
import pybullet
import trimesh
from numpy.typing import ArrayLike, NDArray

from envs.raycast import RayHits, Target, check_target, prepare_rays, prepare_segments
from envs.robot import Robot

__all__ = ["PYBULLET_BATCH", "PyBulletRayScene"]

PYBULLET_BATCH = 16_383  # rayTestBatch returns nothing for exactly 16,384 rays
# Bodies accept every ray group: rays carry Bullet's default group 1 and select by their mask.
_ALL_GROUPS = 0xFFFF
_MASKS = {"all": 3, "robot": 1, "scene": 2}  # the robot's links are in group 1, the scene in 2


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
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        max_distance: float | ArrayLike = np.inf,
        target: Target = "all",
    ) -> RayHits:
        """As :meth:`RayScene.first_hit`."""
        check_target(target)
        o, d, _, _, _, limit = prepare_rays(origins, directions, max_distance, 0.0)
        # A limit inside min_distance leaves nothing to cast (not a ray cast backwards).
        length = np.maximum(np.minimum(limit, self.far) - self.min_distance, 0.0)
        starts = o + self.min_distance * d
        fraction, body, link = self._cast(starts, starts + length[:, None] * d, _MASKS[target])
        hit = np.isfinite(fraction) & (length > 0)
        distance = np.full(len(o), np.inf)
        distance[hit] = fraction[hit] * length[hit] + self.min_distance
        hit_robot = hit & (body == (self._twin.body_id if self._twin else -3))
        return RayHits(distance, hit_robot, np.where(hit_robot, link + 1, -1))

    def any_hit(
        self, starts: ArrayLike, ends: ArrayLike, target: Target = "all"
    ) -> NDArray[np.bool_]:
        """As :meth:`RayScene.any_hit`."""
        check_target(target)
        s, d, length = prepare_segments(starts, ends)
        inner = length - 2 * self.min_distance
        todo = np.flatnonzero(inner > 0)
        blocked = np.zeros(len(s), dtype=bool)
        if len(todo):
            a = s[todo] + self.min_distance * d[todo]
            fraction, _, _ = self._cast(a, a + inner[todo, None] * d[todo], _MASKS[target])
            blocked[todo] = np.isfinite(fraction)
        return blocked

    def close(self) -> None:
        """Release the PyBullet client."""
        if self._twin is not None:
            self._twin.close()
        elif self._client is not None:
            pybullet.disconnect(self._client)
        self._client = None
