"""Compiled geometry kernels checked against shapely."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.som import kernels, region_kernels
from agents.som.generator import EnvConfig, random_polygon
from agents.som.geometry import NumbaGeometry, Regions, ShapelyGeometry, make_backend

# Millimetre grid: shapely itself returns inf for segments shorter than ~1e-150.
coord = st.integers(-300_000, 300_000).map(lambda v: v / 1000)


@st.composite
def polygons(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    cfg = EnvConfig(
        min_vertices=3, max_vertices=9, radius_min=5, radius_max=draw(st.floats(5, 150))
    )
    poly = random_polygon(rng, rng.uniform(-100, 100, 2), cfg)
    return poly[::-1] if draw(st.booleans()) else poly  # both orientations


@settings(max_examples=150, deadline=None)
@given(polygons(), coord, coord)
def test_region_nearest_matches_shapely(poly, x, y):
    sp = shapely.Polygon(poly)
    qx, qy, d = region_kernels.region_nearest(x, y, poly, 0, poly.shape[0])
    assert np.isclose(d, sp.distance(shapely.Point(x, y)), atol=1e-7)
    assert sp.distance(shapely.Point(qx, qy)) <= 1e-7


@settings(max_examples=150, deadline=None)
@given(polygons(), coord, coord)
def test_point_in_polygon_matches_shapely(poly, x, y):
    sp = shapely.Polygon(poly)
    if sp.exterior.distance(shapely.Point(x, y)) > 1e-9:  # boundary points may go either way
        assert region_kernels.crossing_inside(x, y, poly, 0, poly.shape[0]) == sp.contains(
            shapely.Point(x, y)
        )


@settings(max_examples=150, deadline=None)
@given(polygons(), coord, coord, coord, coord)
def test_segment_region_nearest_matches_shapely(poly, ax, ay, bx, by):
    sp = shapely.Polygon(poly)
    seg = shapely.LineString([(ax, ay), (bx, by)])
    xx, xy, zx, zy, d = region_kernels.segment_region_nearest(
        ax, ay, bx, by, poly, 0, poly.shape[0]
    )
    assert np.isclose(d, seg.distance(sp), atol=1e-7)
    assert seg.distance(shapely.Point(xx, xy)) <= 1e-7  # x lies on the segment
    assert sp.distance(shapely.Point(zx, zy)) <= 1e-7  # z lies in the region
    assert np.isclose(np.hypot(xx - zx, xy - zy), d, atol=1e-7)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(polygons(), min_size=1, max_size=6),
    st.integers(0, 2**31),
    st.integers(1, 9),
    st.booleans(),
)
def test_backends_agree_on_winner_and_coverage(polys, seed, m, closed):
    regions = Regions.from_polygons(polys)
    fast, ref = NumbaGeometry(regions), ShapelyGeometry(regions)
    path = np.random.default_rng(seed).uniform(-300, 300, (m, 2))
    eps = 1e-3
    for k in range(len(polys)):
        a, b = fast.winner(path, closed, k, eps), ref.winner(path, closed, k, eps)
        assert a[:2] == b[:2]
        assert np.allclose(a[2:], b[2:], atol=1e-6)
        sp = shapely.Polygon(polys[k])
        assert sp.distance(shapely.Point(a[2], a[3])) <= 1e-9  # target inside the region
    assert np.array_equal(fast.coverage(path), ref.coverage(path))


def _thick_at(poly: np.ndarray, q: tuple[float, float], eps: float) -> bool:
    """Whether the region is at least eps thick at boundary point q, judged by shapely alone.

    Thick means no vertex lies within 2 eps of a non-incident edge (shapely's minimum clearance,
    which also bounds the edge lengths), and either q is a vertex (the bisector then stays inside
    for eps) or some point at depth >= eps lies within 1.2 eps of q. On an edge the latter holds
    at distance eps (along the inward normal); beside an acute corner, where that normal leaves
    through the neighbouring edge within eps, the nearest such point is more than sqrt(2) eps
    away, so those cases, in which the nudge may give up, count as thin.
    """
    sp = shapely.Polygon(poly)
    if not sp.minimum_clearance > 2 * eps:
        return False
    if np.min(np.hypot(*(poly - np.asarray(q)).T)) <= 1e-12:
        return True
    return sp.buffer(-eps).distance(shapely.Point(q)) <= 1.2 * eps


@settings(max_examples=150, deadline=None)
@given(polygons(), coord, coord)
def test_nudged_target_is_strictly_inside(poly, x, y):
    eps = 1e-3
    n = poly.shape[0]
    orient = Regions.from_polygons([poly]).orient[0]
    qx, qy, d = region_kernels.region_nearest(x, y, poly, 0, n)
    zx, zy = region_kernels.nudge_inside(qx, qy, poly, 0, n, orient, eps)
    sp = shapely.Polygon(poly)
    moved = np.hypot(zx - qx, zy - qy)
    if d == 0:  # already inside: deeper than eps it stays put, and it never leaves the region
        assert sp.distance(shapely.Point(zx, zy)) <= 1e-9
        return
    if _thick_at(poly, (qx, qy), eps):
        assert np.isclose(moved, eps) and sp.contains(shapely.Point(zx, zy))
    else:  # a region thinner than eps: the nudge may give up, but never moves outside
        assert moved == 0 or (np.isclose(moved, eps) and sp.contains(shapely.Point(zx, zy)))


def test_nudge_moves_points_projected_from_outside_strictly_inside():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    sp = shapely.Polygon(square)
    for x, y in ((5.0, -3.0), (13.0, 4.0), (-2.0, -2.0), (12.0, 15.0)):
        qx, qy, d = region_kernels.region_nearest(x, y, square, 0, 4)
        assert d > 0 and not sp.contains(shapely.Point(qx, qy))
        zx, zy = region_kernels.nudge_inside(qx, qy, square, 0, 4, 1.0, 1e-3)
        assert sp.contains(shapely.Point(zx, zy))
        assert np.isclose(np.hypot(zx - qx, zy - qy), 1e-3)


def test_regions_reject_zero_length_edges():
    with pytest.raises(ValueError, match="region 1 repeats a vertex"):
        Regions.from_polygons([np.eye(3, 2), np.array([[0, 0], [0, 0], [1, 0], [1, 1.0]])])


def test_nudge_moves_boundary_points_inward():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    for poly, orient in ((square, 1.0), (square[::-1].copy(), -1.0)):
        assert np.allclose(
            region_kernels.nudge_inside(5.0, 0.0, poly, 0, 4, orient, 0.1), (5.0, 0.1)
        )
        zx, zy = region_kernels.nudge_inside(0.0, 0.0, poly, 0, 4, orient, 0.1)  # a corner
        assert np.allclose((zx, zy), (0.1 / np.sqrt(2), 0.1 / np.sqrt(2)))


def test_point_regions_and_path_length():
    regions = Regions.from_polygons([np.array([[3.0, 4.0]])])
    geo = make_backend("numba", regions)
    is_edge, idx, zx, zy, *_ = geo.winner(np.array([[0.0, 0.0]]), False, 0, 0.1)
    assert (is_edge, idx, zx, zy) == (False, 0, 3.0, 4.0)
    sq = np.array([[0, 0], [3, 0], [3, 4]], dtype=float)
    assert kernels.path_length(sq, True) == 12.0 and kernels.path_length(sq, False) == 7.0
    assert kernels.path_length(sq[:2], True) == 6.0


def test_unknown_backend_is_an_error():
    with pytest.raises(ValueError, match="numba"):
        make_backend("cgal", Regions.from_polygons([np.zeros((1, 2))]))


def test_the_closing_edge_of_a_loop_can_win():
    """A closed path's edge from its last waypoint back to the first is an edge like the others:
    a region beside it is won there by both back ends; on the open path it is not an edge."""
    path = np.array([[0.0, 0.0], [100.0, 0.0], [50.0, 100.0]])
    square = np.array([[-30.0, 40.0], [-20.0, 40.0], [-20.0, 50.0], [-30.0, 50.0]])
    regions = Regions.from_polygons([square])
    for backend in (NumbaGeometry(regions), ShapelyGeometry(regions)):
        is_edge, index, *_ = backend.winner(path, True, 0, 1e-3)
        assert (is_edge, index) == (True, 2)  # the edge 2 -> 0
        is_edge, index, *_ = backend.winner(path, False, 0, 1e-3)
        assert (is_edge, index) != (True, 2)
