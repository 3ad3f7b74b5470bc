"""The perception speed-ups change no result: the compiled k-means and window scan against the
plain numpy formulations they replaced, and the threaded per-object / per-part work against a
single thread on a generated scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

import agents.som.perception.pipeline as pipeline
import agents.som.perception.segmentation as segmentation
from agents.som.perception import PerceptionConfig, perceive
from agents.som.perception.descriptor import _occupancy
from agents.som.perception.regions import viewing_window
from agents.som.perception.segmentation import kmeans
from tests.som.perception_scene import small_scene


def _numpy_kmeans(points: np.ndarray, k: int, seed: int, iterations: int = 100) -> np.ndarray:
    """Greedy k-means++ and Lloyd written with numpy broadcasting, one pass to assign and one
    to sum, as before the compiled version."""
    n = len(points)
    if n <= k:
        return np.arange(n)
    rng = np.random.default_rng(seed)
    c = np.empty((k, 3))
    c[0] = points[rng.integers(n)]
    d2 = np.sum((points - c[0]) ** 2, axis=1)
    tries = 2 + int(np.log(k))
    for j in range(1, k):
        total = d2.sum()
        picks = rng.choice(n, size=tries, p=d2 / total) if total > 0 else rng.integers(n, size=1)
        options = np.minimum(d2[None], ((points[None] - points[picks][:, None]) ** 2).sum(axis=2))
        best = int(np.argmin(options.sum(axis=1)))
        c[j], d2 = points[picks[best]], options[best]
    labels = np.full(n, -1)
    for _ in range(iterations):
        d = ((points[:, None] - c[None]) ** 2).sum(axis=2)  # (n, k), x + y + z in order
        new = np.argmin(d, axis=1)  # first minimum, as the strict < of the loop
        if np.array_equal(new, labels):
            break
        labels = new
        worst = int(np.argmax(d[np.arange(n), labels]))  # first worst, as the strict >
        for j in range(k):
            sel = labels == j
            # Sequential sums in point order, as the loop accumulates.
            c[j] = (
                np.add.accumulate(points[sel], axis=0)[-1] / sel.sum()
                if sel.any()
                else (points[worst])
            )
    return labels


@pytest.mark.parametrize("seed", range(6))
def test_kmeans_equals_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    # Overlapping blobs so that Lloyd takes many iterations and labels move.
    pts = np.vstack([rng.normal(rng.uniform(-2, 2, 3), 1.0, size=(150, 3)) for _ in range(4)])
    np.testing.assert_array_equal(kmeans(pts, 5, seed), _numpy_kmeans(pts, 5, seed))


def test_kmeans_equals_the_numpy_formulation_on_scanned_objects():
    seg = small_scene().perception.segmentation
    for obj in range(seg.n_objects):
        pts = seg.points[seg.object_of == obj]
        np.testing.assert_array_equal(kmeans(pts, 5, obj), _numpy_kmeans(pts, 5, obj))


def _numpy_window(angles: np.ndarray, fraction: float) -> tuple[float, float]:
    a = np.sort(np.mod(angles, 2 * math.pi))
    n = len(a)
    m = min(math.ceil(fraction * n) - 1, n - 1)
    end = np.arange(n) + m + 1
    width = a[end % n] - a + 2 * math.pi * (end >= n)
    best = int(np.argmax(width))
    return float(a[best]), float(width[best])


@pytest.mark.parametrize("seed", range(20))
def test_window_scan_equals_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    # Rounded angles give exact ties, which must go to the same (first) window.
    angles = np.round(rng.uniform(-math.pi, math.pi, n), int(rng.integers(1, 4)))
    fraction = float(rng.choice([0.05, 0.1, 0.3, 1.0]))
    assert viewing_window(angles, fraction) == _numpy_window(angles, fraction)


def test_threads_do_not_change_the_perception(monkeypatch):
    small = small_scene()
    cfg = PerceptionConfig(seed=0)
    results = []
    for cores in (1, 3):
        monkeypatch.setattr(pipeline, "available_cores", lambda c=cores: c)
        monkeypatch.setattr(segmentation, "available_cores", lambda c=cores: c)
        results.append(perceive(small.cloud.points, cfg))
    one, three = results
    np.testing.assert_array_equal(one.segmentation.part_of, three.segmentation.part_of)
    assert len(one.parts) == len(three.parts) > 0
    for a, b in zip(one.parts, three.parts, strict=True):
        np.testing.assert_array_equal(a.polygon, b.polygon)
        np.testing.assert_array_equal(a.descriptor, b.descriptor)
        assert (a.view, a.raw_reward, a.reward) == (b.view, b.raw_reward, b.reward)


@pytest.mark.parametrize("seed", range(5))
def test_occupancy_grid_equals_the_numpy_formulation(seed):
    pts = np.random.default_rng(seed).normal(0.0, 0.4, size=(300, 3))
    grid, origin = _occupancy(pts, 0.1)
    ref_origin = pts.min(axis=0) - 0.05
    cells = np.floor((pts - ref_origin) / 0.1).astype(np.int64)
    ref = np.zeros(tuple(cells.max(axis=0) + 1), dtype=np.bool_)
    ref[cells[:, 0], cells[:, 1], cells[:, 2]] = True
    np.testing.assert_array_equal(origin, ref_origin)
    np.testing.assert_array_equal(grid, ref)
