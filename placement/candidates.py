"""Candidate sensor mounts from link bounding-box faces ([P] "Semi-automatic detection").

For each link not excluded, each face of its link-frame bounding box that is not excluded gets a
grid of points (spacing from the config, or the sensor body's largest centre-to-edge distance);
each point is projected onto the link's collision geometry by a ray cast against the face normal
at the reference posture, and kept only if that ray first hits the link itself. Designer-added
mounts (the feet) are projected the same way. Each candidate faces out of its face: its base
optical frame has z along the outward face normal. Candidates whose optical centre lies inside
a link, or within the clearance of another link, are dropped and counted
(:func:`candidate_search`, :mod:`placement.clearance`).
"""

from __future__ import annotations

import fnmatch
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.camera import DepthCameraIntrinsics
from envs.raycast import RayScene
from envs.robot import Robot
from placement.clearance import Blocked, blocked
from placement.config import FACES, CandidateConfig, ManualCandidate

PROJECTION_MARGIN = 0.05  # m outside the bounding box where projection rays start


@dataclass(frozen=True)
class Candidate:
    """One candidate mount.

    Attributes:
        link: link name.
        face: bounding-box face (one of ``config.FACES``) or ``"manual"``.
        position: (3,) optical centre in the link frame (m), ``clearance`` outside the surface.
        normal: (3,) unit outward normal in the link frame.
        base_rotation: (3, 3) base optical frame -> link frame (optical z = ``normal``).
    """

    link: str
    face: str
    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    base_rotation: NDArray[np.float64]

    @property
    def name(self) -> str:
        p = self.position
        return f"{self.link}{self.face}@{p[0]:+.3f},{p[1]:+.3f},{p[2]:+.3f}"


def sensor_spacing(intrinsics: DepthCameraIntrinsics) -> float:
    """Largest distance (m) from the sensor body's centre to one of its edges (a box's 12 edges)."""
    half = np.sort(np.asarray(intrinsics.body_size)) / 2
    return float(np.hypot(half[1], half[2]))


