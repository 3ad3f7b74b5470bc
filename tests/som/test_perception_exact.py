"""The second round of perception speed-ups changes no number: each compiled loop against the
numpy / scipy formulation it replaced, compared bit for bit (``assert_array_equal``), on random
clouds built to hit the edge cases (exact zeros, ties, angles of ±π) and on a scanned scene."""

from __future__ import annotations

import math

import numpy as np
import pytest
import threadpoolctl
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

import agents.som.perception.pipeline as pipeline
from agents.som.perception import PerceptionConfig, part_rewards
from agents.som.perception.cloud_kernels import weighted_picks
from agents.som.perception.descriptor import (
    _esf,
    _line_occupancies,
    _occupancy,
    canonical_frame,
    seeded_indices,
)
from agents.som.perception.regions import (
    _occlusion_angles,
    occluded_view,
    occlusion_angles,
    sector_polygon,
    viewing_range,
)
from agents.som.perception.segmentation import (
    euclidean_clusters,
    kmeans,
    label_rows,
    voxel_downsample,
)
from tests.som.perception_scene import small_scene

TWO_PI = 2 * math.pi


@njit(cache=True)
def _walked_occupancy(grid, origin, voxel, pts, i, j):
    """One line's occupied fraction, set up and walked on its own, as before the batched walk."""
    ax, ay, az = pts[i, 0] - origin[0], pts[i, 1] - origin[1], pts[i, 2] - origin[2]
    dx, dy, dz = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1], pts[j, 2] - pts[i, 2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    steps = max(2, int(math.ceil(length / voxel)) + 1)
    nx, ny, nz = grid.shape
    hit = 0
    for s in range(steps):
        t = s / (steps - 1)
        x = int(math.floor((ax + t * dx) / voxel))
        y = int(math.floor((ay + t * dy) / voxel))
        z = int(math.floor((az + t * dz) / voxel))
        if 0 <= x < nx and 0 <= y < ny and 0 <= z < nz and grid[x, y, z]:
            hit += 1
    return hit / steps


@njit(cache=True)
def _branching_angles(part, others, vertical_limit):
    """Occlusion angles taken as each vector passes the vertical test, as before."""
    tan_limit = math.tan(vertical_limit)
    out = np.empty(len(part) * len(others))
    n = 0
    for i in range(len(part)):
        for j in range(len(others)):
            dx = others[j, 0] - part[i, 0]
            dy = others[j, 1] - part[i, 1]
            dz = others[j, 2] - part[i, 2]
            horizontal = math.sqrt(dx * dx + dy * dy)
            if horizontal > 0.0 and abs(dz) <= tan_limit * horizontal:
                out[n] = math.atan2(dy, dx)
                n += 1
    return out[:n]


def _scanned_parts() -> list[np.ndarray]:
    return [p.points for p in small_scene().perception.parts]


@pytest.mark.parametrize("seed", range(4))
def test_batched_line_walks_equal_the_line_by_line_walks(seed):
    rng = np.random.default_rng(seed)
    parts = _scanned_parts()
    cloud = canonical_frame(parts[seed % len(parts)])
    # Repeated points give zero-length lines (two samples, both on the point's cell).
    pts = np.ascontiguousarray(np.vstack([cloud, cloud[:3]]))
    grid, origin = _occupancy(pts, 0.1)
    triples = rng.integers(len(pts), size=(300, 3))
    triples[:5, 1] = triples[:5, 0]
    got = _line_occupancies(grid, origin, 0.1, pts, triples)
    for t, (i, j, k) in enumerate(triples):
        for e, (a, b) in enumerate(((i, j), (j, k), (k, i))):
            assert got[3 * t + e] == _walked_occupancy(grid, origin, 0.1, pts, a, b)
    classes = np.where(got >= 1.0, 0, np.where(got <= 0.0, 1, 2)).reshape(-1, 3)
    # Lines both on and partly off the shape, not a degenerate grid (never wholly off: both
    # ends are cloud points, in occupied cells).
    assert {0, 2} <= set(classes.ravel())
    # The histograms read each triple's lines in order: D2 takes line i-j, D3 all three.
    h = _esf(pts, triples, grid, origin, 0.1, 3.0, 32)
    np.testing.assert_array_equal(h[0:3].sum(axis=1), np.bincount(classes[:, 0], minlength=3))
    fraction_bins = np.minimum(31, (got[0::3] / (1.0 + 1e-9) * 32).astype(int))
    np.testing.assert_array_equal(h[3], np.bincount(fraction_bins, minlength=32))
    same = (classes == classes[:, :1]).all(axis=1) & (classes[:, 0] < 2)
    d3 = np.where(same, classes[:, 0], 2)
    np.testing.assert_array_equal(h[7:10].sum(axis=1), np.bincount(d3, minlength=3))


def _awkward_cloud(rng: np.random.Generator, n: int) -> np.ndarray:
    """Points on a coarse lattice: exact zeros in dx and dy, vectors straight along ±x (atan2
    of ±0 and ±π), and ties between angles."""
    return rng.integers(-3, 4, size=(n, 3)) * 0.25


@pytest.mark.parametrize("seed", range(6))
def test_wrapped_occlusion_angles_equal_numpys_mod(seed):
    rng = np.random.default_rng(seed)
    part, others = _awkward_cloud(rng, 20), _awkward_cloud(rng, 60)
    # From (0, +0, 0) to y = -0: dy = -0, so atan2 gives -0 (dx > 0) and -π (dx < 0).
    part[0] = 0.0
    others[:4] = [[1.0, -0.0, 0.0], [-1.0, -0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    plain = occlusion_angles(part, others, math.pi / 8)
    np.testing.assert_array_equal(plain, _branching_angles(part, others, math.pi / 8))
    assert np.any(plain == -math.pi) and np.any(plain == math.pi)
    assert np.any((plain == 0) & np.signbit(plain)) and np.any(plain < 0)
    wrapped = _occlusion_angles(part, others, math.pi / 8, True)
    np.testing.assert_array_equal(wrapped, np.mod(plain, TWO_PI))
    assert not np.any(np.signbit(wrapped))  # +0, as np.mod gives, never -0
    assert occluded_view(part, others, math.pi / 8, 0.1) == viewing_range(plain, 0.1)


def test_occlusion_angles_of_scanned_parts_equal_the_branching_loop():
    seg = small_scene().perception.segmentation
    for p in range(seg.n_parts):
        part = seg.points[seg.part_of == p][:64]
        others = seg.points[(seg.object_of == seg.part_object[p]) & (seg.part_of != p)][:256]
        got = occlusion_angles(part, others, math.pi / 8)
        np.testing.assert_array_equal(got, _branching_angles(part, others, math.pi / 8))


def test_occluded_view_is_none_without_occlusion_vectors():
    part = np.zeros((4, 3))
    others = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 5.0]])  # all steeper than π/8
    assert occluded_view(part, others, math.pi / 8, 0.1) is None


