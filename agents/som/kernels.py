"""Compiled (numba) path kernels of the SOM: winner queries, adaptation, coverage, length.

Paths are waypoint arrays (M, 2) in world coordinates; regions are packed as described in
``region_kernels.py`` (``verts`` (T, 2), ``offsets`` (N + 1,), ``orient`` (N,), ``bbox`` (N, 4)).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from agents.som.region_kernels import nudge_inside, region_nearest, segment_region_nearest


@njit(cache=True)
def _box_gap(
    ax0: float, ay0: float, ax1: float, ay1: float, bx0: float, by0: float, bx1: float, by1: float
) -> float:
    """Distance between two axis-aligned boxes (0 when they overlap)."""
    gx = max(0.0, max(ax0, bx0) - min(ax1, bx1))
    gy = max(0.0, max(ay0, by0) - min(ay1, by1))
    return np.sqrt(gx * gx + gy * gy)


@njit(cache=True)
def _edge_gap(
    path: np.ndarray, i: int, x0: float, y0: float, x1: float, y1: float
) -> tuple[float, float, float, float, float]:
    """Edge i of a path (to waypoint i + 1, wrapping) as (ax, ay, bx, by) and the gap between
    its bounding box and the box (x0, y0, x1, y1)."""
    j = i + 1 if i + 1 < path.shape[0] else 0
    ax = path[i, 0]
    ay = path[i, 1]
    bx = path[j, 0]
    by = path[j, 1]
    gap = _box_gap(min(ax, bx), min(ay, by), max(ax, bx), max(ay, by), x0, y0, x1, y1)
    return ax, ay, bx, by, gap


@njit(cache=True)
def winner_query(
    path: np.ndarray,
    closed: bool,
    verts: np.ndarray,
    s: int,
    e: int,
    orient: float,
    eps: float,
    tie: float,
) -> tuple[bool, int, float, float, float, float]:
    """[S] Alg. 2 lines 1-7 and the nudge: winner of region verts[s:e] on a path (M, 2).

    Distances closer than ``tie`` (world units) count as a tie, won by the waypoint. Returns
    (is_edge, index, zx, zy, xx, xy). For a waypoint winner ``index`` is the waypoint; for an edge
    winner the new waypoint (xx, xy) goes between ``index`` and ``index + 1`` (wrapping for
    closed paths). (zx, zy) is the nudged target inside the region.
    """
    m = path.shape[0]
    rx0 = verts[s, 0]
    ry0 = verts[s, 1]
    rx1 = rx0
    ry1 = ry0
    for i in range(s + 1, e):
        rx0 = min(rx0, verts[i, 0])
        rx1 = max(rx1, verts[i, 0])
        ry0 = min(ry0, verts[i, 1])
        ry1 = max(ry1, verts[i, 1])
    bw = 0
    bzx = path[0, 0]
    bzy = path[0, 1]
    dw = np.inf
    for i in range(m):
        # The region's bounding box bounds the distance from below: skip hopeless candidates.
        px = path[i, 0]
        py = path[i, 1]
        if _box_gap(px, py, px, py, rx0, ry0, rx1, ry1) >= dw:
            continue
        zx, zy, d = region_nearest(px, py, verts, s, e)
        if d < dw:
            dw = d
            bw = i
            bzx = zx
            bzy = zy
            if d == 0.0:
                break
    # A two-waypoint loop is one segment travelled twice; test it once so ties cannot arise.
    n_edges = m if (closed and m >= 3) else m - 1
    de = np.inf
    be = 0
    exx = 0.0
    exy = 0.0
    ezx = 0.0
    ezy = 0.0
    if dw > 0.0:
        for i in range(n_edges):
            ax, ay, bx, by, gap = _edge_gap(path, i, rx0, ry0, rx1, ry1)
            if gap >= min(de, dw):
                continue
            xx, xy, zx, zy, d = segment_region_nearest(ax, ay, bx, by, verts, s, e)
            if d < de:
                de = d
                be = i
                exx, exy, ezx, ezy = xx, xy, zx, zy
    # An edge point wins only when it is closer by more than round-off: when the nearest edge
    # point is the nearest waypoint itself, the two distances tie up to the last bits.
    if de >= dw - tie:
        if dw == 0.0:
            return False, bw, bzx, bzy, path[bw, 0], path[bw, 1]
        zx, zy = nudge_inside(bzx, bzy, verts, s, e, orient, eps)
        return False, bw, zx, zy, path[bw, 0], path[bw, 1]
    zx, zy = nudge_inside(ezx, ezy, verts, s, e, orient, eps)
    return True, be, zx, zy, exx, exy


@njit(cache=True)
def coverage_matrix(
    points: np.ndarray, verts: np.ndarray, offsets: np.ndarray, bbox: np.ndarray, tol: float
) -> np.ndarray:
    """cov[m, k] is True when point m lies within distance tol of region k. Shapes (M, 2) ->
    (M, N); bbox is (N, 4) = (xmin, ymin, xmax, ymax) per region."""
    n = offsets.shape[0] - 1
    m = points.shape[0]
    cov = np.zeros((m, n), dtype=np.bool_)
    for a in range(m):
        px = points[a, 0]
        py = points[a, 1]
        for k in range(n):
            if (
                px < bbox[k, 0] - tol
                or px > bbox[k, 2] + tol
                or py < bbox[k, 1] - tol
                or py > bbox[k, 3] + tol
            ):
                continue
            _, _, d = region_nearest(px, py, verts, offsets[k], offsets[k + 1])
            cov[a, k] = d <= tol
    return cov


@njit(cache=True)
def path_coverage(
    path: np.ndarray,
    closed: bool,
    verts: np.ndarray,
    offsets: np.ndarray,
    bbox: np.ndarray,
    tol: float,
) -> np.ndarray:
    """cov[k] is True when some point of the path (M, 2) (its waypoints and the segments between
    them, the closing one too for a closed loop of >= 3 waypoints) lies within tol of region k."""
    n = offsets.shape[0] - 1
    m = path.shape[0]
    cov = np.zeros(n, dtype=np.bool_)
    if m == 0:
        return cov
    n_edges = m if (closed and m >= 3) else m - 1
    for k in range(n):
        s = offsets[k]
        e = offsets[k + 1]
        if m == 1:
            _, _, d = region_nearest(path[0, 0], path[0, 1], verts, s, e)
            cov[k] = d <= tol
            continue
        for i in range(n_edges):
            ax, ay, bx, by, gap = _edge_gap(path, i, bbox[k, 0], bbox[k, 1], bbox[k, 2], bbox[k, 3])
            if gap > tol:
                continue
            if segment_region_nearest(ax, ay, bx, by, verts, s, e)[4] <= tol:
                cov[k] = True
                break
    return cov


@njit(cache=True)
def adapt_path(
    path: np.ndarray,
    fixed: np.ndarray,
    closed: bool,
    is_edge: bool,
    index: int,
    zx: float,
    zy: float,
    xx: float,
    xy: float,
    sigma: float,
    mu: float,
) -> tuple[np.ndarray, np.ndarray, float]:
    """[S] Alg. 2 lines 8-19 on a copy of the path: insert the winner if needed, then move every
    free waypoint towards z by f(sigma, l) = mu * exp(-l^2 / sigma^2), l = hops from the winner.

    Returns (new path (M', 2), new fixed mask (M',), path length).
    """
    m = path.shape[0]
    insert_at = -1
    if is_edge:
        insert_at = index + 1
    elif fixed[index] or m == 1:
        # A fixed waypoint never moves: a free copy next to it (inside the path) wins instead.
        # A lone waypoint is copied too: a path without edges could otherwise never grow again
        # and would only hop from region to region.
        insert_at = index + 1 if index == 0 else index
    if insert_at >= 0:
        new = np.empty((m + 1, 2))
        new_fixed = np.empty(m + 1, dtype=np.bool_)
        new[:insert_at] = path[:insert_at]
        new_fixed[:insert_at] = fixed[:insert_at]
        new[insert_at, 0] = xx
        new[insert_at, 1] = xy
        new_fixed[insert_at] = False
        new[insert_at + 1 :] = path[insert_at:]
        new_fixed[insert_at + 1 :] = fixed[insert_at:]
        w = insert_at
    else:
        new = path.copy()
        new_fixed = fixed.copy()
        w = index
    mm = new.shape[0]
    s2 = sigma * sigma
    # Late in a long run sigma^2 underflows; the neighbourhood is then empty (f = 0 for l > 0).
    inv_s2 = 1.0 / s2 if s2 > 0.0 else np.inf
    for i in range(mm):
        if new_fixed[i]:
            continue
        hops = abs(i - w)
        if closed:
            hops = min(hops, mm - hops)
        f = mu * np.exp(-(hops * hops) * inv_s2) if hops > 0 else mu
        if f > 0.0:
            new[i, 0] += f * (zx - new[i, 0])
            new[i, 1] += f * (zy - new[i, 1])
    return new, new_fixed, path_length(new, closed)


@njit(cache=True)
def adapted_length(
    path: np.ndarray,
    fixed: np.ndarray,
    closed: bool,
    is_edge: bool,
    index: int,
    zx: float,
    zy: float,
    xx: float,
    xy: float,
    sigma: float,
    mu: float,
) -> float:
    """Length of ``adapt_path``'s result only: returning a float instead of two new arrays
    avoids boxing them for robots that are not selected."""
    return adapt_path(path, fixed, closed, is_edge, index, zx, zy, xx, xy, sigma, mu)[2]


@njit(cache=True)
def path_length(path: np.ndarray, closed: bool) -> float:
    """Length of a path (M, 2); closed loops include the edge back to the first waypoint."""
    total = 0.0
    m = path.shape[0]
    for i in range(m - 1):
        total += np.hypot(path[i + 1, 0] - path[i, 0], path[i + 1, 1] - path[i, 1])
    if closed and m >= 2:
        total += np.hypot(path[0, 0] - path[m - 1, 0], path[0, 1] - path[m - 1, 1])
    return total
