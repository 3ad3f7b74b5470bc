"""The long-range sensor reveals exactly the points within range and line of sight: a
hand-built scene of two boxes against an analytic segment-box (slab) test."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from envs.team.sensing import LongRangeSensor

BOXES = [((3.0, -1.0, 0.0), (4.0, 1.0, 2.0)), ((-2.0, 4.0, 0.0), (2.0, 5.0, 0.5))]


def _segment_hits_box(a: np.ndarray, b: np.ndarray, lo, hi, stop: float) -> bool:
    """Does the segment a -> b, shortened by ``stop`` m at b, pass through the box?"""
    d = b - a
    length = np.linalg.norm(d)
    t_end = max(0.0, (length - stop) / length)
    t0, t1 = 0.0, t_end
    for k in range(3):
        if abs(d[k]) < 1e-15:
            if not lo[k] <= a[k] <= hi[k]:
                return False
            continue
        ta, tb = sorted(((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]))
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 > t1:
            return False
    return True


def test_reveals_exactly_points_in_range_and_sight():
    mesh = trimesh.util.concatenate(
        [trimesh.creation.box(bounds=np.array([lo, hi])) for lo, hi in BOXES]
    )
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-12, 12, (3000, 2)), rng.uniform(0, 3, 3000)])
    # Keep points off the box surfaces' tolerance band, so the reference needs no tolerance.
    inside = np.zeros(len(pts), dtype=bool)
    for lo, hi in BOXES:
        inside |= np.all((pts >= np.array(lo) - 0.15) & (pts <= np.array(hi) + 0.15), axis=1)
    pts = pts[~inside]
    sensor = LongRangeSensor(mesh, pts, max_range=10.0, height=1.0, tolerance=0.1)
    for pos in ([0.0, 0.0], [6.0, 2.0]):
        o = np.array([*pos, 1.0])
        expected = [
            k
            for k, p in enumerate(pts)
            if np.linalg.norm(p - o) <= 10.0
            and not any(_segment_hits_box(o, p, lo, hi, 0.1) for lo, hi in BOXES)
        ]
        got = sensor.visible(np.array(pos))
        assert got.tolist() == expected
        in_range = int(np.sum(np.linalg.norm(pts - o, axis=1) <= 10.0))
        assert 50 < len(expected) < in_range - 20  # both range and occlusion matter here
    sub = np.zeros(len(pts), dtype=bool)
    sub[::3] = True
    got = sensor.visible(np.array([0.0, 0.0]), sub)
    assert set(got) == set(sensor.visible(np.array([0.0, 0.0]))) & set(np.flatnonzero(sub))


def test_range_query_equals_scipys_kd_tree():
    """The cell grid returns exactly cKDTree.query_ball_point's points, sorted, from inside,
    at the edge of and far outside the cloud, with and without a candidate mask."""
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(0, 40, (20000, 2)), rng.uniform(0, 3, 20000)])
    sensor = LongRangeSensor(trimesh.Trimesh(), pts, max_range=7.5, height=1.0)
    tree = cKDTree(pts)
    among = rng.random(len(pts)) < 0.4
    fixed = [[20.0, 20.0], [0.0, 39.0], [-6.0, 10.0], [60.0, 60.0]]
    for pos in [*fixed, *rng.uniform(-5, 45, (20, 2))]:
        o = np.array([*pos, 1.0])
        ref = np.sort(np.asarray(tree.query_ball_point(o, 7.5), dtype=np.int64))
        assert np.array_equal(sensor.in_range(np.array(pos)), ref)
        assert np.array_equal(sensor.in_range(np.array(pos), among), ref[among[ref]])
        assert np.array_equal(sensor.visible(np.array(pos)), ref)  # no mesh: nothing occludes
    # A range far below the world's size coarsens the grid (bounded memory), same answers.
    small = LongRangeSensor(trimesh.Trimesh(), pts, max_range=1e-4, height=float(pts[5, 2]))
    assert small._grid.nx * small._grid.ny <= 2 * small._grid.MAX_CELLS
    got = small.in_range(pts[5, :2])
    assert 5 in got
    assert np.array_equal(got, np.flatnonzero(np.linalg.norm(pts - pts[5], axis=1) <= 1e-4))