def _numpy_sector(centre, lo, hi, r_min, r_max):
    """sector_polygon's vertices as numpy's linspace, cos and sin gave them before."""
    span = hi - lo
    if span > TWO_PI - 1e-9:
        hi = lo + TWO_PI - 1e-3
    n_out, n_in = (4, 2) if span <= math.pi / 3 else (5, 3)
    outer, inner = np.linspace(lo, hi, n_out), np.linspace(hi, lo, n_in)
    c = np.asarray(centre, dtype=np.float64)[:2]
    ring = [c + r_max * np.stack([np.cos(outer), np.sin(outer)], axis=1)]
    ring.append(
        c[None] if r_min == 0 else c + r_min * np.stack([np.cos(inner), np.sin(inner)], axis=1)
    )
    return np.vstack(ring)


@pytest.mark.parametrize("seed", range(3))
def test_sector_polygons_equal_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    for _ in range(300):
        centre = rng.uniform(-20, 20, 2)
        lo = float(rng.uniform(0, TWO_PI))
        span = float(rng.choice([rng.uniform(1e-6, math.pi / 3), rng.uniform(1.1, TWO_PI)]))
        r_min = float(rng.choice([0.0, 1.0, rng.uniform(0, 2)]))
        got = sector_polygon(centre, lo, lo + span, r_min, 4.0)
        np.testing.assert_array_equal(got, _numpy_sector(centre, lo, lo + span, r_min, 4.0))
    full = sector_polygon(np.zeros(2), 1.0, 1.0 + TWO_PI, 1.0, 4.0)
    np.testing.assert_array_equal(full, _numpy_sector(np.zeros(2), 1.0, 1.0 + TWO_PI, 1.0, 4.0))


def _numpy_voxels(points, voxel):
    keys = np.floor(points / voxel).astype(np.int64)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    centroids = (
        np.stack([np.bincount(inverse, weights=points[:, k]) for k in range(3)], axis=1)
        / counts[:, None]
    )
    return centroids, counts, inverse


@pytest.mark.parametrize("seed", range(4))
def test_voxel_downsample_equals_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    # Points exactly on voxel faces, negative coordinates and a long thin extent.
    pts = np.vstack(
        [rng.uniform([-30, -2, -1], [30, 2, 3], size=(4000, 3)), _awkward_cloud(rng, 500)]
    )
    for voxel in (0.05, 0.25):
        for got, ref in zip(voxel_downsample(pts, voxel), _numpy_voxels(pts, voxel), strict=True):
            np.testing.assert_array_equal(got, ref)
    seg = small_scene().perception.segmentation
    for got, ref in zip(
        voxel_downsample(seg.points, 0.125), _numpy_voxels(seg.points, 0.125), strict=True
    ):
        np.testing.assert_array_equal(got, ref)


