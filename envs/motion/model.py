"""A described legged robot ready for motion: IK, base frame, nominal stance.

:class:`MotionModel` takes a robot description (:class:`envs.robots.RobotDescription`: URDF,
limbs, postures, base frame) and derives what the gait generator needs:

- the canonical body frame (x forward, y left, z up) from the URDF base frame, so a y-up robot
  (laikago) is handled like a z-up one: world-from-base = world-from-canonical @ C, with C =
  ``base_to_canonical()``;
- per limb, its nominal foothold (x, y) in the canonical frame: the contact points at the
  posture, re-centred so their mean lies under the base origin;
- per limb, ``ground_offset``: height (m) of the contact point above the lowest point of its
  end-effector's collision mesh at the posture (a sphere foot with its centre as contact point
  stands ``radius`` above the ground);
- ``posture_height``: base height above the lowest foot at the posture, and the default stance
  height, a fraction of it (bent legs keep reach for steps and terrain);
- ``stance_seed`` (J,): joint angles of the nominal stance at the default height, solved by IK
  with the knee bent backwards (seeds with the middle joint bent either way are tried where
  the posture's legs are straight and the solver would stall at the singularity).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from envs.motion.ik import IKError, IKResult, IKSettings, LimbIK
from envs.robot import Robot
from envs.robots.description import RobotDescription

STANCE_FRACTION = 0.85  # default stance height / posture height
KNEE_SEED = 0.6  # rad, bend tried on a straight leg's middle joint
FOOT_ITERATIONS = 6  # IK solves per pose correcting for the foot mesh's lowest point
FOOT_GAP = 5e-4  # m, accepted gap between a foot's lowest point and its surface


def posture_vector(robot: Robot, posture: Mapping[str, float], where: str) -> NDArray[np.float64]:
    """(J,) angles of a posture naming every movable joint; ``ValueError`` naming the gaps."""
    missing = [j for j in robot.joint_names if j not in posture]
    unknown = sorted(set(posture) - set(robot.joint_names))
    if missing or unknown:
        raise ValueError(
            f"{where}: a posture must name every joint of {robot.name}"
            + (f"; missing {missing}" if missing else "")
            + (f"; unknown {unknown}" if unknown else "")
        )
    return np.array([float(posture[j]) for j in robot.joint_names])


class MotionModel:
    """Robot, IK and nominal stance of a description (see the module docstring).

    Parameters
    ----------
    description:
        Robot description (URDF, limbs, postures, base frame).
    robot:
        An already loaded :class:`Robot` of ``description.urdf``; loaded here if ``None``
        (then :meth:`close` releases it).
    posture:
        Name of the posture the stance derives from; if ``None``, ``stand`` where the
        description has one, else its reference posture.
    ik:
        Solver settings.
    """

    def __init__(
        self,
        description: RobotDescription,
        robot: Robot | None = None,
        posture: str | None = None,
        ik: IKSettings | None = None,
    ) -> None:
        self.description = description
        self._owns_robot = robot is None
        self.robot = Robot(description) if robot is None else robot
        if posture is None:
            posture = "stand" if "stand" in description.postures else description.reference_posture
        name = posture
        if name not in description.postures:
            raise ValueError(
                f"posture {name!r} is not in the description; postures: "
                f"{sorted(description.postures)}"
            )
        self.posture = posture_vector(self.robot, description.postures[name], f"postures.{name}")
        self.canonical = np.asarray(description.base_to_canonical(), dtype=np.float64)
        self.ik = LimbIK(self.robot, description.limbs, ik)
        self.limbs = tuple(self.ik.chains)
        self._measure_posture()
        self.stance_height = STANCE_FRACTION * self.posture_height
        self.stance_seed = self._solve_stance()
        self.ik.rest = self.stance_seed  # redundant limbs stay near the stance

    def base_rotation(self, world_from_canonical: NDArray[np.float64]) -> NDArray[np.float64]:
        """World-from-base rotation (3, 3) for a canonical body orientation."""
        return world_from_canonical @ self.canonical

    def base_quaternion(self, world_from_canonical: NDArray[np.float64]) -> NDArray[np.float64]:
        """(4,) (x, y, z, w) of the URDF base for a canonical body orientation."""
        return Rotation.from_matrix(self.base_rotation(world_from_canonical)).as_quat()

    def pose(
        self,
        base_position: ArrayLike,
        world_from_canonical: NDArray[np.float64],
        feet: Mapping[str, ArrayLike],
        seed: ArrayLike | None = None,
        normals: Mapping[str, ArrayLike] | None = None,
    ) -> IKResult:
        """Joint angles touching each named limb's foot to its surface point (3,), world.

        The foot's lowest point along the surface normal (world up, or ``normals[limb]``) ends
        on the point: the contact point is aimed ``ground_offset`` off the surface, then the
        aim is corrected by the measured gap of the foot's collision mesh (a turned foot's
        lowest point is not the posture's) until it is under ``FOOT_GAP``. Limbs not named
        keep their ``seed`` angles (the stance seed if ``None``). Raises :class:`IKError` when
        a point is out of reach.
        """
        up = np.array([0.0, 0.0, 1.0])
        surface = {}
        for limb, point in feet.items():
            normal = up if normals is None else np.asarray(normals.get(limb, up), dtype=float)
            surface[limb] = (np.asarray(point, dtype=np.float64), normal / np.linalg.norm(normal))
        targets = {k: p + self.ground_offset[k] * n for k, (p, n) in surface.items()}
        quaternion = self.base_quaternion(world_from_canonical)
        q = self.stance_seed if seed is None else seed
        for _ in range(FOOT_ITERATIONS):
            result = self.ik.solve(base_position, quaternion, targets, q)
            q = result.joint_angles
            gaps = {k: self.foot_gap(k, p, n) for k, (p, n) in surface.items()}
            if all(abs(g) <= FOOT_GAP for g in gaps.values()):
                return result
            targets = {k: targets[k] - gaps[k] * surface[k][1] for k in targets}
        worst = max(gaps, key=lambda k: abs(gaps[k]))
        raise IKError(
            f"{worst}: its foot stays {gaps[worst] * 1000:.1f} mm off its surface point "
            f"{np.round(surface[worst][0], 4).tolist()} after {FOOT_ITERATIONS} corrections"
        )

    def foot_gap(self, limb: str, point: NDArray[np.float64], normal: NDArray[np.float64]) -> float:
        """Signed distance (m) of ``limb``'s foot mesh from the plane through ``point`` with
        unit ``normal``, at the current pose: > 0 above it, < 0 into it."""
        origin, rotation = self.robot.link_pose(self.ik.chains[limb].end_effector)
        return float(
            np.min(self._foot_meshes[limb] @ (rotation.T @ normal)) + normal @ (origin - point)
        )

    def foot_lowest(self, limb: str) -> float:
        """World z of the lowest point of ``limb``'s end-effector mesh at the current pose."""
        chain = self.ik.chains[limb]
        mesh = self._foot_meshes[limb]
        origin, rotation = self.robot.link_pose(chain.end_effector)
        return float(np.min(mesh @ rotation[2]) + origin[2])

    def _measure_posture(self) -> None:
        meshes = self.robot.link_meshes()
        self._foot_meshes = {}
        for limb, chain in self.ik.chains.items():
            vertices = np.asarray(meshes[chain.end_effector].vertices, dtype=np.float64)
            if len(vertices) == 0:
                raise ValueError(
                    f"limb {limb!r}: end-effector link {chain.end_effector!r} has no collision "
                    "geometry to stand on"
                )
            self._foot_meshes[limb] = vertices
        self.robot.set_configuration((0, 0, 0), self.base_quaternion(np.eye(3)), self.posture)
        contacts = self.ik.contact_positions()
        lowest = {limb: self.foot_lowest(limb) for limb in self.limbs}
        self.ground_offset = {limb: float(contacts[limb][2] - lowest[limb]) for limb in self.limbs}
        self.posture_height = -min(lowest.values())
        if self.posture_height <= 0:
            raise ValueError(
                f"at the posture the feet are not below the base (lowest foot at "
                f"{-self.posture_height:.3f} m): check up_axis and the posture"
            )
        xy = np.array([contacts[limb][:2] for limb in self.limbs])
        xy -= xy.mean(axis=0)
        self.footholds = {limb: xy[k] for k, limb in enumerate(self.limbs)}

    def _solve_stance(self) -> NDArray[np.float64]:
        """Joint angles (J,) standing level at ``stance_height`` on z = 0, base at the origin."""
        base = np.array([0.0, 0.0, self.stance_height])
        quaternion = self.base_quaternion(np.eye(3))
        q = self.posture.copy()
        for limb, chain in self.ik.chains.items():
            target = {limb: (*self.footholds[limb], self.ground_offset[limb])}
            best: tuple[float, NDArray[np.float64]] | None = None
            middle = len(chain.joints) // 2
            for bend in (0.0, KNEE_SEED, -KNEE_SEED):
                seed = q.copy()
                seed[chain.columns[middle]] += bend
                result = self.ik.solve(base, quaternion, target, seed, strict=False)
                if not result.reached:
                    continue
                score = self._knee_forwardness(limb)
                if best is None or score < best[0] - 1e-6:
                    best = (score, result.joint_angles)
            if best is None:
                raise IKError(
                    f"limb {limb!r} cannot reach its nominal foothold "
                    f"{np.round(target[limb], 3).tolist()} at stance height "
                    f"{self.stance_height:.3f} m"
                )
            q[chain.columns] = best[1][chain.columns]
        return q

    def _knee_forwardness(self, limb: str) -> float:
        """How far (m, canonical x) the limb's joint farthest from its hip-foot line lies ahead
        of that line at the robot's current configuration (level base): < 0 is knee back."""
        chain = self.ik.chains[limb]
        poses = self.robot.link_poses()
        joints = np.array([poses[link][0] for link in chain.links])
        foot = chain.contact_position(self.robot)
        hip = joints[0]
        line = foot - hip
        along = np.clip((joints - hip) @ line / (line @ line), 0.0, 1.0)
        offsets = joints - (hip + along[:, None] * line)
        k = int(np.argmax(np.linalg.norm(offsets, axis=1)))
        return float(offsets[k, 0])

    def close(self) -> None:
        """Release the robot if this model loaded it."""
        if self._owns_robot:
            self.robot.close()
