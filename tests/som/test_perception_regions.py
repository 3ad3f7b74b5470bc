import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from agents.som.perception.regions import (
    occlusion_angles,
    sector_polygon,
    viewing_range,
    viewing_window,
)
from tests.som.perception_scene import small_scene

TWO_PI = 2 * math.pi


def _brute_window(angles: np.ndarray, fraction: float) -> float:
    """Widest open arc between two occluded angles (or from one all the way round) holding
    fewer than ``fraction`` of the angles, by trying every pair of endpoints."""
    a = np.mod(angles, TWO_PI)
    best = 0.0
    for s in a:
        for e in a:
            width = (e - s) % TWO_PI or TWO_PI
            inside = np.sum(((a - s) % TWO_PI > 0) & ((a - s) % TWO_PI < width))
            if inside < fraction * len(a):
                best = max(best, width)
    return best


def test_window_is_the_gap_opposite_a_single_cluster():
    angles = np.linspace(-0.1, 0.1, 21)  # occluders straight ahead (+x)
    start, width = viewing_window(angles, 0.1)
    # 21 angles: fewer than 2.1 -> 2 may fall inside; the widest such window starts at the
    # third-from-last angle and wraps to the first one.
    assert start == pytest.approx(0.08)
    assert width == pytest.approx(TWO_PI - 0.18)
    lo, hi = viewing_range(angles, 0.1)
    assert hi - lo == pytest.approx(width / 3)
    mid = (lo + hi) / 2
    assert math.cos(mid) == pytest.approx(-1, abs=1e-3)  # look from behind: -x


def test_window_wraps_around_plus_minus_pi():
    # Occluders fill the front half (-pi/2, pi/2): the free window runs through +-pi.
    angles = np.linspace(-math.pi / 2, math.pi / 2, 101)
    start, width = viewing_window(angles, 0.1)
    lo, hi = viewing_range(angles, 0.1)
    assert width > math.pi  # the empty back half plus up to 10 angles of the front
    # Equally wide windows tie (the first wins), so the centre is pi to within the ten angles a
    # window may hold either side: 10 steps of pi / 100.
    centre = (lo + hi) / 2
    assert abs(centre - math.pi) <= 10 * math.pi / 100 / 2 + 1e-9
    assert lo < math.pi < hi  # the viewing range crosses the +-pi seam, unbroken
    # The same set given in [0, 2 pi) answers identically.
    assert viewing_window(np.mod(angles, TWO_PI), 0.1) == pytest.approx((start, width))


def test_window_edge_cases():
    assert viewing_window(np.array([]), 0.1) == (0.0, TWO_PI)
    start, width = viewing_window(np.array([1.0]), 0.1)
    assert (start, width) == pytest.approx((1.0, TWO_PI))  # all round from the one occluder
    # Two clusters: the wider gap wins, and up to 10 % of angles may lie inside it.
    angles = np.r_[np.zeros(45), np.full(45, 2.0), np.full(9, 4.0)]
    _, width = viewing_window(angles, 0.1)
    assert width == pytest.approx(TWO_PI - 2.0)  # from 2.0 round to 0, past the 9 at 4.0
    angles = np.r_[np.zeros(45), np.full(45, 2.0), np.full(10, 4.0)]  # 10 % is not < 10 %
    assert viewing_window(angles, 0.1)[1] == pytest.approx(TWO_PI - 4.0)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-math.pi, math.pi, allow_nan=False), min_size=1, max_size=40),
    st.sampled_from([0.05, 0.1, 0.25, 0.5]),
)
def test_window_matches_brute_force(values, fraction):
    angles = np.array(values)
    start, width = viewing_window(angles, fraction)
    assert width == pytest.approx(_brute_window(angles, fraction), abs=1e-9)
    a = np.mod(angles, TWO_PI)
    rel = (a - start) % TWO_PI
    assert np.sum((rel > 1e-12) & (rel < width - 1e-12)) < fraction * len(a)


def test_occlusion_angles_keep_only_shallow_vectors():
    rng = np.random.default_rng(0)
    part, others = rng.normal(size=(7, 3)), rng.normal(size=(9, 3))
    got = occlusion_angles(part, others, math.pi / 8)
    want = []
    for p in part:
        for q in others:
            d = q - p
            if abs(math.atan2(d[2], math.hypot(d[0], d[1]))) <= math.pi / 8:
                want.append(math.atan2(d[1], d[0]))
    np.testing.assert_allclose(np.sort(got), np.sort(want))


@pytest.mark.parametrize("lo,hi", [(0.3, 0.9), (2.5, 4.6), (-1.0, 1.0), (0.0, TWO_PI)])
def test_sector_polygon_is_a_simple_6_to_8_gon_between_the_ranges(lo, hi):
    poly = sector_polygon(np.array([3.0, -2.0]), lo, hi, 1.0, 4.0)
    assert 6 <= len(poly) <= 8
    assert Polygon(poly).is_valid and Polygon(poly).exterior.is_ccw
    r = np.hypot(poly[:, 0] - 3.0, poly[:, 1] + 2.0)
    assert np.all((r > 1.0 - 1e-9) & (r < 4.0 + 1e-9))
    ang = np.mod(np.arctan2(poly[:, 1] + 2.0, poly[:, 0] - 3.0) - lo, TWO_PI)
    assert np.all(ang <= (hi - lo) + 1e-9)
    with pytest.raises(ValueError, match="r_min < r_max"):
        sector_polygon(np.zeros(2), 0.0, 1.0, 4.0, 1.0)


def test_regions_hold_none_of_their_objects_occluding_points():
    """Every region is empty of its object's own points that the rule counts as occluders
    (within ±π/8 of horizontal from the part's centroid); a tree canopy above the sensor band
    may overhang a region, as [S]'s rule intends."""
    per = small_scene().perception
    seg = per.segmentation
    tan = math.tan(per.config.vertical_limit)
    for part in per.parts:
        pts = seg.points[seg.object_of == part.object]
        d = pts - part.centroid
        flat = np.abs(d[:, 2]) <= tan * np.hypot(d[:, 0], d[:, 1])
        inside = shapely.contains_xy(Polygon(part.polygon), pts[flat, 0], pts[flat, 1])
        assert not inside.any()
        assert 6 <= len(part.polygon) <= 8
        r = np.hypot(*(part.polygon - part.centroid[:2]).T)
        assert r.min() >= per.config.range_min - 1e-9 and r.max() <= per.config.range_max + 1e-9