def _kdtree_clusters(points, tolerance):
    """Components of the k-d tree's pairs, numbered by first appearance, as before."""
    pairs = cKDTree(points).query_pairs(tolerance, output_type="ndarray")
    n = len(points)
    _, labels = connected_components(
        coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)),
        directed=False,
    )
    _, first = np.unique(labels, return_index=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(np.argsort(first))] = np.arange(len(first))
    return rank[labels]


@pytest.mark.parametrize("seed", range(4))
def test_grid_clusters_equal_the_kdtree_clusters(seed):
    rng = np.random.default_rng(seed)
    blobs = [rng.normal(rng.uniform(-8, 8, 3), rng.uniform(0.1, 0.6), (150, 3)) for _ in range(8)]
    pts = np.vstack([*blobs, rng.uniform(-10, 10, (200, 3))])
    for tolerance in (0.3, 0.5, 1.5):
        labels = euclidean_clusters(pts, tolerance)
        np.testing.assert_array_equal(labels, _kdtree_clusters(pts, tolerance))
        assert 1 < labels.max() + 1 < len(pts)  # neither one cluster nor all singletons
    seg = small_scene().perception.segmentation
    coarse = voxel_downsample(seg.points, 0.125)[0]
    np.testing.assert_array_equal(euclidean_clusters(coarse, 0.5), _kdtree_clusters(coarse, 0.5))


def test_label_rows_equal_flatnonzero():
    labels = np.random.default_rng(0).integers(-1, 7, size=500)
    labels[labels == 4] = 5  # an empty label
    rows = label_rows(labels, 8)
    for i in range(8):
        np.testing.assert_array_equal(rows[i], np.flatnonzero(labels == i))


@pytest.mark.parametrize("n", [1, 2, 3, 53, 952, 65_537, 2**31 + 11, 3_000_000_000, 2**32 - 1])
def test_seeded_indices_equal_numpys_integers(n):
    # The large bounds reject often (up to a third of the draws), running past the first
    # cached words of the stream.
    for seed in (0, 7):
        np.testing.assert_array_equal(
            seeded_indices(n, 6000, seed), np.random.default_rng(seed).integers(n, size=6000)
        )
    with pytest.raises(ValueError, match="n < 2"):
        seeded_indices(2**32, 10, 0)


@pytest.mark.parametrize("seed", range(4))
def test_weighted_picks_equal_numpys_choice(seed):
    rng = np.random.default_rng(seed)
    weights = rng.uniform(0, 5, 3000) ** 4  # skewed, as squared distances to a seed are
    weights[rng.integers(3000, size=300)] = 0.0  # points on a seed are never picked
    total = weights.sum()
    want = np.random.default_rng(seed).choice(3000, size=5, p=weights / total)
    got = weighted_picks(weights, total, np.random.default_rng(seed).random(5))
    np.testing.assert_array_equal(got, want)


def test_kmeans_restarts_on_coincident_points():
    """All points equal: the seeding's total weight is 0 and it draws uniformly instead."""
    labels = kmeans(np.ones((12, 3)), 3, seed=0)
    assert labels.shape == (12,) and set(labels) <= {0, 1, 2}


def _numpy_canonical_frame(points):
    p = np.asarray(points, dtype=np.float64) - np.mean(points, axis=0)
    x, y = p[:, 0], p[:, 1]
    sxx, syy, sxy = float(x @ x), float(y @ y), float(x @ y)
    theta = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)
    c, s = np.cos(theta), np.sin(theta)
    u, v = c * x + s * y, -s * x + c * y
    flipped = float(np.sum(u**3)) < 0
    if flipped:
        u, v = -u, -v
    return np.column_stack([u, v, p[:, 2]]), flipped


@pytest.mark.parametrize("seed", range(4))
def test_canonical_frame_equals_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    flips = 0
    for _ in range(200):
        n = int(rng.integers(3, 600))
        pts = rng.normal(rng.uniform(-30, 30, 3), rng.uniform(0.05, 2, 3), (n, 3)) ** [1, 3, 1]
        want, flipped = _numpy_canonical_frame(pts)
        np.testing.assert_array_equal(canonical_frame(pts), want)
        flips += flipped
    assert 0 < flips < 200  # the half-turn branch is taken, and not always
    for part in _scanned_parts():
        np.testing.assert_array_equal(canonical_frame(part), _numpy_canonical_frame(part)[0])


def test_blas_runs_single_threaded_inside_perceive(monkeypatch):
    """The thread pools are found once and limited on every call, as threadpool_limits did."""
    seen = []

    def spy(*args, **kwargs):
        pools = threadpoolctl.threadpool_info()
        seen.append({p["num_threads"] for p in pools if p["user_api"] == "blas"})
        return part_rewards(*args, **kwargs)

    cloud = small_scene().cloud.points
    monkeypatch.setattr(pipeline, "part_rewards", spy)
    for _ in range(2):
        pipeline.perceive(cloud[: len(cloud) // 4], PerceptionConfig())
    assert seen == [{1}, {1}]
