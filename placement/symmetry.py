"""Symmetric designs ([P] "Symmetry constraint"): parent map pi and rotation multiplier f_mult.

From base-frame mirror planes and a symmetric reference posture, every candidate's images under
the group the planes generate are looked up among the candidates (same link-frame pose mirrored
in the base frame). Candidates are visited in order; the first unvisited one of each orbit is the
parent, the others its children. f_mult[j] (roll, pitch, yaw signs) is found by testing which of
the eight sign patterns makes child j's frustum the mirror image of its parent's for random
angles, so it follows from the planes and the candidates' face frames, not from a table.

A design on the reduced variables expands as ``u[j] = u'[group[j]]`` and
``theta[j] = theta'[group[j]] * f_mult[j]``.

Planes are given in the canonical frame (x forward, y left, z up) and mapped into the robot's
base frame with its description's axes. Mirror images match within a tolerance: the robot
description's ``symmetry_tolerance``, or by default :data:`TOLERANCE_SCALE` times the robot's
bounding-box diagonal at the reference posture (CAD meshes of mirrored links differ by
millimetres); the nearest candidate within it is the image. :class:`PlaneReport` says, per
plane, how many candidates found their image and how far off it was; a plane that matches
nothing warns (its symmetry constraint would silently do nothing).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.robot import Robot
from placement.candidates import Candidate, apply_reference
from placement.config import PLANES

MATCH_TOLERANCE = 1e-4  # m: the shipped robot's (exact primitives), in its description
TOLERANCE_SCALE = 0.01  # default tolerance per metre of robot size (bounding-box diagonal)
NORMAL_TOLERANCE = 0.035  # unit-vector distance between mirrored normals (~2 degrees)
SIGN_PATTERNS = np.array(list(itertools.product((1, -1), repeat=3)), dtype=np.float64)


def sensor_rotation(theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotations (..., 3, 3) of angles (..., 3) = (roll, pitch, yaw) rad in the optical frame.

    R = R_y(yaw) R_x(pitch) R_z(roll): roll about the view axis z, pitch tilts the view about the
    image x axis, yaw pans it about the image y axis. Composed on the right of a base frame.
    """
    theta = np.asarray(theta, dtype=np.float64)
    cr, sr = np.cos(theta[..., 0]), np.sin(theta[..., 0])
    cp, sp = np.cos(theta[..., 1]), np.sin(theta[..., 1])
    cy, sy = np.cos(theta[..., 2]), np.sin(theta[..., 2])
    out = np.empty(theta.shape[:-1] + (3, 3))
    out[..., 0, 0] = cy * cr + sy * sp * sr
    out[..., 0, 1] = -cy * sr + sy * sp * cr
    out[..., 0, 2] = sy * cp
    out[..., 1, 0] = cp * sr
    out[..., 1, 1] = cp * cr
    out[..., 1, 2] = -sp
    out[..., 2, 0] = -sy * cr + cy * sp * sr
    out[..., 2, 1] = sy * sr + cy * sp * cr
    out[..., 2, 2] = cy * cp
    return out


def mirror_matrix(plane: str) -> NDArray[np.float64]:
    """(3, 3) reflection in the base-frame plane ``plane`` = 0 (``"x"``, ``"y"`` or ``"z"``)."""
    if plane not in PLANES:
        raise ValueError(f"symmetry plane must be one of {PLANES}, got {plane!r}")
    m = np.eye(3)
    m["xyz".index(plane), "xyz".index(plane)] = -1.0
    return m


@dataclass(frozen=True)
class PlaneReport:
    """How candidates mirror in one plane.

    Attributes:
        plane: canonical plane (``"x"``: x = 0).
        matched: candidates whose mirror image in this plane alone is a candidate.
        candidates: all candidates.
        max_error: largest distance (m) between a matched image and its candidate (0 if none).
        tolerance: the matching tolerance (m).
    """

    plane: str
    matched: int
    candidates: int
    max_error: float
    tolerance: float

    def line(self) -> str:
        return (
            f"plane {self.plane}: {self.matched}/{self.candidates} candidates matched "
            f"(max error {1000 * self.max_error:.2f} mm, tolerance {1000 * self.tolerance:.2f} mm)"
        )


