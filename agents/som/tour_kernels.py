"""Compiled (numba) kernels of the post-optimisation: tour reordering and cheapest insertion.

Tours are reordered as cycles over a distance matrix ``dist`` (n, n) with a boolean ``locked``
(n, n) of edges that must stay (a dummy node closes open paths: free ends join it at cost 0, fixed
ends are locked to it). Regions are packed as in ``region_kernels.py``; all points are world
coordinates.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from agents.som.region_kernels import nudge_inside, region_nearest, segment_region_nearest


@njit(cache=True)
def _two_opt_pass(dist: np.ndarray, locked: np.ndarray, tour: np.ndarray, tol: float) -> bool:
    """First-improvement 2-opt over the cycle ``tour`` (in place). Returns whether it moved."""
    n = tour.shape[0]
    moved = False
    for i in range(n - 2):
        a = tour[i]
        b = tour[i + 1]
        for j in range(i + 2, n):
            if locked[a, b]:
                break
            if i == 0 and j == n - 1:
                continue
            c = tour[j]
            d = tour[(j + 1) % n]
            if locked[c, d]:
                continue
            delta = dist[a, c] + dist[b, d] - dist[a, b] - dist[c, d]
            if delta < -tol:
                tour[i + 1 : j + 1] = tour[i + 1 : j + 1][::-1].copy()
                b = tour[i + 1]
                moved = True
    return moved


@njit(cache=True)
def _or_opt_pass(dist: np.ndarray, locked: np.ndarray, tour: np.ndarray, tol: float) -> bool:
    """First-improvement Or-opt: move a chain of 1-3 consecutive nodes elsewhere in the cycle,
    possibly reversed (in place). Returns whether it moved."""
    n = tour.shape[0]
    moved = False
    for length in range(1, 4):
        if n < length + 3:
            break
        i = 0
        while i < n:
            p = tour[(i - 1) % n]
            s1 = tour[i]
            sl = tour[(i + length - 1) % n]
            q = tour[(i + length) % n]
            if locked[p, s1] or locked[sl, q]:
                i += 1
                continue
            gain = dist[p, s1] + dist[sl, q] - dist[p, q]
            best = -tol
            best_at = -1
            best_rev = False
            # Edges (u, v) of the cycle left once the chain is cut out, starting after q.
            for k in range(n - length - 1):
                u = tour[(i + length + k) % n]
                v = tour[(i + length + k + 1) % n]
                if locked[u, v]:
                    continue
                fwd = dist[u, s1] + dist[sl, v] - dist[u, v] - gain
                rev = dist[u, sl] + dist[s1, v] - dist[u, v] - gain
                if fwd < best:
                    best, best_at, best_rev = fwd, k, False
                if rev < best:
                    best, best_at, best_rev = rev, k, True
            if best_at < 0:
                i += 1
                continue
            chain = np.empty(length, dtype=tour.dtype)
            for t in range(length):
                chain[t] = tour[(i + t) % n]
            if best_rev:
                chain = chain[::-1].copy()
            rest = np.empty(n - length, dtype=tour.dtype)
            for t in range(n - length):
                rest[t] = tour[(i + length + t) % n]
            out = np.empty(n, dtype=tour.dtype)
            out[: best_at + 1] = rest[: best_at + 1]
            out[best_at + 1 : best_at + 1 + length] = chain
            out[best_at + 1 + length :] = rest[best_at + 1 :]
            tour[:] = out
            moved = True
            i += 1
    return moved


@njit(cache=True)
def improve_cycle(
    dist: np.ndarray,
    locked: np.ndarray,
    tour: np.ndarray,
    two_opt: bool,
    or_opt: bool,
    tol: float,
    max_passes: int,
) -> np.ndarray:
    """2-opt and/or Or-opt on the cycle ``tour`` until no move shortens it by more than ``tol``
    (or ``max_passes``); locked edges are never removed. Returns the new cycle."""
    out = tour.copy()
    for _ in range(max_passes):
        moved = False
        if two_opt and _two_opt_pass(dist, locked, out, tol):
            moved = True
        if or_opt and _or_opt_pass(dist, locked, out, tol):
            moved = True
        if not moved:
            break
    return out


@njit(cache=True)
def _cross(ox: float, oy: float, ux: float, uy: float, px: float, py: float) -> float:
    return ux * (py - oy) - uy * (px - ox)


@njit(cache=True)
def best_point(
    ax: float, ay: float, bx: float, by: float, verts: np.ndarray, s: int, e: int
) -> tuple[float, float, float]:
    """Point p of region verts[s:e] minimising |a - p| + |p - b|: (px, py, that sum).

    When segment ab meets the region any common point is optimal; otherwise the optimum lies on
    the boundary, and on each edge's line the sum is convex with its minimum where the line
    meets segment a-b (or a-b' with b reflected, when a and b lie on the same side), clamped to
    the edge."""
    xx, xy, _, _, d = segment_region_nearest(ax, ay, bx, by, verts, s, e)
    if d == 0.0:
        return xx, xy, np.hypot(ax - bx, ay - by)
    best = np.inf
    bpx = verts[s, 0]
    bpy = verts[s, 1]
    for i in range(s, e):
        j = i + 1 if i + 1 < e else s
        vx = verts[i, 0]
        vy = verts[i, 1]
        ux = verts[j, 0] - vx
        uy = verts[j, 1] - vy
        l2 = ux * ux + uy * uy
        if l2 == 0.0:
            qx, qy = vx, vy
        else:
            da = _cross(vx, vy, ux, uy, ax, ay)
            db = _cross(vx, vy, ux, uy, bx, by)
            cx, cy = bx, by
            if da * db > 0.0:  # same side: reflect b across the line
                tb = ((bx - vx) * ux + (by - vy) * uy) / l2
                cx = 2.0 * (vx + tb * ux) - bx
                cy = 2.0 * (vy + tb * uy) - by
                db = -db
            if da == db:
                t = ((ax - vx) * ux + (ay - vy) * uy) / l2
            else:
                lam = da / (da - db)
                hx = ax + lam * (cx - ax)
                hy = ay + lam * (cy - ay)
                t = ((hx - vx) * ux + (hy - vy) * uy) / l2
            t = min(1.0, max(0.0, t))
            qx = vx + t * ux
            qy = vy + t * uy
        c = np.hypot(ax - qx, ay - qy) + np.hypot(qx - bx, qy - by)
        if c < best:
            best, bpx, bpy = c, qx, qy
    return bpx, bpy, best


@njit(cache=True)
def best_insertion(
    path: np.ndarray,
    closed: bool,
    free_start: bool,
    free_end: bool,
    verts: np.ndarray,
    s: int,
    e: int,
    orient: float,
    eps: float,
) -> tuple[int, float, float, float]:
    """Cheapest insertion of region verts[s:e] into a path (M, 2), M >= 1: (pos, px, py, extra
    length), the new waypoint p (nudged inside) going before index ``pos`` (``pos == M``: at the
    end, i.e. on the closing edge of a loop). Open paths may also grow at a free end."""
    m = path.shape[0]
    best = np.inf
    bpos = -1
    bpx = 0.0
    bpy = 0.0
    n_gaps = m if closed else m - 1
    for g in range(n_gaps):
        a = g
        b = g + 1 if g + 1 < m else 0
        ax, ay, bx, by = path[a, 0], path[a, 1], path[b, 0], path[b, 1]
        px, py, _ = best_point(ax, ay, bx, by, verts, s, e)
        px, py = nudge_inside(px, py, verts, s, e, orient, eps)
        extra = np.hypot(ax - px, ay - py) + np.hypot(px - bx, py - by) - np.hypot(ax - bx, ay - by)
        if extra < best:
            best, bpos, bpx, bpy = extra, g + 1, px, py
    for end in range(2):
        if closed or (end == 0 and not free_start) or (end == 1 and not free_end):
            continue
        a = 0 if end == 0 else m - 1
        px, py, _ = region_nearest(path[a, 0], path[a, 1], verts, s, e)
        px, py = nudge_inside(px, py, verts, s, e, orient, eps)
        extra = np.hypot(path[a, 0] - px, path[a, 1] - py)
        if extra < best:
            best, bpos, bpx, bpy = extra, 0 if end == 0 else m, px, py
    return bpos, bpx, bpy, best


@njit(cache=True)
def best_insertions(
    path: np.ndarray,
    closed: bool,
    free_start: bool,
    free_end: bool,
    verts: np.ndarray,
    offsets: np.ndarray,
    orient: np.ndarray,
    regions: np.ndarray,
    eps: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``best_insertion`` for each region id in ``regions`` (K,): positions (K,), points (K, 2)
    and extra lengths (K,)."""
    k_n = regions.shape[0]
    pos = np.empty(k_n, dtype=np.int64)
    pts = np.empty((k_n, 2))
    extra = np.empty(k_n)
    for t in range(k_n):
        k = regions[t]
        pos[t], pts[t, 0], pts[t, 1], extra[t] = best_insertion(
            path, closed, free_start, free_end, verts, offsets[k], offsets[k + 1], orient[k], eps
        )
    return pos, pts, extra


@njit(cache=True)
def gap_insertions(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    two_sided: bool,
    verts: np.ndarray,
    offsets: np.ndarray,
    orient: np.ndarray,
    regions: np.ndarray,
    eps: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Insertion of each region id in ``regions`` (K,) into one gap: between a and b when
    ``two_sided``, else after a at a free end. Returns points (K, 2) (nudged inside) and extra
    lengths (K,)."""
    k_n = regions.shape[0]
    pts = np.empty((k_n, 2))
    extra = np.empty(k_n)
    for t in range(k_n):
        k = regions[t]
        s = offsets[k]
        e = offsets[k + 1]
        if two_sided:
            px, py, _ = best_point(ax, ay, bx, by, verts, s, e)
        else:
            px, py, _ = region_nearest(ax, ay, verts, s, e)
        px, py = nudge_inside(px, py, verts, s, e, orient[k], eps)
        pts[t, 0] = px
        pts[t, 1] = py
        extra[t] = np.hypot(ax - px, ay - py)
        if two_sided:
            extra[t] += np.hypot(px - bx, py - by) - np.hypot(ax - bx, ay - by)
    return pts, extra
