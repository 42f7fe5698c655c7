"""Blocked headings against a brute-force oracle: sample headings, fly straight lines."""
import math

import numpy as np
import pytest
import shapely
import shapely.ops
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from uavdaa.geometry import arc_contains
from uavdaa.guidance import blocked_headings

HEADINGS = np.linspace(-math.pi, math.pi, 1440, endpoint=False) + 1e-5


def oracle_polygon(p, verts, R0):
    poly = shapely.Polygon(verts)
    ends = np.stack([p[0] + 1e5 * np.cos(HEADINGS), p[1] + 1e5 * np.sin(HEADINGS)], axis=1)
    rays = shapely.linestrings([[[p[0], p[1]], list(e)] for e in ends])
    return shapely.distance(rays, poly) < R0


def oracle_intruder(p, q, v, V, Rp):
    r = np.asarray(q, float) - p
    w = np.stack([V * np.cos(HEADINGS), V * np.sin(HEADINGS)], axis=1)
    rel = np.asarray(v, float)[None, :] - w
    rel2 = np.einsum("ij,ij->i", rel, rel)
    t = np.where(rel2 > 0, np.clip(-(rel @ r) / np.where(rel2 > 0, rel2, 1), 0, None), 0)
    d = np.hypot(r[0] + rel[:, 0] * t, r[1] + rel[:, 1] * t)
    return d < Rp


def ours(arcs):
    return np.array([any(arc_contains(a, th) for a in arcs) for th in HEADINGS])


def near_ends(arcs, tol=2e-3):
    ends = [x for a in arcs for x in a]
    if not ends or arcs == [(-math.pi, math.pi)]:
        return np.zeros(len(HEADINGS), bool)
    d = np.min(np.abs(np.angle(np.exp(1j * (HEADINGS[:, None] - np.array(ends)[None, :])))), axis=1)
    return d < tol


@settings(max_examples=60)
@given(st.integers(0, 2**32 - 1))
def test_convex_polygon_band_is_exact(seed):
    rng = np.random.default_rng(seed)
    R0 = rng.uniform(10, 80)
    size = rng.uniform(20, 200)
    pts = rng.normal(size=(12, 2)) * size
    verts = pts[ConvexHull(pts).vertices]
    dist = rng.uniform(R0 + 5, R0 + 6 * size)
    ang = rng.uniform(-math.pi, math.pi)
    p = np.array([dist * math.cos(ang), dist * math.sin(ang)])
    if shapely.Polygon(verts).exterior.distance(shapely.Point(p)) < R0 + 1:
        return
    arcs = blocked_headings(p, 10.0, polygons=[verts], R0=R0)
    truth = oracle_polygon(p, verts, R0)
    mine = ours(arcs)
    skip = near_ends(arcs)
    assert np.array_equal(truth[~skip], mine[~skip])


CONCAVE = [
    np.array([[-60, 30], [120, 30], [120, -200], [40, -200], [40, -90], [-60, -90]], float),
    np.array([[-100, -250], [200, -250], [200, 250], [-100, 250], [-100, 170], [120, 170], [120, -170], [-100, -170]], float),
]


@settings(max_examples=60)
@given(st.integers(0, len(CONCAVE) - 1), st.floats(-600, 600), st.floats(-600, 600))
def test_concave_polygon_band_is_conservative(k, x, y):
    verts = CONCAVE[k]
    R0 = 50.0
    p = np.array([x, y])
    poly = shapely.Polygon(verts)
    if poly.contains(shapely.Point(p)):
        assert blocked_headings(p, 10.0, polygons=[verts], R0=R0) == [(-math.pi, math.pi)]
        return
    arcs = blocked_headings(p, 10.0, polygons=[verts], R0=R0)
    mine = ours(arcs)
    skip = near_ends(arcs)
    d = poly.exterior.distance(shapely.Point(p))
    if d < R0:
        # inside the buffer: every closing heading (towards the nearest point) is blocked
        q = shapely.ops.nearest_points(poly.exterior, shapely.Point(p))[0]
        beta = math.atan2(q.y - p[1], q.x - p[0])
        closing = np.cos(HEADINGS - beta) > 1e-3
        assert np.all(mine[closing & ~skip])
        return
    truth = oracle_polygon(p, verts, R0)
    # every heading that loses separation is in the set (conservative allowed, unsafe not)
    assert not np.any(truth[~skip] & ~mine[~skip])


@settings(max_examples=150)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.3, 0.8, 1.0, 1.5, 3.0]))
def test_intruder_band_is_exact_for_slower_and_faster_intruders(seed, speed_ratio):
    rng = np.random.default_rng(seed)
    V = 14.0
    R0 = 50.0
    R = rng.uniform(60, 400)
    a = rng.uniform(-math.pi, math.pi)
    q = np.array([R * math.cos(a), R * math.sin(a)])
    h = rng.uniform(-math.pi, math.pi)
    v = speed_ratio * V * np.array([math.cos(h), math.sin(h)])
    p = np.zeros(2)
    arcs = blocked_headings(p, V, intruders=[(q, v)], R0=R0, sigma=0.0)
    truth = oracle_intruder(p, q, v, V, R0)
    mine = ours(arcs)
    skip = near_ends(arcs)
    assert np.array_equal(truth[~skip], mine[~skip])
    assert len(arcs) <= (2 if speed_ratio > 1 else 1) or arcs == [(-math.pi, math.pi)]


def test_static_intruder_is_the_cone_of_eq5():
    arcs = blocked_headings((0, 0), 10.0, intruders=[((100.0, 0.0), (0.0, 0.0))], R0=50.0)
    assert arcs == [pytest.approx((-math.asin(0.5), math.asin(0.5)))]


def test_protected_radius_grows_the_band_with_sigma():
    kw = dict(intruders=[((200.0, 0.0), (-14.0, 0.0))], R0=50.0, heading=0.0)
    (s0, e0), = blocked_headings((0, 0), 14.0, sigma=0.0, **kw)
    (s1, e1), = blocked_headings((0, 0), 14.0, sigma=50.0, **kw)
    assert e1 - s1 > e0 - s0


def test_degenerate_inputs():
    # inside a polygon: everything blocked
    sq = [(-10, -10), (10, -10), (10, 10), (-10, 10)]
    assert blocked_headings((0, 0), 5.0, polygons=[sq]) == [(-math.pi, math.pi)]
    # intruder exactly at the own ship: everything blocked
    assert blocked_headings((0, 0), 5.0, intruders=[((0.0, 0.0), (1.0, 0.0))]) == [(-math.pi, math.pi)]
    # inside Rp, an intruder leaving at the own speed: the headings that do not open the range at
    # V (Rp - R) / Rp are blocked (recovery), here cos(theta) > 0.2
    (s, e), = blocked_headings((0, 0), 5.0, intruders=[((10.0, 0.0), (5.0, 0.0))])
    assert s == pytest.approx(-math.acos(0.2)) and e == pytest.approx(math.acos(0.2))
    # inside Rp, an intruder closing at the own speed: only flying straight away does not close
    assert blocked_headings((0, 0), 5.0, intruders=[((10.0, 0.0), (-5.0, 0.0))]) == [(-math.pi, math.pi)]
    assert blocked_headings((0, 0), 5.0) == []
    with pytest.raises(ValueError, match="speed"):
        blocked_headings((0, 0), -1.0)
    with pytest.raises(ValueError, match="position"):
        blocked_headings((float("nan"), 0), 1.0)
    with pytest.raises(ValueError, match=r"polygons\[0\]"):
        blocked_headings((0, 0), 1.0, polygons=[[(0, 0), (1, 1)]])
