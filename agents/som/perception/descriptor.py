"""An ESF-like global shape descriptor (after Wohlkinger and Vincze's ensemble of shape
functions) of a point cloud.

Random point triples give three shape functions: D2 (the distance of a pair), A3 (the angle at
the third point between the other two) and D3 (the square root of the triangle's area). Each
connecting line is classified against a voxel occupancy grid of the cloud: *on* when every grid
cell along it is occupied, *off* when none is, *mixed* otherwise; D2 and A3 take the class of
their line (for A3, the line opposite the angle), D3 *on*/*off* when all three edges are, else
*mixed*. A tenth histogram holds the occupied fraction of each D2 line. The descriptor is the ten
histograms of ``bins`` bins concatenated, (10 bins,), each shape function normalised to sum 1.

Unlike ESF, distances are binned in metres up to ``max_distance`` (larger ones fall in the last
bin) rather than scaled to the cloud, because object parts of very different sizes should look
different. The grid lives in a frame fixed by the cloud itself (centroid, principal horizontal
axis, its direction set by the third moment), and the triples are indices drawn from ``seed``, so
the descriptor does not change when the cloud is translated or turned about the vertical.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["N_HISTOGRAMS", "canonical_frame", "esf_descriptor", "seeded_indices"]

N_HISTOGRAMS = 10


def canonical_frame(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """``points`` (n, 3) moved to their centroid and turned about z so that the principal
    horizontal axis is x, pointing the way the cloud's third moment along it is >= 0.

    The centring and turning loops are compiled; the sums of squares (BLAS), the angle and the
    third moment stay numpy's calls, whose roundings a loop would not reproduce."""
    p = _centred(np.ascontiguousarray(points, dtype=np.float64))
    x, y = p[:, 0], p[:, 1]
    sxx, syy, sxy = float(x @ x), float(y @ y), float(x @ y)
    theta = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # major axis of the 2 x 2 scatter matrix
    out = _turned(p, float(np.cos(theta)), float(np.sin(theta)))
    if float(np.sum(out[:, 0] ** 3)) < 0:  # turn half a turn (a rotation, never a mirror)
        out[:, :2] *= -1.0
    return out


@njit(cache=True, nogil=True)
def _centred(points: NDArray) -> NDArray:
    """``points - points.mean(axis=0)``: numpy sums that axis point by point, as here."""
    total = np.zeros(3)
    for i in range(len(points)):
        for a in range(3):
            total[a] += points[i, a]
    mean = total / len(points)
    out = np.empty_like(points)
    for i in range(len(points)):
        for a in range(3):
            out[i, a] = points[i, a] - mean[a]
    return out


@njit(cache=True, nogil=True)
def _turned(p: NDArray, c: float, s: float) -> NDArray:
    """Columns (c x + s y, -s x + c y, z) of ``p`` (n, 3)."""
    out = np.empty_like(p)
    for i in range(len(p)):
        x, y = p[i, 0], p[i, 1]
        out[i, 0] = c * x + s * y
        out[i, 1] = -s * x + c * y
        out[i, 2] = p[i, 2]
    return out


@njit(cache=True, nogil=True)
def _line_occupancies(
    grid: NDArray, origin: NDArray, voxel: float, pts: NDArray, triples: NDArray
) -> NDArray:
    """Occupied fraction (3 T,) of the grid cells sampled along the lines i-j, j-k and k-i of
    each triple (i, j, k) of ``triples`` (T, 3), in that order.

    Every line's start, direction and sample count are found first, so that the walks read
    them rather than wait on each line's square root and division (a fifth faster)."""
    lines = 3 * len(triples)
    start = np.empty((lines, 3))
    delta = np.empty((lines, 3))
    steps = np.empty(lines, dtype=np.int64)
    for t in range(len(triples)):
        for e in range(3):
            i, j, line = triples[t, e], triples[t, (e + 1) % 3], 3 * t + e
            for a in range(3):
                start[line, a] = pts[i, a] - origin[a]
                delta[line, a] = pts[j, a] - pts[i, a]
    for line in range(lines):
        dx, dy, dz = delta[line, 0], delta[line, 1], delta[line, 2]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        steps[line] = max(2, int(math.ceil(length / voxel)) + 1)
    nx, ny, nz = grid.shape
    fraction = np.empty(lines)
    for line in range(lines):
        ax, ay, az = start[line, 0], start[line, 1], start[line, 2]
        dx, dy, dz = delta[line, 0], delta[line, 1], delta[line, 2]
        n = steps[line]
        hit = 0
        for s in range(n):
            t = s / (n - 1)
            x = int(math.floor((ax + t * dx) / voxel))
            y = int(math.floor((ay + t * dy) / voxel))
            z = int(math.floor((az + t * dz) / voxel))
            if 0 <= x < nx and 0 <= y < ny and 0 <= z < nz and grid[x, y, z]:
                hit += 1
        fraction[line] = hit / n
    return fraction


