"""Self-occlusion-free viewpoint regions of object parts ([S] §6.1, Fig. 8).

For a part, every vector from one of its points to a point of the object's other parts is an
occlusion vector: seen from the direction it points in, the other part stands in front of this
one. Vectors steeper than the vertical limit (±π/8) are dropped, as they are unlikely to
occlude a sensor near the ground. The horizontal angles of the rest are the occluded angles; the
largest window of angles holding fewer than 10 % of them is found, its middle third is the viewing
angle, and the region is that angular sector between the sensing ranges (1-4 m) about the part's
centroid, as a polygon of 6-8 vertices. Angles are radians in the world frame (0 = +x,
counter-clockwise), coordinates metres.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "occluded_view",
    "occlusion_angles",
    "sector_polygon",
    "viewing_range",
    "viewing_window",
]

TWO_PI = 2.0 * math.pi


@njit(cache=True, nogil=True)
def _occlusion_angles(
    part: NDArray, others: NDArray, vertical_limit: float, wrapped: bool = False
) -> NDArray:
    """Occlusion angles in (-π, π], or with ``wrapped`` in [0, 2π) exactly as
    ``np.mod(angle, 2π)`` gives them (here in the loop: numpy's ``mod`` of a scan's 0.6 M
    angles took longer than sorting them).

    The shallow vectors are kept first and their angles taken after: the vertical test keeps
    about 40 % of the vectors in no predictable order, and without a branch on it the loop
    runs a quarter faster."""
    tan_limit = math.tan(vertical_limit)
    kept_x = np.empty(len(part) * len(others))
    kept_y = np.empty(len(part) * len(others))
    n = 0
    for i in range(len(part)):
        px, py, pz = part[i, 0], part[i, 1], part[i, 2]
        for j in range(len(others)):
            dx, dy, dz = others[j, 0] - px, others[j, 1] - py, others[j, 2] - pz
            horizontal = math.sqrt(dx * dx + dy * dy)
            kept_x[n], kept_y[n] = dx, dy  # overwritten unless kept
            n += (horizontal > 0.0) & (abs(dz) <= tan_limit * horizontal)
    out = np.empty(n)
    for k in range(n):
        angle = math.atan2(kept_y[k], kept_x[k])
        if wrapped:
            # np.mod for |angle| < 2π: fmod is the angle itself; a negative one gets + 2π,
            # and a zero of either sign is +0.
            angle = angle + TWO_PI if angle < 0.0 else (angle if angle != 0.0 else 0.0)
        out[k] = angle
    return out


def occlusion_angles(
    part: NDArray[np.float64], others: NDArray[np.float64], vertical_limit: float = math.pi / 8
) -> NDArray[np.float64]:
    """Horizontal angles (K,) in (-π, π] of the vectors from each point of ``part`` (n, 3) to
    each point of ``others`` (m, 3) whose vertical angle lies within ±``vertical_limit``."""
    p = np.ascontiguousarray(part, dtype=np.float64).reshape(-1, 3)
    o = np.ascontiguousarray(others, dtype=np.float64).reshape(-1, 3)
    return _occlusion_angles(p, o, float(vertical_limit))


def viewing_window(angles: NDArray[np.float64], fraction: float = 0.1) -> tuple[float, float]:
    """Largest open window of directions holding fewer than ``fraction`` of ``angles`` (K,):
    ``(start, width)`` in radians, the window running counter-clockwise from ``start``.

    With K angles sorted, a largest window holding m = ceil(fraction K) - 1 of them spans from
    one angle to the (m + 1)-th next, cyclically (so windows may cross ±π). No angles: the whole
    circle ``(0, 2π)``. Ties go to the window starting at the smallest angle.
    """
    return _sorted_window(
        np.sort(np.mod(np.asarray(angles, dtype=np.float64).ravel(), TWO_PI)), fraction
    )


def _sorted_window(a: NDArray[np.float64], fraction: float) -> tuple[float, float]:
    """:func:`viewing_window` of angles already in [0, 2π) and sorted."""
    n = len(a)
    if n == 0:
        return 0.0, TWO_PI
    m = math.ceil(fraction * n) - 1  # most angles a window may hold
    if m + 1 >= n:  # the window may hold all but one angle: start just after it, all the way round
        m = n - 1
    best, width = _widest(a, m)
    return float(a[best]), width


@njit(cache=True, nogil=True)
def _widest(a: NDArray, m: int) -> tuple[int, float]:
    """Index and width of the widest span from a sorted angle a[i] to a[i + m + 1] (cyclic,
    + 2π past the end); the first on ties."""
    n = len(a)
    best, best_w = 0, -np.inf
    for i in range(n):
        end = i + m + 1
        w = a[end - n] - a[i] + TWO_PI if end >= n else a[end] - a[i]
        if w > best_w:
            best, best_w = i, w
    return best, best_w


def viewing_range(angles: NDArray[np.float64], fraction: float = 0.1) -> tuple[float, float]:
    """The middle third ``(lo, hi)`` (radians, lo in [0, 2π), hi = lo + width / 3) of
    :func:`viewing_window`."""
    return _middle_third(*viewing_window(angles, fraction))


def _middle_third(start: float, width: float) -> tuple[float, float]:
    lo = (start + width / 3.0) % TWO_PI
    return lo, lo + width / 3.0


def occluded_view(
    part: NDArray[np.float64],
    others: NDArray[np.float64],
    vertical_limit: float = math.pi / 8,
    fraction: float = 0.1,
) -> tuple[float, float] | None:
    """:func:`viewing_range` of the :func:`occlusion_angles` of ``part`` (n, 3) and ``others``
    (m, 3), or None when no occlusion vector is left; the same numbers, with the angles wrapped
    while they are computed."""
    p = np.ascontiguousarray(part, dtype=np.float64).reshape(-1, 3)
    o = np.ascontiguousarray(others, dtype=np.float64).reshape(-1, 3)
    angles = _occlusion_angles(p, o, float(vertical_limit), True)
    if len(angles) == 0:
        return None
    angles.sort()
    return _middle_third(*_sorted_window(angles, fraction))


def sector_polygon(
    centre: NDArray[np.float64], lo: float, hi: float, r_min: float, r_max: float
) -> NDArray[np.float64]:
    """Polygon (V, 2), V in 6..8, counter-clockwise, approximating the annular sector of
    directions [lo, hi] (radians, hi > lo, hi - lo <= 2π) and ranges [r_min, r_max] about
    ``centre`` (2,). Vertices lie on the arcs: 4 on the outer and 2 on the inner arc for sectors
    up to 60°, 5 and 3 beyond; with r_min = 0 the inner arc is the centre itself."""
    span = hi - lo
    if not 0 < span <= TWO_PI + 1e-12:
        raise ValueError(f"sector needs 0 < hi - lo <= 2π, got {span}")
    if not 0 <= r_min < r_max:
        raise ValueError(f"sector needs 0 <= r_min < r_max, got {r_min}, {r_max}")
    if span > TWO_PI - 1e-9:  # a full ring is not a simple polygon: keep a sliver open
        hi = lo + TWO_PI - 1e-3
    n_out, n_in = (4, 2) if span <= math.pi / 3 else (5, 3)
    c = np.asarray(centre, dtype=np.float64)
    return _sector(
        float(c[0]), float(c[1]), float(lo), float(hi), float(r_min), float(r_max), n_out, n_in
    )


@njit(cache=True, nogil=True)
def _linspace_at(start: float, stop: float, num: int, i: int) -> float:
    """``np.linspace(start, stop, num)[i]`` (num >= 2), computed as numpy does."""
    if i == num - 1:
        return stop
    step = (stop - start) / (num - 1)
    if step == 0:  # numpy's path for denormal steps
        return i / (num - 1) * (stop - start) + start
    return i * step + start


@njit(cache=True, nogil=True)
def _sector(
    cx: float, cy: float, lo: float, hi: float, r_min: float, r_max: float, n_out: int, n_in: int
) -> NDArray:
    """The vertices of :func:`sector_polygon`: ``n_out`` on the outer arc from lo to hi, then
    ``n_in`` on the inner one back (the centre alone when r_min is 0), as numpy's
    ``linspace``, ``cos`` and ``sin`` gave them (a compiled loop: numpy's calls on 4-element
    arrays took 60 µs a polygon)."""
    inner = 1 if r_min == 0 else n_in
    out = np.empty((n_out + inner, 2))
    for i in range(n_out):
        a = _linspace_at(lo, hi, n_out, i)
        out[i, 0] = cx + r_max * math.cos(a)
        out[i, 1] = cy + r_max * math.sin(a)
    for i in range(inner):
        if r_min == 0:
            out[n_out, 0], out[n_out, 1] = cx, cy
        else:
            a = _linspace_at(hi, lo, n_in, i)
            out[n_out + i, 0] = cx + r_min * math.cos(a)
            out[n_out + i, 1] = cy + r_min * math.sin(a)
    return out