def face_frame(normal: NDArray[np.float64]) -> NDArray[np.float64]:
    """(3, 3) base optical frame for an outward ``normal``: z = normal, x along a link axis.

    x is the link axis after the normal's dominant one (cyclically), made orthogonal, so mirrored
    faces get mirrored frames (what the symmetry module relies on).
    """
    z = normal / np.linalg.norm(normal)
    reference = np.zeros(3)
    reference[(int(np.argmax(np.abs(z))) + 1) % 3] = 1.0
    x = reference - (reference @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def apply_reference(robot: Robot, posture: str) -> None:
    """Put ``robot`` at a posture of its description with its base frame at the world's.

    A robot loaded from a bare URDF has only ``"zero"`` (all joints at zero).
    """
    if robot.description is None and posture == "zero":
        angles: dict[str, float] | NDArray = np.zeros(len(robot.joint_names))
    else:
        angles = robot.posture(posture)
    robot.set_configuration((0, 0, 0), (0, 0, 0, 1), angles)


def _face_axis(face: str) -> tuple[int, float]:
    return "xyz".index(face[1]), 1.0 if face[0] == "+" else -1.0


def _grid(low: NDArray, high: NDArray, axis: int, spacing: float) -> NDArray[np.float64]:
    """Points (N, 3) of a centred grid on the box face at ``axis`` (its coordinate left 0)."""
    in_face = [a for a in range(3) if a != axis]
    lines = []
    for a in in_face:
        count = max(1, int(np.floor((high[a] - low[a]) / spacing)))
        lines.append((low[a] + high[a]) / 2 + (np.arange(count) - (count - 1) / 2) * spacing)
    u, v = np.meshgrid(*lines, indexing="ij")
    points = np.zeros((u.size, 3))
    points[:, in_face[0]] = u.ravel()
    points[:, in_face[1]] = v.ravel()
    return points


def _excluded(link: str, face: str, config: CandidateConfig) -> bool:
    if any(fnmatch.fnmatch(link, p) for p in config.excluded_links):
        return True
    return any(fnmatch.fnmatch(link, p) and face == f for p, f in config.excluded_faces)


def generate_candidates(
    robot: Robot,
    config: CandidateConfig,
    intrinsics: DepthCameraIntrinsics | None = None,
    reference_posture: str = "zero",
) -> list[Candidate]:
    """The kept candidates of :func:`candidate_search`; warns if any were dropped."""
    kept, dropped = candidate_search(robot, config, intrinsics, reference_posture)
    if dropped:
        warnings.warn(
            f"{len(dropped)} candidates dropped: inside or within {config.clearance} m of "
            f"another link at the reference posture (first: {dropped[0][0].name} near "
            f"{dropped[0][1].link})",
            stacklevel=2,
        )
    return kept


def candidate_search(
    robot: Robot,
    config: CandidateConfig,
    intrinsics: DepthCameraIntrinsics | None = None,
    reference_posture: str = "zero",
) -> tuple[list[Candidate], list[tuple[Candidate, Blocked]]]:
    """Candidate mounts on ``robot`` (order: link order, face order, grid order, manual), and
    those dropped as blocked by a link (with what blocked them).

    The robot is left at the reference posture. Raises ``ValueError`` (listing the links) for an
    exclusion pattern that matches no link (a typo would silently keep sensors where the
    designer excluded them), a manual candidate on an unknown link, or one whose projection ray
    misses its own link (it would silently vanish).
    """
    spacing = config.spacing or sensor_spacing(intrinsics or DepthCameraIntrinsics())
    _check_patterns(robot, config)
    apply_reference(robot, reference_posture)
    scene = RayScene(None, robot)
    meshes = robot.link_meshes()
    requests: list[tuple[str, str, NDArray, NDArray]] = []  # link, face, points, normal
    for link in robot.link_names:
        mesh = meshes[link]
        if len(mesh.faces) == 0:
            continue
        low, high = mesh.bounds
        for face in FACES:
            if _excluded(link, face, config):
                continue
            axis, sign = _face_axis(face)
            points = _grid(low, high, axis, spacing)
            points[:, axis] = (high if sign > 0 else low)[axis]
            normal = np.zeros(3)
            normal[axis] = sign
            requests.append((link, face, points, normal))
    candidates = []
    for link, face, points, normal in requests:
        candidates += _project(robot, scene, link, face, points, normal, config.clearance)
    for i, manual in enumerate(config.manual):
        if manual.link not in robot.link_names:
            raise ValueError(
                f"candidates.manual[{i}].link: unknown link {manual.link!r}; links: "
                f"{list(robot.link_names)}"
            )
        projected = _project(robot, scene, *_manual_request(manual), config.clearance)
        if not projected:
            raise ValueError(
                f"candidates.manual[{i}] on link {manual.link!r} at {list(manual.position)}: its "
                f"projection ray against normal {list(manual.normal)} misses the link (it starts "
                f"{PROJECTION_MARGIN} m outside the point); move the point onto the link's "
                f"surface or fix the normal. Links: {list(robot.link_names)}"
            )
        candidates += projected
    found = blocked(
        robot, [c.link for c in candidates], [c.position for c in candidates], config.clearance
    )
    drop = {b.index: b for b in found}
    kept = [c for k, c in enumerate(candidates) if k not in drop]
    return kept, [(candidates[k], b) for k, b in drop.items()]


def _check_patterns(robot: Robot, config: CandidateConfig) -> None:
    """Raise ``ValueError`` for an exclusion pattern that matches none of ``robot``'s links."""
    patterns = [("excluded_links", p) for p in config.excluded_links]
    patterns += [("excluded_faces", p) for p, _ in config.excluded_faces]
    for field, pattern in patterns:
        if not fnmatch.filter(robot.link_names, pattern):
            raise ValueError(
                f"candidates.{field} pattern {pattern!r} matches no link; "
                f"links: {list(robot.link_names)}"
            )


def _manual_request(manual: ManualCandidate) -> tuple[str, str, NDArray, NDArray]:
    normal = np.asarray(manual.normal) / np.linalg.norm(manual.normal)
    return manual.link, "manual", np.asarray([manual.position]), normal


def _project(
    robot: Robot,
    scene: RayScene,
    link: str,
    face: str,
    points: NDArray[np.float64],
    normal: NDArray[np.float64],
    clearance: float,
) -> list[Candidate]:
    """Candidates from link-frame ``points`` projected against ``normal`` onto ``link``."""
    origin, rotation = robot.link_pose(link)
    starts = points + PROJECTION_MARGIN * normal
    hits = scene.first_hit(
        starts @ rotation.T + origin, np.broadcast_to(-(rotation @ normal), starts.shape)
    )
    own = hits.link_index == robot.link_index(link)
    frame = face_frame(normal)
    return [
        Candidate(link, face, start - (d - clearance) * normal, normal.copy(), frame)
        for start, d in zip(starts[own], hits.distance[own], strict=True)
    ]
