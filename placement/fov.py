"""Field-of-view tests over precomputed, unoccluded point lists (the placement hot path).

Points are stored per (configuration c, mount k) as vectors in the mount's base optical frame
(point minus optical centre), sorted by ``low``: the smallest in-plane angle psi = atan2(y, z)
the vector can take once the allowed yaw is undone. The sensor rotation is
R = R_y(yaw) R_x(pitch) R_z(roll) (see :func:`placement.symmetry.sensor_rotation`); pitch shifts
psi exactly, so for a given pitch only a window of the sorted list can fall inside the vertical
FOV, and the kernel binary-searches that window before testing each point exactly. Angles
live on a circle: the window is also searched shifted by 2 pi where it crosses +-pi (pitch
beyond 180 degrees minus half the vertical FOV). A roll other than zero turns the FOV rectangle
about the view axis, so it disables the windows (``low = -inf``): every point is tested.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

Bounds = tuple[tuple[float, float], ...]
_EPS = 1e-9


def angular_extent(vectors: NDArray[np.float64], bounds: Bounds) -> tuple[NDArray, NDArray]:
    """(M,) lowest and highest psi (rad) of base-frame ``vectors`` (M, 3) over the yaw bounds.

    Undoing yaw a gives z(a) = v_z cos a + v_x sin a (y unchanged); psi = atan2(y, z) is
    monotonic in z for fixed y, so its extremes come from the extremes of z(a) over the interval.
    z(a) = A cos(a - phase) peaks (+A) at a = phase and bottoms out (-A) at a = phase + pi (both
    modulo 2 pi); either is an extreme only where the yaw interval contains it, else the
    extremes are at the interval's ends. Since y does not change with yaw, psi never crosses
    +-pi, so [low, high] is an ordinary interval in [-pi, pi].
    """
    _, _, (yaw_low, yaw_high) = bounds
    amplitude = np.hypot(vectors[:, 0], vectors[:, 2])
    phase = np.arctan2(vectors[:, 0], vectors[:, 2])
    ends = np.stack([amplitude * np.cos(a - phase) for a in (yaw_low, yaw_high)])
    z_high = np.where(_in_yaw(phase, yaw_low, yaw_high), amplitude, ends.max(axis=0))
    z_low = np.where(_in_yaw(phase + np.pi, yaw_low, yaw_high), -amplitude, ends.min(axis=0))
    angles = np.stack([np.arctan2(vectors[:, 1], z) for z in (z_low, z_high)])
    return angles.min(axis=0), angles.max(axis=0)


def _in_yaw(angle: NDArray[np.float64], low: float, high: float) -> NDArray[np.bool_]:
    """Whether ``angle`` (rad) plus some multiple of 2 pi lies in [low, high] (rad)."""
    return np.mod(angle - low, 2 * np.pi) <= high - low


def reachable(
    vectors: NDArray[np.float64], bounds: Bounds, half_fov: tuple[float, float]
) -> NDArray[np.bool_]:
    """(M,) False only where no rotation within ``bounds`` can bring a vector into the FOV.

    Two necessary conditions: yaw moves a direction at most |yaw| off the image's y-z plane, and
    the in-plane angle psi (after undoing yaw) plus pitch must reach [-half_v, half_v] modulo
    2 pi. With a roll other than zero nothing is ruled out.
    """
    (roll_low, roll_high), (pitch_low, pitch_high), (yaw_low, yaw_high) = bounds
    if roll_low != 0.0 or roll_high != 0.0:
        return np.ones(len(vectors), dtype=bool)
    half_h, half_v = half_fov
    norm = np.linalg.norm(vectors, axis=1)
    off_plane = np.arcsin(np.clip(np.abs(vectors[:, 0]) / norm, 0.0, 1.0))
    lateral = off_plane <= half_h + max(abs(yaw_low), abs(yaw_high)) + _EPS
    low, high = angular_extent(vectors, bounds)
    # psi + pitch sweeps [low + pitch_low, high + pitch_high]; it must meet [-half_v, half_v]
    # or one of its copies 2 pi away (|psi| <= pi, |pitch| <= pi: no further copy is in reach).
    vertical = np.zeros(len(vectors), dtype=bool)
    for shift in (-2 * np.pi, 0.0, 2 * np.pi):
        vertical |= (high + pitch_high >= shift - half_v - _EPS) & (
            low + pitch_low <= shift + half_v + _EPS
        )
    return lateral & vertical


@njit(parallel=True, cache=True)
def fov_kernel(
    active: NDArray[np.bool_],
    rotation: NDArray[np.float64],
    pitch: NDArray[np.float64],
    start: NDArray[np.int64],
    vectors: NDArray[np.float64],
    point: NDArray[np.int32],
    low: NDArray[np.float64],
    width: NDArray[np.float64],
    n_points: int,
    tan_h: float,
    tan_v: float,
    half_v: float,
    depth_low: float,
    depth_high: float,
) -> NDArray[np.bool_]:
    """seen (N, C, n_points): is each point inside some active sensor's FOV and depth range?

    Args:
        active: (N, K) sensor flags per individual.
        rotation: (N, K, 3, 3) sensor rotation theta per individual (optical -> base optical).
        pitch: (N, K) the pitch angle of ``rotation``.
        start: (C, K + 1) row ranges of configuration c, mount k in the arrays below.
        vectors: (M, 3) unoccluded points in the mount's base optical frame, sorted by ``low``
            within each row.
        point: (M,) index of each point.
        low: (M,) lowest psi of each point (see :func:`angular_extent`); a row of -inf has no
            window: all its points are tested.
        width: (C, K) largest (high - low) in each row.
        depth_low, depth_high: exclusive lower and inclusive upper optical-axis limits.
    """
    n, k_count = active.shape
    c_count = start.shape[0]
    seen = np.zeros((n, c_count, n_points), dtype=np.bool_)
    for i in prange(n):
        for c in range(c_count):
            row = seen[i, c]
            for k in range(k_count):
                if not active[i, k]:
                    continue
                first, last = start[c, k], start[c, k + 1]
                if first == last:
                    continue
                r = rotation[i, k]
                if low[first] == -np.inf:  # no windows (roll not zero): test every point
                    _test_range(
                        row, r, vectors, point, first, last, tan_h, tan_v, depth_low, depth_high
                    )
                    continue
                # psi after undoing yaw must reach [-pitch - half_v, -pitch + half_v] modulo
                # 2 pi, so its lowest value must lie in [bottom, top] or a copy 2 pi away.
                top = -pitch[i, k] + half_v + 1e-9
                bottom = top - 2 * half_v - width[c, k] - 2e-9
                window = low[first:last]
                lo = first + np.searchsorted(window, bottom)
                hi = first + np.searchsorted(window, top, side="right")
                _test_range(row, r, vectors, point, lo, hi, tan_h, tan_v, depth_low, depth_high)
                # low lies in [-pi, pi]: a copy is in reach only where [bottom, top] crosses +-pi;
                # clip it against the main window so no point is tested twice.
                if top > np.pi:
                    hi2 = min(first + np.searchsorted(window, top - 2 * np.pi, side="right"), lo)
                    lo2 = first + np.searchsorted(window, bottom - 2 * np.pi)
                    _test_range(
                        row, r, vectors, point, lo2, hi2, tan_h, tan_v, depth_low, depth_high
                    )
                if bottom < -np.pi:
                    lo2 = max(first + np.searchsorted(window, bottom + 2 * np.pi), hi)
                    hi2 = first + np.searchsorted(window, top + 2 * np.pi, side="right")
                    _test_range(
                        row, r, vectors, point, lo2, hi2, tan_h, tan_v, depth_low, depth_high
                    )
    return seen


@njit(cache=True, inline="always")
def _test_range(
    row: NDArray[np.bool_],
    r: NDArray[np.float64],
    vectors: NDArray[np.float64],
    point: NDArray[np.int32],
    lo: int,
    hi: int,
    tan_h: float,
    tan_v: float,
    depth_low: float,
    depth_high: float,
) -> None:
    """Mark in ``row`` the points of ``vectors[lo:hi]`` inside the FOV of rotation ``r``."""
    r00, r10, r20 = r[0, 0], r[1, 0], r[2, 0]
    r01, r11, r21 = r[0, 1], r[1, 1], r[2, 1]
    r02, r12, r22 = r[0, 2], r[1, 2], r[2, 2]
    for m in range(lo, hi):
        vx, vy, vz = vectors[m, 0], vectors[m, 1], vectors[m, 2]
        z = r02 * vx + r12 * vy + r22 * vz
        x = r00 * vx + r10 * vy + r20 * vz
        y = r01 * vx + r11 * vy + r21 * vz
        if (z > depth_low) & (z <= depth_high) & (abs(x) <= tan_h * z) & (abs(y) <= tan_v * z):
            row[point[m]] = True


def pack_rows(
    rows: list[list[tuple[NDArray, NDArray]]],
    bounds: Bounds,
    half_fov: tuple[float, float],
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """Kernel arrays (start, vectors, point, low, width) from ``rows[c][k] = (vectors, index)``.

    Vectors no rotation within ``bounds`` can see are dropped; each row is sorted by ``low``.
    """
    free_roll = bounds[0] != (0.0, 0.0)
    packed_vectors, packed_index, packed_low = [], [], []
    width = np.zeros((len(rows), len(rows[0]) if rows else 0))
    counts = np.zeros(width.shape, dtype=np.int64)
    for c, per_mount in enumerate(rows):
        for k, (vectors, index) in enumerate(per_mount):
            keep = reachable(vectors, bounds, half_fov) if len(vectors) else np.zeros(0, bool)
            vectors, index = vectors[keep], index[keep]
            low, high = angular_extent(vectors, bounds)
            if free_roll:
                low = np.full(len(vectors), -np.inf)
            order = np.argsort(low, kind="stable")
            packed_vectors.append(vectors[order])
            packed_index.append(index[order])
            packed_low.append(low[order])
            width[c, k] = float(np.max(high - low)) if len(vectors) and not free_roll else 0.0
            counts[c, k] = len(vectors)
    flat = np.concatenate([[0], np.cumsum(counts.ravel())])
    start = np.empty((counts.shape[0], counts.shape[1] + 1), dtype=np.int64)
    start[:, :-1] = flat[:-1].reshape(counts.shape)
    start[:, -1] = flat[1:].reshape(counts.shape)[:, -1]
    return (
        start,
        np.ascontiguousarray(np.concatenate(packed_vectors).reshape(-1, 3)),
        np.concatenate(packed_index).astype(np.int32),
        np.concatenate(packed_low).astype(np.float64),
        width,
    )