@njit(cache=True, nogil=True)
def _line_class(fraction: float) -> int:
    if fraction >= 1.0:
        return 0  # on
    if fraction <= 0.0:
        return 1  # off
    return 2  # mixed


@njit(cache=True, nogil=True)
def _bin(value: float, top: float, bins: int) -> int:
    return min(bins - 1, max(0, int(value / top * bins)))


@njit(cache=True, nogil=True)
def _esf(
    pts: NDArray,
    triples: NDArray,
    grid: NDArray,
    origin: NDArray,
    voxel: float,
    max_distance: float,
    bins: int,
) -> NDArray:
    h = np.zeros((N_HISTOGRAMS, bins))
    max_area = math.sqrt(math.sqrt(3.0) / 4.0) * max_distance  # equilateral triangle of max side
    occupied = _line_occupancies(grid, origin, voxel, pts, triples)
    for t in range(len(triples)):
        i, j, k = triples[t, 0], triples[t, 1], triples[t, 2]
        f_ab = occupied[3 * t]
        cls_ab = _line_class(f_ab)
        cls_bc = _line_class(occupied[3 * t + 1])
        cls_ca = _line_class(occupied[3 * t + 2])
        abx, aby, abz = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1], pts[j, 2] - pts[i, 2]
        acx, acy, acz = pts[k, 0] - pts[i, 0], pts[k, 1] - pts[i, 1], pts[k, 2] - pts[i, 2]
        h[cls_ab, _bin(math.sqrt(abx * abx + aby * aby + abz * abz), max_distance, bins)] += 1.0
        h[3, _bin(f_ab, 1.0 + 1e-9, bins)] += 1.0
        # angle at k between k->i and k->j
        ux, uy, uz = -acx, -acy, -acz
        vx, vy, vz = abx - acx, aby - acy, abz - acz
        nu = math.sqrt(ux * ux + uy * uy + uz * uz)
        nv = math.sqrt(vx * vx + vy * vy + vz * vz)
        if nu > 0 and nv > 0:
            cosang = min(1.0, max(-1.0, (ux * vx + uy * vy + uz * vz) / (nu * nv)))
            h[4 + cls_ab, _bin(math.acos(cosang), math.pi + 1e-9, bins)] += 1.0
        cx = aby * acz - abz * acy
        cy = abz * acx - abx * acz
        cz = abx * acy - aby * acx
        area = math.sqrt(0.5 * math.sqrt(cx * cx + cy * cy + cz * cz))
        d3 = cls_ab if cls_ab == cls_bc == cls_ca and cls_ab < 2 else 2
        h[7 + d3, _bin(area, max_area, bins)] += 1.0
    return h


def esf_descriptor(
    points: NDArray[np.float64],
    samples: int = 2000,
    bins: int = 32,
    max_distance: float = 3.0,
    voxel: float = 0.1,
    seed: int = 0,
) -> NDArray[np.float64]:
    """Descriptor (10 bins,) of a cloud (n, 3), n >= 3 (metres); see the module docstring.
    Histogram order: D2 on/off/mixed, D2 occupied fraction, A3 on/off/mixed, D3 on/off/mixed."""
    pts = canonical_frame(np.asarray(points, dtype=np.float64))
    if len(pts) < 3:
        raise ValueError(f"a descriptor needs at least 3 points, got {len(pts)}")
    pts = np.ascontiguousarray(pts)
    grid, origin = _occupancy(pts, voxel)
    triples = seeded_indices(len(pts), samples * 3, seed).reshape(samples, 3)
    h = _esf(pts, triples, grid, origin, voxel, max_distance, bins)
    _normalise_groups(h)
    return h.ravel()


