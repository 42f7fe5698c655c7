"""Tests of uavdaa.risk against references from outside the code (mpmath, CARA, closed forms)."""

from __future__ import annotations

import json
import math
import pathlib
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.risk import (
    collision_probability,
    collision_probability_isotropic,
    miss_distance,
    protected_radius,
)
from uavdaa.risk.probability import _pc_isotropic_scalar

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from mp_oracle import disc_p, marcum_p  # noqa: E402

DATA = pathlib.Path(__file__).parents[1] / "data"


def _project(case):
    """Encounter-plane projection (independent of uavdaa): mean and 2x2 covariance."""
    r = np.array(case["r2"]) - np.array(case["r1"])
    v = np.array(case["v2"]) - np.array(case["v1"])
    c = np.array(case["cov1"]) + np.array(case["cov2"])
    vh = v / np.linalg.norm(v)
    rp = r - (r @ vh) * vh
    e1 = rp / np.linalg.norm(rp)
    e2 = np.cross(vh, e1)
    e = np.vstack([e1, e2])
    c2 = e @ c @ e.T
    return e @ r, 0.5 * (c2 + c2.T)


# ---------------------------------------------------------------- isotropic, eq. (3)
def test_isotropic_against_mpmath_series():
    ref_file = DATA / "pc_mpmath_reference.json"
    if ref_file.exists():
        cases = json.loads(ref_file.read_text())["isotropic"]
        a = np.array([c["a"] for c in cases])
        b = np.array([c["b"] for c in cases])
        ref = np.array([float(c["p"]) for c in cases])
    else:  # pragma: no cover - fall back to a few live references
        pts = [(0.0, 1.0), (3.0, 1.0), (20.0, 3.0), (40.0, 20.0), (30.0, 0.5), (1.0, 40.0), (5.0, 5.0)]
        a = np.array([p[0] for p in pts])
        b = np.array([p[1] for p in pts])
        ref = np.array([float(marcum_p(x, y)) for x, y in pts])
    got = collision_probability_isotropic(a, 1.0, 1.0, b)
    pos = ref > 0
    rel = np.abs(got[pos] - ref[pos]) / ref[pos]
    assert rel.max() <= 1e-10, (a[pos][rel.argmax()], b[pos][rel.argmax()], rel.max())


@pytest.mark.parametrize("a,b", [(20.0, 3.0), (40.0, 3.0), (30.0, 0.5), (60.0, 30.0), (5.0, 5.0), (1e-9, 0.05), (14.0, 1.0)])
def test_isotropic_deep_tail_live(a, b):
    ref = float(marcum_p(a, b))
    got = float(collision_probability_isotropic(a * 2.0, 2.0, 2.0, b * 2.0))
    assert abs(got - ref) <= 1e-10 * ref


def test_isotropic_closed_form_rho_zero():
    R = np.array([1e-8, 1e-3, 0.5, 1.0, 3.0, 8.0])
    s = 1.7
    expected = -np.expm1(-(R * R) / (2 * s * s))
    np.testing.assert_allclose(collision_probability_isotropic(0.0, s, s, R), expected, rtol=1e-13)


def test_isotropic_uses_product_of_sigmas():
    p1 = collision_probability_isotropic(30.0, 10.0, 40.0, 25.0)
    p2 = collision_probability_isotropic(30.0, 20.0, 20.0, 25.0)
    np.testing.assert_allclose(p1, p2, rtol=1e-14)


def test_isotropic_degenerate():
    f = collision_probability_isotropic
    assert f(5.0, 1.0, 1.0, 0.0) == 0.0
    assert f(5.0, 1.0, 1.0, np.inf) == 1.0
    np.testing.assert_array_equal(f([1.0, 2.0, 3.0], 0.0, 1.0, 2.0), [1.0, 0.5, 0.0])
    assert np.isnan(f(np.nan, 1.0, 1.0, 1.0)) and np.isnan(f(1.0, np.nan, 1.0, 1.0)) and np.isnan(f(1.0, 1.0, 1.0, np.nan))
    assert f(100.0, 1.0, 1.0, 1.0) == 0.0  # underflows
    assert f(0.0, 1.0, 1.0, 100.0) == 1.0
    assert f(0.0, 1.0, 1.0, 1.0).shape == ()
    assert f(np.zeros((3, 1)), 1.0, 1.0, np.ones(4)).shape == (3, 4)


