import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from uavdaa.geometry import point_in_polygon, polygon_is_simple, signed_distance

L_SHAPE = np.array([[-60, 30], [120, 30], [120, -200], [40, -200], [40, -90], [-60, -90]], float)


@given(st.floats(-300, 300), st.floats(-300, 300))
def test_signed_distance_matches_shapely(x, y):
    poly = shapely.Polygon(L_SHAPE)
    pt = shapely.Point(x, y)
    d = poly.exterior.distance(pt)
    expected = -d if poly.contains(pt) else d
    assert abs(signed_distance((x, y), L_SHAPE) - expected) < 1e-9


def test_broadcasting_and_orientation():
    pts = np.array([[[0.0, 0.0], [100.0, 0.0]], [[500.0, 500.0], [80.0, -150.0]]])
    d = signed_distance(pts, L_SHAPE)
    assert d.shape == (2, 2)
    assert np.allclose(d, signed_distance(pts, L_SHAPE[::-1]))
    assert point_in_polygon(pts, L_SHAPE).tolist() == [[True, True], [False, True]]


def test_simple_polygon_check():
    assert polygon_is_simple(L_SHAPE)
    assert not polygon_is_simple([[0, 0], [10, 10], [10, 0], [0, 10]])  # bow tie
    assert not polygon_is_simple([[0, 0], [10, 0], [10, 0], [0, 10]])  # repeated vertex
    assert not polygon_is_simple([[0, 0], [10, 0]])
