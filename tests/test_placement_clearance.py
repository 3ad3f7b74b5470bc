"""Inside-link and clearance tests of candidates against closed forms (a box) and a robot."""

from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from placement.clearance import distance_and_winding

HALF = np.array([0.1, 0.2, 0.05])


def box_distance(points: np.ndarray) -> np.ndarray:
    """Closed-form distance to the surface of the box [-HALF, HALF] (inside points too)."""
    q = np.abs(points) - HALF
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    return outside + np.abs(inside)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-0.4, 0.4)] * 3), min_size=1, max_size=20))
def test_distance_and_winding_match_the_box_closed_form(points) -> None:
    points = np.array(points, dtype=np.float64)
    box = trimesh.creation.box(extents=2 * HALF)
    triangles = np.ascontiguousarray(box.triangles, dtype=np.float64)
    distance, winding = distance_and_winding(points, triangles)
    np.testing.assert_allclose(distance, box_distance(points), atol=1e-12)
    inside = np.all(np.abs(points) < HALF - 1e-9, axis=1)
    outside = np.any(np.abs(points) > HALF + 1e-9, axis=1)
    np.testing.assert_allclose(winding[inside], 1.0, atol=1e-9)
    np.testing.assert_allclose(winding[outside], 0.0, atol=1e-9)


def test_winding_is_robust_to_a_missing_face() -> None:
    box = trimesh.creation.box(extents=2 * HALF)
    triangles = np.ascontiguousarray(box.triangles[2:], dtype=np.float64)  # one face open
    _, winding = distance_and_winding(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), triangles)
    assert winding[0] > 0.5 and abs(winding[1]) < 0.5
