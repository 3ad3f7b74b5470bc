"""Voxel traversal against a brute-force reference (dense sampling along the segment)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from envs.voxel_walk import traverse_segment

# Binary-exact geometry, so segments through voxel corners and along faces are exactly that.
RESOLUTION = 0.25
GRID_ORIGIN = np.array([-1.0, -0.5, -0.75])
SHAPE = np.array([7, 5, 6], dtype=np.int64)
N_SAMPLES = 20_000


def _traverse(start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, bool]:
    buf = np.empty(int(SHAPE.sum()) + 3, dtype=np.int64)
    count, end_inside = traverse_segment(start, end, GRID_ORIGIN, RESOLUTION, SHAPE, buf)
    flat = buf[:count]
    return np.stack(np.unravel_index(flat, tuple(SHAPE)), axis=1), end_inside


def _keys(points: np.ndarray) -> np.ndarray:
    """Voxel indices by the grid's key rule, floor(p / δ) − origin key: a point's voxel does
    not depend on where the grid starts ((p − origin) / δ would round e.g. −1e-150 up to 0)."""
    return (np.floor(points / RESOLUTION) - np.round(GRID_ORIGIN / RESOLUTION)).astype(np.int64)


def _sampled_voxels(start: np.ndarray, end: np.ndarray) -> set[tuple[int, int, int]]:
    t = np.linspace(0.0, 1.0, N_SAMPLES)[:, None]
    # Measured from the nearer end, so both ends (and a zero-length segment) are exact, unlike
    # start + t * (end - start), which can round past ``end`` at t = 1.
    pts = np.where(t < 0.5, start + t * (end - start), end - (1.0 - t) * (end - start))
    idx = _keys(pts)
    inside = np.all((idx >= 0) & (idx < SHAPE), axis=1)
    return {tuple(v) for v in idx[inside]}


def _segment_touches_voxel(
    start: np.ndarray, end: np.ndarray, voxel: np.ndarray, margin: float = 1e-9
) -> bool:
    """Slab test of the segment against the voxel's closed box grown by ``margin`` (m) on every
    side (shrunk for a negative margin)."""
    lo = GRID_ORIGIN + voxel * RESOLUTION - margin
    hi = lo + RESOLUTION + 2 * margin
    t0, t1 = 0.0, 1.0
    d = end - start
    for a in range(3):
        if d[a] == 0.0:
            if not lo[a] <= start[a] <= hi[a]:
                return False
            continue
        ta, tb = sorted(((lo[a] - start[a]) / d[a], (hi[a] - start[a]) / d[a]))
        t0, t1 = max(t0, ta), min(t1, tb)
    return t0 <= t1


# Coordinates on a quarter-voxel lattice hit faces, edges and corners exactly; the rest are
# generic. The range extends past the grid on every side so segments leave and enter it.
lattice = st.integers(-16, 40).map(lambda k: k * RESOLUTION / 4)
generic = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
coordinate = st.one_of(lattice, generic)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def _check(start: np.ndarray, end: np.ndarray) -> None:
    voxels, end_inside = _traverse(start, end)
    as_set = {tuple(v) for v in voxels}
    assert len(as_set) == len(voxels), "a voxel was visited twice"
    if len(voxels) > 1:
        steps = np.abs(np.diff(voxels, axis=0)).sum(axis=1)
        assert np.all(steps == 1), "consecutive voxels must share a face"
    # A sample within rounding of a face can land in the voxel beyond it, so a sampled voxel
    # must be visited when the segment also crosses its box shrunk by 1 nm.
    missing = {
        v
        for v in _sampled_voxels(start, end) - as_set
        if _segment_touches_voxel(start, end, np.array(v), margin=-1e-9)
    }
    assert not missing, f"traversal skipped voxels the segment passes through: {missing}"
    for v in voxels:
        assert _segment_touches_voxel(start, end, v), f"voxel {v} is not on the segment"
    end_voxel = _keys(end)
    expected_inside = bool(np.all((end_voxel >= 0) & (end_voxel < SHAPE)))
    assert end_inside == expected_inside
    if end_inside:
        assert tuple(voxels[-1]) == tuple(end_voxel)


@settings(max_examples=400, deadline=None)
@given(start=point, end=point)
# Clipped start, unclipped end on a voxel face: start + 1.0 * (end - start) rounds below it.
@example(start=np.array([0.0, 0.0, -0.99999]), end=np.array([0.0, 0.0, 0.25]))
# An end a rounding error below a voxel face, reached from outside the grid.
@example(start=np.array([-3.0, 0.0, 0.0]), end=np.array([-2.220446049250313e-16, 0.0, 0.0]))
# A start on a face and an end a rounding error beyond it: samples near the start round back.
@example(start=np.array([0.0, 0.0, 0.0]), end=np.array([0.0, 1.0625, -2.220446049250313e-16]))
def test_traversal_matches_dense_sampling(start: np.ndarray, end: np.ndarray) -> None:
    _check(start, end)


@settings(max_examples=200, deadline=None)
@given(start=point, axis=st.integers(0, 2), length=st.floats(-4.0, 4.0))
def test_axis_aligned_segments(start: np.ndarray, axis: int, length: float) -> None:
    end = start.copy()
    end[axis] += length
    _check(start, end)


def test_segment_through_voxel_corners() -> None:
    # Diagonal through the exact corners of the lattice, inside and across the grid.
    start = GRID_ORIGIN + 0.0
    end = GRID_ORIGIN + 4 * RESOLUTION
    _check(start, end)
    voxels, _ = _traverse(start + 0.5 * RESOLUTION, end + 0.5 * RESOLUTION)
    assert tuple(voxels[0]) == (0, 0, 0) and tuple(voxels[-1]) == (4, 4, 4)


def test_segment_missing_the_grid_visits_nothing() -> None:
    voxels, end_inside = _traverse(np.array([5.0, 5.0, 5.0]), np.array([6.0, 5.0, 5.0]))
    assert len(voxels) == 0 and not end_inside


def test_segment_entering_from_outside_starts_on_the_boundary() -> None:
    start = np.array([-3.0, 0.1, 0.1])
    end = np.array([0.1, 0.1, 0.1])
    voxels, end_inside = _traverse(start, end)
    assert end_inside
    assert voxels[0][0] == 0
    assert len(voxels) == int(np.floor((0.1 - GRID_ORIGIN[0]) / RESOLUTION)) + 1