@dataclass(frozen=True)
class SymmetryMap:
    """Parent map over K candidates.

    Attributes:
        parent: (K,) index of each candidate's parent; a parent (or a candidate without
            symmetric counterparts) points to itself.
        f_mult: (K, 3) roll/pitch/yaw sign of each candidate relative to its parent.
        parents: (K',) the parent indices, ascending.
        group: (K,) position of each candidate's parent in ``parents``.
    """

    parent: NDArray[np.int64]
    f_mult: NDArray[np.float64]
    parents: NDArray[np.int64]
    group: NDArray[np.int64]
    report: tuple[PlaneReport, ...] = ()

    @property
    def n_parents(self) -> int:
        return len(self.parents)

    def expand(
        self, u: NDArray[np.bool_], theta: NDArray[np.float64]
    ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """Full (N, K) flags and (N, K, 3) angles from reduced (N, K') flags and (N, K', 3)."""
        return u[:, self.group], theta[:, self.group] * self.f_mult


def identity_map(n: int) -> SymmetryMap:
    """No symmetry: every candidate is its own parent."""
    index = np.arange(n)
    return SymmetryMap(index, np.ones((n, 3)), index, index)


def _base_frame_poses(
    robot: Robot, candidates: Sequence[Candidate], posture: str
) -> tuple[NDArray, NDArray, NDArray]:
    """Base-frame positions (K, 3), link rotations and base optical frames (K, 3, 3)."""
    apply_reference(robot, posture)
    positions, links, frames = [], [], []
    for c in candidates:
        origin, rotation = robot.link_pose(c.link)
        positions.append(origin + rotation @ c.position)
        links.append(rotation)
        frames.append(rotation @ c.base_rotation)
    return np.array(positions), np.array(links), np.array(frames)


def _signs(
    parent_frame: NDArray, child_frame: NDArray, transform: NDArray, rng: np.random.Generator
) -> NDArray[np.float64] | None:
    """Sign pattern s with child(s * theta) == transform(parent(theta)) as frusta, or None."""
    theta = rng.uniform(-1.0, 1.0, (8, 3))
    parent = transform @ parent_frame @ sensor_rotation(theta)
    for signs in SIGN_PATTERNS:
        child = child_frame @ sensor_rotation(theta * signs)
        # A rectangular frustum is the same under a half turn about its axis; a mirror flips the
        # image's x, so compare the view axis exactly and the image x axis up to sign.
        same_axis = np.allclose(child[..., 2], parent[..., 2], atol=1e-9)
        x_dot = np.einsum("ni,ni->n", child[..., 0], parent[..., 0])
        if same_axis and np.allclose(np.abs(x_dot), 1.0, atol=1e-9):
            return signs
    return None


def base_mirrors(robot: Robot, planes: Sequence[str]) -> list[NDArray[np.float64]]:
    """(3, 3) reflections in the robot's base frame of the canonical ``planes``."""
    to_canonical = np.eye(3) if robot.description is None else robot.description.base_to_canonical()
    return [to_canonical.T @ mirror_matrix(p) @ to_canonical for p in planes]


def default_tolerance(robot: Robot) -> float:
    """:data:`TOLERANCE_SCALE` times the bounding-box diagonal (m) of the robot as posed."""
    vertices = robot.collision_vertices()
    return TOLERANCE_SCALE * float(np.linalg.norm(np.ptp(vertices, axis=0)))


def _matches(
    positions: NDArray, normals: NDArray, k: int, g: NDArray, tolerance: float
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Candidates matching the image of candidate ``k`` under ``g``, nearest first."""
    distance = np.linalg.norm(positions - g @ positions[k], axis=1)
    normal_ok = np.linalg.norm(normals - g @ normals[k], axis=1) < max(tolerance, NORMAL_TOLERANCE)
    match = np.flatnonzero((distance < tolerance) & normal_ok)
    order = np.argsort(distance[match], kind="stable")
    return match[order], distance[match[order]]


def build_symmetry(
    robot: Robot,
    candidates: Sequence[Candidate],
    planes: Sequence[str],
    reference_posture: str = "zero",
    tolerance: float | None = MATCH_TOLERANCE,
) -> SymmetryMap:
    """Parent map and f_mult for ``candidates`` under the mirror ``planes`` (canonical frame).

    ``tolerance`` (m) matches mirror images; ``None`` uses :func:`default_tolerance`. The robot
    is left at the reference posture (base at the origin). Warns for a plane that matches no
    candidate; raises ``ValueError`` if a mirror image exists but no sign pattern makes its
    orientation a mirror image.
    """
    mirrors = base_mirrors(robot, planes)
    group = [np.eye(3)]
    for m in mirrors:
        group += [m @ g for g in group]
    positions, _, frames = _base_frame_poses(robot, candidates, reference_posture)
    if tolerance is None:
        tolerance = default_tolerance(robot)
    normals = np.einsum("kij,kj->ki", frames, np.tile([0.0, 0.0, 1.0], (len(candidates), 1)))
    rng = np.random.default_rng(0)  # only probes the sign patterns; any angles would do
    n = len(candidates)
    parent = np.full(n, -1, dtype=np.int64)
    f_mult = np.ones((n, 3))
    for k in range(n):
        if parent[k] >= 0:
            continue
        parent[k] = k
        for g in group[1:]:
            match, _ = _matches(positions, normals, k, g, tolerance)
            match = match[parent[match] < 0]
            if len(match) == 0:
                continue
            j = int(match[0])
            signs = _signs(frames[k], frames[j], g, rng)
            if signs is None:
                raise ValueError(
                    f"candidate {candidates[j].name} mirrors {candidates[k].name} in position but "
                    "no roll/pitch/yaw sign pattern mirrors its orientation"
                )
            parent[j] = k
            f_mult[j] = signs
    parents = np.flatnonzero(parent == np.arange(n))
    lookup = {int(p): i for i, p in enumerate(parents)}
    report = tuple(
        _plane_report(plane, m, positions, normals, tolerance)
        for plane, m in zip(planes, mirrors, strict=True)
    )
    for plane in report:
        if plane.matched == 0 and n:
            warnings.warn(
                f"symmetry {plane.line()}: no candidate has a mirror image in this plane, so "
                "its constraint does nothing; check the description's symmetry_planes, axes and "
                "symmetry_tolerance",
                stacklevel=2,
            )
    group_index = np.array([lookup[int(p)] for p in parent], dtype=np.int64)
    return SymmetryMap(parent, f_mult, parents, group_index, report)


def _plane_report(
    plane: str, mirror: NDArray, positions: NDArray, normals: NDArray, tolerance: float
) -> PlaneReport:
    errors = []
    for k in range(len(positions)):
        _, distance = _matches(positions, normals, k, mirror, tolerance)
        if len(distance):
            errors.append(distance[0])
    return PlaneReport(plane, len(errors), len(positions), max(errors, default=0.0), tolerance)
