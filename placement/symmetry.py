"""Symmetric designs ([P] "Symmetry constraint"): parent map pi and rotation multiplier f_mult.

From base-frame mirror planes and a symmetric reference posture, every candidate's images under
the group the planes generate are looked up among the candidates (same link-frame pose mirrored
in the base frame). Candidates are visited in order; the first unvisited one of each orbit is the
parent, the others its children. f_mult[j] (roll, pitch, yaw signs) is found by testing which of
the eight sign patterns makes child j's frustum the mirror image of its parent's for random
angles, so it follows from the planes and the candidates' face frames, not from a table.

A design on the reduced variables expands as ``u[j] = u'[group[j]]`` and
``theta[j] = theta'[group[j]] * f_mult[j]``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.robot import Robot
from placement.candidates import Candidate, apply_reference
from placement.config import PLANES

MATCH_TOLERANCE = 1e-4  # m and unit-vector components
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


def build_symmetry(
    robot: Robot,
    candidates: Sequence[Candidate],
    planes: Sequence[str],
    reference_posture: str = "zero",
) -> SymmetryMap:
    """Parent map and f_mult for ``candidates`` under the mirror ``planes`` (base frame).

    The robot is left at the reference posture (base at the origin). Raises ``ValueError`` if a
    mirror image exists but no sign pattern makes its orientation a mirror image.
    """
    mirrors = [mirror_matrix(p) for p in planes]
    group = [np.eye(3)]
    for m in mirrors:
        group += [m @ g for g in group]
    positions, _, frames = _base_frame_poses(robot, candidates, reference_posture)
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
            target = g @ positions[k]
            target_normal = g @ normals[k]
            distance = np.linalg.norm(positions - target, axis=1)
            match = np.flatnonzero(
                (distance < MATCH_TOLERANCE)
                & (np.linalg.norm(normals - target_normal, axis=1) < MATCH_TOLERANCE)
                & (parent < 0)
            )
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
    return SymmetryMap(parent, f_mult, parents, np.array([lookup[int(p)] for p in parent]))