@njit(cache=True, nogil=True)
def _occupancy(pts: NDArray, voxel: float) -> tuple[NDArray, NDArray]:
    """Occupancy grid (nx, ny, nz) of voxels of side ``voxel`` over ``pts`` (n, 3), and the
    grid's origin (3,): half a voxel below the points' minimum."""
    origin = np.empty(3)
    for a in range(3):
        origin[a] = pts[:, a].min() - voxel / 2
    cells = np.empty((len(pts), 3), dtype=np.int64)
    size = np.zeros(3, dtype=np.int64)
    for i in range(len(pts)):
        for a in range(3):
            cells[i, a] = int(math.floor((pts[i, a] - origin[a]) / voxel))
            size[a] = max(size[a], cells[i, a] + 1)
    grid = np.zeros((size[0], size[1], size[2]), dtype=np.bool_)
    for i in range(len(pts)):
        grid[cells[i, 0], cells[i, 1], cells[i, 2]] = True
    return grid, origin


@njit(cache=True, nogil=True)
def _normalise_groups(h: NDArray) -> None:
    """Each shape function's histograms (rows 0-2, 3, 4-6, 7-9 of ``h``) scaled in place to
    sum 1; the counts are integers, so the sums are exact in any order."""
    for lo, hi in ((0, 3), (3, 4), (4, 7), (7, 10)):
        total = h[lo:hi].sum()
        if total > 0:
            h[lo:hi] /= total


def seeded_indices(n: int, count: int, seed: int) -> NDArray[np.int64]:
    """``np.random.default_rng(seed).integers(n, size=count)`` for 1 <= n < 2^32, from one
    cached draw of the seed's raw 64-bit stream.

    Every part's triples come from the same seed, so they share that stream; only the bound
    differs. numpy maps the stream to integers by Lemire's multiply-and-reject on its 32-bit
    halves (low half first), redone here in a loop: ~13 µs a part instead of the 30-45 µs
    of creating and drawing from a new generator."""
    if not 1 <= n < 2**32:
        raise ValueError(f"seeded_indices needs 1 <= n < 2**32, got {n}")
    words = count // 2 + 64  # two draws a word; rejections are rare (< n / 2^32 a draw)
    while True:
        out = np.empty(count, dtype=np.int64)
        if _lemire(_raw_stream(seed, words), np.uint64(n), out):
            return out
        words *= 2


@functools.lru_cache(maxsize=4)
def _raw_stream(seed: int, words: int) -> NDArray[np.uint64]:
    """The first ``words`` raw outputs of ``default_rng(seed)``'s PCG64 (read-only)."""
    raw = np.random.default_rng(seed).bit_generator.random_raw(words)
    raw.flags.writeable = False
    return raw


@njit(cache=True, nogil=True)
def _lemire(raw: NDArray, n: np.uint64, out: NDArray) -> bool:
    """numpy's ``random_bounded_uint64_fill`` for a bound ``n`` (range n - 1 < 2^32 - 1) on
    the 32-bit halves of ``raw``; False when ``raw`` ran out."""
    low32 = np.uint64(0xFFFFFFFF)
    threshold = (np.uint64(2**32) - n) % n  # (UINT32_MAX - rng) % rng_excl
    half = 0
    for i in range(len(out)):
        while True:
            if half >= 2 * len(raw):
                return False
            word = raw[half >> 1]
            draw = word & low32 if half & 1 == 0 else word >> np.uint64(32)
            half += 1
            m = draw * n
            leftover = m & low32
            # numpy tests leftover < n first, then rejects while leftover < threshold.
            if leftover >= n or leftover >= threshold:
                break
        out[i] = np.int64(m >> np.uint64(32))
    return True