@pytest.mark.parametrize("name,args", [("miss_distance", (-1.0, 1.0, 1.0, 1.0)), ("sigma_x", (1.0, -1.0, 1.0, 1.0)),
                                       ("sigma_y", (1.0, 1.0, -1.0, 1.0)), ("radius", (1.0, 1.0, 1.0, -1.0))])
def test_isotropic_negative_raises(name, args):
    with pytest.raises(ValueError, match=name):
        collision_probability_isotropic(*args)


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 60), st.floats(0.01, 10), st.floats(0, 60), st.floats(0, 5))
def test_isotropic_bounds_and_monotone_in_radius(rho, s, R, dR):
    p1 = float(collision_probability_isotropic(rho, s, s, R))
    p2 = float(collision_probability_isotropic(rho, s, s, R + dR))
    assert 0.0 <= p1 <= 1.0
    assert p2 >= p1 * (1 - 1e-12)


def test_numba_scalar_matches_vectorised():
    a = np.linspace(0.0, 40.0, 81)
    b = np.linspace(0.0, 40.0, 81)
    A, B = np.meshgrid(a, b)
    ref = collision_probability_isotropic(A, 1.0, 1.0, B)
    got = np.array([[_pc_isotropic_scalar(x, 1.0, y) for x, y in zip(ra, rb)] for ra, rb in zip(A, B)])
    assert np.max(np.abs(got - ref)) <= 1e-9
    big = ref > 1e-12
    assert np.max(np.abs(got[big] - ref[big]) / ref[big]) <= 1e-6
    assert _pc_isotropic_scalar(1.0, 0.0, 2.0) == 1.0 and _pc_isotropic_scalar(2.0, 1.0, 0.0) == 0.0
    assert math.isnan(_pc_isotropic_scalar(math.nan, 1.0, 1.0))


# ---------------------------------------------------------------- general 2-D case, eq. (1)
def test_general_equals_isotropic_for_scalar_covariance():
    rho = np.array([0.0, 0.3, 2.0, 7.0, 15.0])
    for s in (0.5, 2.0):
        got = collision_probability(np.stack([rho, np.zeros_like(rho)], -1), s * s * np.eye(2), 3.0)
        np.testing.assert_allclose(got, collision_probability_isotropic(rho, s, s, 3.0), rtol=1e-13)


@pytest.mark.parametrize(
    "mean,cov,R",
    [
        ((0.5, 0.2), [[1.0, 0.3], [0.3, 2.0]], 1.5),
        ((3.0, -1.0), [[2.0, -0.7], [-0.7, 0.5]], 0.7),
        ((12.0, 3.0), [[1.0, 0.2], [0.2, 0.6]], 2.0),  # tail
        ((0.0, 30.0), [[1e10, 0.0], [0.0, 1.0]], 10.0),  # axis ratio 1e5, tail ~1e-87
        ((50.0, 2.0), [[100.0, 0.0], [0.0, 1e-4]], 40.0),  # elongated, R >> small axis
        ((0.0, 0.0), [[4.0, 1.0], [1.0, 1.0]], 0.01),  # tiny disc
    ],
)
def test_general_against_mpmath_live(mean, cov, R):
    ref = float(disc_p(mean, cov, R))
    got = float(collision_probability(mean, cov, R))
    assert abs(got - ref) <= 1e-8 * ref


def test_general_against_stored_mpmath_table():
    ref_file = DATA / "pc_mpmath_reference.json"
    if not ref_file.exists():
        pytest.skip("reference table not generated")
    cases = json.loads(ref_file.read_text())["general"]
    worst = {}
    for c in cases:
        ref = float(c["p"])
        got = float(collision_probability(c["mean"], c["cov"], c["radius"]))
        err = abs(got - ref) / ref
        worst[c["category"]] = max(worst.get(c["category"], 0.0), err)
    # Measured accuracy is reported per category; the documented target is 1e-8.
    assert max(worst.values()) <= 1e-8, worst


