"""Candidates whose camera would sit inside, or too close to, a link of the robot.

A candidate is projected onto its own link's surface, but on CAD robots that surface can lie
inside another link (the aliengo shank's +z face inside the thigh) or its optical centre can
end up inside a neighbouring part; such a camera sees nothing, yet the optimiser would happily
pick it. :func:`blocked` finds them at the reference posture: optical centres inside any link
(generalised winding number, robust to meshes that are not watertight) or closer than a
clearance to a link other than their own (exact point-triangle distance).

Ray casts cannot answer this: a ray starting inside a collision shape ignores that shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.robot import Robot

PAIRS = 500_000  # point-triangle pairs per vectorised block (~12 MB per temporary array)


@dataclass(frozen=True)
class Blocked:
    """A candidate dropped: its index, the link in the way, distance to it (m), inside it?"""

    index: int
    link: str
    distance: float
    inside: bool


def _step(n_points: int) -> int:
    """Triangles per block for ``n_points`` points."""
    return max(1, PAIRS // max(1, n_points))


def point_triangle_distance(
    points: NDArray[np.float64], triangles: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Distances (P, F) from points (P, 3) to triangles (F, 3, 3); inf for degenerate ones.

    Closest-point regions after Ericson, *Real-Time Collision Detection* §5.1.5.
    """
    p = points[:, None, :]
    a, b, c = (triangles[None, :, i, :] for i in range(3))
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c

    def dot(u: NDArray, v: NDArray) -> NDArray:
        return np.einsum("...i,...i->...", u, v)

    d1, d2 = dot(ab, ap), dot(ac, ap)
    d3, d4 = dot(ab, bp), dot(ac, bp)
    d5, d6 = dot(ab, cp), dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = va + vb + vc
        closest = a + ab * (vb / denominator)[..., None] + ac * (vc / denominator)[..., None]
        # Later assignments take priority, so the regions go in reverse order of Ericson's tests.
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        on_bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
        closest = np.where(on_bc[..., None], b + (c - b) * w[..., None], closest)
        on_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        closest = np.where(on_ac[..., None], a + ac * (d2 / (d2 - d6))[..., None], closest)
        closest = np.where(((d6 >= 0) & (d5 <= d6))[..., None], c, closest)
        on_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        closest = np.where(on_ab[..., None], a + ab * (d1 / (d1 - d3))[..., None], closest)
        closest = np.where(((d3 >= 0) & (d4 <= d3))[..., None], b, closest)
        closest = np.where(((d1 <= 0) & (d2 <= 0))[..., None], a, closest)
    distance = np.linalg.norm(p - closest, axis=-1)
    return np.where(np.isfinite(distance), distance, np.inf)


def winding_number(points: NDArray[np.float64], triangles: NDArray[np.float64]) -> NDArray:
    """Generalised winding numbers (P,) of points (P, 3) w.r.t. triangles (F, 3, 3).

    About +-1 inside a closed mesh (sign by orientation), 0 outside, in between for open ones
    (Jacobson et al. 2013; solid angles by van Oosterom and Strackee).
    """
    total = np.zeros(len(points))
    step = _step(len(points))
    for start in range(0, len(triangles), step):
        corners = triangles[None, start : start + step] - points[:, None, None, :]
        a, b, c = corners[..., 0, :], corners[..., 1, :], corners[..., 2, :]
        la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
        numerator = np.einsum("...i,...i->...", a, np.cross(b, c))
        denominator = (
            la * lb * lc
            + np.einsum("...i,...i->...", a, b) * lc
            + np.einsum("...i,...i->...", a, c) * lb
            + np.einsum("...i,...i->...", b, c) * la
        )
        total += 2.0 * np.arctan2(numerator, denominator).sum(axis=1)
    return total / (4.0 * np.pi)


def blocked(
    robot: Robot, links: list[str], positions: NDArray[np.float64], clearance: float
) -> list[Blocked]:
    """Candidates (optical centres ``positions`` (K, 3) in their ``links``' frames) that are
    inside a link, or within ``clearance`` (m) of a link other than their own, at the robot's
    current posture; at most one entry per candidate (the nearest link in the way)."""
    poses = robot.link_poses()
    world = np.array(
        [poses[link][0] + poses[link][1] @ p for link, p in zip(links, positions, strict=True)]
    ).reshape(-1, 3)
    found: dict[int, Blocked] = {}
    for name, mesh in robot.link_meshes().items():
        if len(mesh.faces) == 0:
            continue
        origin, rotation = poses[name]
        local = (world - origin) @ rotation  # into the link frame
        low, high = mesh.bounds
        near = np.flatnonzero(np.all((local >= low - clearance) & (local <= high + clearance), 1))
        if len(near) == 0:
            continue
        triangles = np.asarray(mesh.triangles, dtype=np.float64)
        inside = np.abs(winding_number(local[near], triangles)) > 0.5
        distance = np.full(len(near), np.inf)
        step = _step(len(near))
        for start in range(0, len(triangles), step):
            block = point_triangle_distance(local[near], triangles[start : start + step])
            distance = np.minimum(distance, block.min(axis=1))
        for k, is_inside, d in zip(near, inside, distance, strict=True):
            too_close = is_inside or (name != links[k] and d < clearance)
            if too_close and (k not in found or d < found[k].distance):
                found[int(k)] = Blocked(int(k), name, float(d), bool(is_inside))
    return [found[k] for k in sorted(found)]
