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
from numba import njit, prange
from numpy.typing import NDArray

from envs.robot import Robot


@dataclass(frozen=True)
class Blocked:
    """A candidate dropped: its index, the link in the way, distance to it (m), inside it?"""

    index: int
    link: str
    distance: float
    inside: bool


@njit(cache=True)
def _triangle_distance(p: NDArray, t: NDArray) -> float:
    """Distance from point p (3,) to triangle t (3, 3), after Ericson, *Real-Time Collision
    Detection* 5.1.5; scalar arithmetic only (no temporary arrays in the inner loop)."""
    abx, aby, abz = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    acx, acy, acz = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    apx, apy, apz = p[0] - t[0, 0], p[1] - t[0, 1], p[2] - t[0, 2]
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return np.sqrt(apx * apx + apy * apy + apz * apz)
    bpx, bpy, bpz = p[0] - t[1, 0], p[1] - t[1, 1], p[2] - t[1, 2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return np.sqrt(bpx * bpx + bpy * bpy + bpz * bpz)
    cpx, cpy, cpz = p[0] - t[2, 0], p[1] - t[2, 1], p[2] - t[2, 2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return np.sqrt(cpx * cpx + cpy * cpy + cpz * cpz)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    # Closest point a + v ab + w ac, (v, w) by region.
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v, w = d1 / (d1 - d3), 0.0
    elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        v, w = 0.0, d2 / (d2 - d6)
    elif va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        v = 1.0 - w
    else:
        total = va + vb + vc
        if total == 0.0:  # degenerate triangle: its edges belong to its neighbours too
            return np.inf
        v, w = vb / total, vc / total
    qx = apx - v * abx - w * acx
    qy = apy - v * aby - w * acy
    qz = apz - v * abz - w * acz
    return np.sqrt(qx * qx + qy * qy + qz * qz)


@njit(cache=True)
def _solid_angle(p: NDArray, t: NDArray) -> float:
    """Signed solid angle of triangle t (3, 3) seen from p (3,) (van Oosterom, Strackee 1983)."""
    x0, x1, x2 = t[0, 0] - p[0], t[0, 1] - p[1], t[0, 2] - p[2]
    y0, y1, y2 = t[1, 0] - p[0], t[1, 1] - p[1], t[1, 2] - p[2]
    z0, z1, z2 = t[2, 0] - p[0], t[2, 1] - p[1], t[2, 2] - p[2]
    lx = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    ly = np.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    lz = np.sqrt(z0 * z0 + z1 * z1 + z2 * z2)
    triple = x0 * (y1 * z2 - y2 * z1) + x1 * (y2 * z0 - y0 * z2) + x2 * (y0 * z1 - y1 * z0)
    denominator = (
        lx * ly * lz
        + (x0 * y0 + x1 * y1 + x2 * y2) * lz
        + (x0 * z0 + x1 * z1 + x2 * z2) * ly
        + (y0 * z0 + y1 * z1 + y2 * z2) * lx
    )
    return 2.0 * np.arctan2(triple, denominator)


@njit(parallel=True, cache=True)
def distance_and_winding(
    points: NDArray[np.float64], triangles: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Distances (P,) from points (P, 3) to the nearest of triangles (F, 3, 3) and the points'
    generalised winding numbers (P,): about +-1 inside a closed mesh (sign by orientation), 0
    outside, in between near holes of an open one (Jacobson et al. 2013)."""
    count = points.shape[0]
    distance = np.full(count, np.inf)
    winding = np.zeros(count)
    for i in prange(count):
        best, total = np.inf, 0.0
        for f in range(triangles.shape[0]):
            best = min(best, _triangle_distance(points[i], triangles[f]))
            total += _solid_angle(points[i], triangles[f])
        distance[i] = best
        winding[i] = total / (4.0 * np.pi)
    return distance, winding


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
        triangles = np.ascontiguousarray(mesh.triangles, dtype=np.float64)
        distance, winding = distance_and_winding(np.ascontiguousarray(local[near]), triangles)
        inside = np.abs(winding) > 0.5
        for k, is_inside, d in zip(near, inside, distance, strict=True):
            too_close = is_inside or (name != links[k] and d < clearance)
            if too_close and (k not in found or d < found[k].distance):
                found[int(k)] = Blocked(int(k), name, float(d), bool(is_inside))
    return [found[k] for k in sorted(found)]
