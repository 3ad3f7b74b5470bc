"""Compiled (numba) queries of a point or a segment against one packed region.

Regions are packed as ``verts`` (T, 2) float64 world coordinates and ``offsets`` (N + 1,) int64, so
region ``k`` has vertices ``verts[offsets[k]:offsets[k + 1]]`` (ring implicitly closed). A region
with a single vertex is a point region (used by the centroid baseline). ``orient[k]`` is +1 for a
counter-clockwise ring and -1 for a clockwise one, which fixes the inward normal of each edge.
Each function takes one region as ``verts[s:e]``; the path kernels (``kernels.py``) and the
post-optimisation kernels (``tour_kernels.py``) are built on them.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _project(
    ax: float, ay: float, bx: float, by: float, px: float, py: float
) -> tuple[float, float, float, float]:
    """Closest point of segment ab to p: returns (t, qx, qy, squared distance)."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
        t = min(1.0, max(0.0, t))
    qx = ax + t * dx
    qy = ay + t * dy
    return t, qx, qy, (px - qx) * (px - qx) + (py - qy) * (py - qy)


@njit(cache=True)
def crossing_inside(px: float, py: float, verts: np.ndarray, s: int, e: int) -> bool:
    """Even-odd crossing test for polygon verts[s:e]; boundary points may go either way."""
    inside = False
    j = e - 1
    for i in range(s, e):
        yi = verts[i, 1]
        yj = verts[j, 1]
        if (yi > py) != (yj > py):
            xc = verts[i, 0] + (py - yi) * (verts[j, 0] - verts[i, 0]) / (yj - yi)
            if px < xc:
                inside = not inside
        j = i
    return inside


@njit(cache=True)
def boundary_nearest(
    px: float, py: float, verts: np.ndarray, s: int, e: int
) -> tuple[float, float, float, int, float]:
    """Nearest boundary point of region verts[s:e] to p.

    Returns (qx, qy, squared distance, edge index i such that the edge runs verts[i] ->
    verts[i + 1 (wrapping)], parameter t along that edge).
    """
    best = np.inf
    bqx = verts[s, 0]
    bqy = verts[s, 1]
    bi = s
    bt = 0.0
    for i in range(s, e):
        j = i + 1 if i + 1 < e else s
        t, qx, qy, d2 = _project(verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1], px, py)
        if d2 < best:
            best = d2
            bqx = qx
            bqy = qy
            bi = i
            bt = t
    return bqx, bqy, best, bi, bt


@njit(cache=True)
def region_nearest(
    px: float, py: float, verts: np.ndarray, s: int, e: int
) -> tuple[float, float, float]:
    """Nearest point of the closed region (boundary and interior) to p: (qx, qy, distance)."""
    if e - s >= 3 and crossing_inside(px, py, verts, s, e):
        return px, py, 0.0
    qx, qy, d2, _, _ = boundary_nearest(px, py, verts, s, e)
    return qx, qy, np.sqrt(d2)


@njit(cache=True)
def _seg_intersection(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
) -> tuple[bool, float, float]:
    """Intersection of segments ab and cd: (hit, x, y) with the point on ab."""
    rx = bx - ax
    ry = by - ay
    sx = dx - cx
    sy = dy - cy
    den = rx * sy - ry * sx
    if den == 0.0:
        return False, 0.0, 0.0
    qx = cx - ax
    qy = cy - ay
    t = (qx * sy - qy * sx) / den
    u = (qx * ry - qy * rx) / den
    if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
        return True, ax + t * rx, ay + t * ry
    return False, 0.0, 0.0


@njit(cache=True)
def segment_region_nearest(
    ax: float, ay: float, bx: float, by: float, verts: np.ndarray, s: int, e: int
) -> tuple[float, float, float, float, float]:
    """Closest pair between segment ab and the region: (xx, xy) on ab, (zx, zy) in the region,
    and their distance."""
    zx, zy, d = region_nearest(ax, ay, verts, s, e)
    bxx, bxy, bzx, bzy, bd = ax, ay, zx, zy, d
    zx, zy, d = region_nearest(bx, by, verts, s, e)
    if d < bd:
        bxx, bxy, bzx, bzy, bd = bx, by, zx, zy, d
    if bd == 0.0:
        return bxx, bxy, bzx, bzy, bd
    for i in range(s, e):
        # Region vertices against the segment cover the remaining closest-pair candidates.
        vx = verts[i, 0]
        vy = verts[i, 1]
        _, qx, qy, d2 = _project(ax, ay, bx, by, vx, vy)
        d = np.sqrt(d2)
        if d < bd:
            bxx, bxy, bzx, bzy, bd = qx, qy, vx, vy, d
        if e - s >= 2:
            j = i + 1 if i + 1 < e else s
            hit, hx, hy = _seg_intersection(ax, ay, bx, by, vx, vy, verts[j, 0], verts[j, 1])
            if hit:
                return hx, hy, hx, hy, 0.0
    return bxx, bxy, bzx, bzy, bd


@njit(cache=True)
def nudge_inside(
    zx: float, zy: float, verts: np.ndarray, s: int, e: int, orient: float, eps: float
) -> tuple[float, float]:
    """Move a point lying on (or within eps of) the boundary eps inwards.

    The direction is the inward normal of the nearest edge, or the mean of the two adjacent
    edges' normals at a vertex. Returns the point unchanged when it is already deeper inside than
    eps, for point regions, or when the nudged point would leave the region (thin spikes).
    """
    n = e - s
    if n < 3:
        return zx, zy
    qx, qy, d2, i, t = boundary_nearest(zx, zy, verts, s, e)
    if d2 > eps * eps and crossing_inside(zx, zy, verts, s, e):
        return zx, zy
    j = i + 1 if i + 1 < e else s
    ex = verts[j, 0] - verts[i, 0]
    ey = verts[j, 1] - verts[i, 1]
    le = np.hypot(ex, ey)
    # Left normal of an edge points inside a counter-clockwise ring.
    nx = -orient * ey / le
    ny = orient * ex / le
    if t <= 1e-9 or t >= 1.0 - 1e-9:
        k = (i - 1 if i > s else e - 1) if t <= 1e-9 else (j + 1 if j + 1 < e else s)
        a = i if t <= 1e-9 else j
        if t <= 1e-9:
            fx = verts[a, 0] - verts[k, 0]
            fy = verts[a, 1] - verts[k, 1]
        else:
            fx = verts[k, 0] - verts[a, 0]
            fy = verts[k, 1] - verts[a, 1]
        lf = np.hypot(fx, fy)
        nx += -orient * fy / lf
        ny += orient * fx / lf
        ln = np.hypot(nx, ny)
        if ln == 0.0:
            return zx, zy
        nx /= ln
        ny /= ln
    cx = qx + eps * nx
    cy = qy + eps * ny
    if crossing_inside(cx, cy, verts, s, e):
        return cx, cy
    return zx, zy


@njit(cache=True)
def nearest_in_regions(
    px: float, py: float, verts: np.ndarray, offsets: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest point of every region to p: points (N, 2) and distances (N,)."""
    n = offsets.shape[0] - 1
    pts = np.empty((n, 2))
    dist = np.empty(n)
    for k in range(n):
        qx, qy, d = region_nearest(px, py, verts, offsets[k], offsets[k + 1])
        pts[k, 0] = qx
        pts[k, 1] = qy
        dist[k] = d
    return pts, dist