def test_cara_published_cases():
    data = json.loads((DATA / "pc_reference_cases.json").read_text())
    omitron1 = data["cases"][0]
    m, c = _project(omitron1)
    got = float(collision_probability(m, c, omitron1["hbr"][0]))
    assert abs(got - omitron1["pc"][0]) <= 1e-7 * omitron1["pc"][0]
    sweep = data["cases"][2]
    m, c = _project(sweep)
    hbr = np.array([float(h) for h in sweep["hbr"]])
    got = collision_probability(m, c, hbr)
    exp = np.array(sweep["pc"])
    assert got[0] == 0.0 and got[-1] == 1.0
    np.testing.assert_allclose(got[1:3], exp[1:3], rtol=1e-7)


def test_general_degenerate():
    cp = collision_probability
    assert cp([1.0, 0.0], np.eye(2), 0.0) == 0.0
    assert cp([1.0, 0.0], np.eye(2), np.inf) == 1.0
    # rank 0
    np.testing.assert_array_equal(cp([[0.5, 0.0], [1.0, 0.0], [2.0, 0.0]], np.zeros((2, 2)), 1.0), [1.0, 0.5, 0.0])
    # rank 1 along x: probability of the chord
    from scipy.stats import norm

    h = math.sqrt(1 - 0.25)
    exp = norm.cdf((h - 0.3) / 2.0) - norm.cdf((-h - 0.3) / 2.0)
    assert abs(float(cp([0.3, 0.5], [[4.0, 0.0], [0.0, 0.0]], 1.0)) - exp) < 1e-14
    assert cp([0.0, 2.0], [[4.0, 0.0], [0.0, 0.0]], 1.0) == 0.0
    # NaN element -> NaN only there
    out = cp([[np.nan, 0.0], [0.0, 0.0]], np.eye(2), 1.0)
    assert np.isnan(out[0]) and out[1] > 0
    with pytest.raises(ValueError, match="radius"):
        cp([0.0, 0.0], np.eye(2), -1.0)
    with pytest.raises(ValueError, match="cov"):
        cp([0.0, 0.0], [[1.0, 0.5], [0.2, 1.0]], 1.0)
    with pytest.raises(ValueError, match="cov"):
        cp([0.0, 0.0], [[1.0, 2.0], [2.0, 1.0]], 1.0)
    with pytest.raises(ValueError, match="cov"):
        cp([0.0, 0.0], np.eye(3), 1.0)


def test_general_broadcasting():
    means = np.zeros((4, 1, 2))
    covs = np.broadcast_to(np.eye(2), (3, 2, 2))
    assert collision_probability(means, covs, 1.0).shape == (4, 3)


_cov_strategy = st.tuples(st.floats(0.05, 5.0), st.floats(0.05, 5.0), st.floats(-0.95, 0.95))


@settings(max_examples=60, deadline=None)
@given(st.floats(-8, 8), st.floats(-8, 8), _cov_strategy, st.floats(0.05, 8), st.floats(0, 2 * np.pi), st.floats(0, 2))
def test_general_properties(mx, my, cs, R, angle, dR):
    sx, sy, rho = cs
    cov = np.array([[sx * sx, rho * sx * sy], [rho * sx * sy, sy * sy]])
    mean = np.array([mx, my])
    p = float(collision_probability(mean, cov, R))
    assert 0.0 <= p <= 1.0
    # symmetric under mean -> -mean
    np.testing.assert_allclose(float(collision_probability(-mean, cov, R)), p, rtol=1e-9, atol=1e-300)
    # rotation of mean and covariance together
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    cov_r = rot @ cov @ rot.T
    cov_r = 0.5 * (cov_r + cov_r.T)
    np.testing.assert_allclose(float(collision_probability(rot @ mean, cov_r, R)), p, rtol=1e-8, atol=1e-300)
    # monotone in the radius
    assert float(collision_probability(mean, cov, R + dR)) >= p * (1 - 1e-9)


# ---------------------------------------------------------------- eqs. (4), (6)
def test_miss_distance():
    r = [[100.0, 10.0], [100.0, 10.0], [3.0, 4.0], [0.0, 10.0]]
    v = [[-5.0, 0.0], [5.0, 0.0], [0.0, 0.0], [3.0, 0.0]]
    np.testing.assert_allclose(miss_distance(r, v), [10.0, math.hypot(100, 10), 5.0, 10.0])
    assert miss_distance(np.zeros((5, 3, 2)), np.ones((3, 2))).shape == (5, 3)


def test_protected_radius():
    np.testing.assert_allclose(protected_radius(50.0, [10.0, 20.0], 40.0, [0.5, 0.0]), [80.0, 50.0])
