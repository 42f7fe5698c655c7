import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavdaa.geometry import arc_component, arc_contains, arc_union, arcs_total_length, wrap_angle
from uavdaa.geometry.angles import wrap_scalar

angles = st.floats(-50.0, 50.0, allow_nan=False)


@given(angles)
def test_wrap_is_in_half_open_interval_and_congruent(a):
    w = wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)
    assert -math.pi <= wrap_scalar(a) < math.pi
    assert math.isclose(wrap_scalar(a), w, abs_tol=1e-12) or math.isclose(abs(wrap_scalar(a) - w), 2 * math.pi, abs_tol=1e-9)


def test_wrap_edges():
    assert wrap_angle(math.pi) == -math.pi
    assert wrap_angle(-math.pi) == -math.pi
    assert np.isnan(wrap_angle(float("nan")))
    assert wrap_angle(np.array([0.0, 2 * math.pi])).shape == (2,)


arc = st.tuples(st.floats(-math.pi, math.pi - 1e-9), st.floats(0.01, 2.5))


def _member(arcs_se, theta):
    return any(arc_contains(a, theta) for a in arcs_se)


@given(st.lists(arc, max_size=6))
def test_union_matches_pointwise_membership(raw):
    arcs = [(s, s + L) for s, L in raw]
    merged = arc_union(arcs)
    # disjoint, sorted, ends in [-pi, pi)
    assert merged == sorted(merged)
    for s, e in merged:
        assert -math.pi <= s <= math.pi and -math.pi <= e <= math.pi
    grid = np.linspace(-math.pi, math.pi, 721, endpoint=False) + 1e-4
    ends = [x for a in arcs for x in a]
    for th in grid:
        if any(abs(wrap_angle(th - x)) < 1e-6 for x in ends):
            continue
        assert _member(arcs, th) == _member(merged, th)
    total = sum(L for _, L in raw)
    assert arcs_total_length(arcs) <= min(total, 2 * math.pi) + 1e-9


def test_union_wraps_through_pi_and_full_circle():
    assert arc_union([(3.0, -3.0), (-3.1, -2.0)]) == [(3.0, -2.0)]
    assert arc_union([(0.0, 4.0), (3.5, 6.5)]) == [(-math.pi, math.pi)]
    assert arc_union([]) == []
    assert arc_union([(-math.pi, math.pi)]) == [(-math.pi, math.pi)]


@given(st.lists(arc, min_size=1, max_size=5), st.floats(-math.pi, math.pi - 1e-9))
def test_component_contains_angle_or_none(raw, theta):
    arcs = [(s, s + L) for s, L in raw]
    comp = arc_component(arcs, theta)
    if comp is None:
        assert not _member(arcs, theta) or any(abs(wrap_angle(theta - x)) < 1e-9 for a in arcs for x in a)
    else:
        assert arc_contains(comp, theta)
        assert comp in arc_union(arcs)


@given(st.lists(arc, max_size=5))
def test_union_is_idempotent(raw):
    arcs = [(s, s + L) for s, L in raw]
    once = arc_union(arcs)
    assert arc_union(once) == once or np.allclose(arc_union(once), once)


@given(st.lists(arc, min_size=1, max_size=6))
def test_merged_arcs_never_touch(raw):
    arcs = [(s, s + L) for s, L in raw]
    merged = arc_union(arcs)
    if merged == [(-math.pi, math.pi)]:
        return
    ends = [e for _, e in merged]
    starts = [s for s, _ in merged]
    for e in ends:
        for s in starts:
            assert abs(wrap_angle(e - s)) > 1e-12


def test_arc_across_pi_stays_one_arc():
    # found by the fleet run: an arc ending past pi beside a nested arc must come back as one arc
    merged = arc_union([(-1.78929321, -1.78929321 + 5.16795352), (0.20688542, 0.20688542 + 0.96574027)])
    assert len(merged) == 1
    s, e = merged[0]
    assert s == pytest.approx(-1.78929321) and e == pytest.approx(wrap_angle(-1.78929321 + 5.16795352))
