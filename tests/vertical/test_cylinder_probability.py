"""P on the cylinder (issue 13): closed form against mpmath and against Monte-Carlo sampling."""
import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.risk.probability import (
    collision_probability_cylinder,
    collision_probability_isotropic,
    horizontal_cpa_time,
    pc_vertical_scalar,
    vertical_probability,
)

mpmath.mp.dps = 40


def mp_vertical(dz, sz, h0):
    """P(|dz + e| < h0) by mpmath's normal CDF, 40 digits."""
    a, sz, h0 = abs(mpmath.mpf(dz)), mpmath.mpf(sz), mpmath.mpf(h0)
    # on |dz| and with the lower tails, so 40 digits are not spent on 1 - tiny
    return mpmath.ncdf((h0 - a) / sz) - mpmath.ncdf((-h0 - a) / sz)


@settings(max_examples=300, deadline=None)
@given(dz=st.floats(-2000, 2000), sz=st.floats(0.01, 500), h0=st.floats(0.1, 500))
def test_vertical_against_mpmath(dz, sz, h0):
    ref = mp_vertical(dz, sz, h0)
    got = float(vertical_probability(dz, sz, h0))
    if ref < mpmath.mpf("1e-300"):
        assert got < 1e-290
    else:
        # relative accuracy in the tail, absolute near 1
        assert abs(got - float(ref)) <= 1e-13 + 1e-11 * float(ref)


def test_vertical_tail_keeps_relative_accuracy():
    # 30 sigma out: erf differences would give 0
    ref = float(mp_vertical(400.0, 10.0, 100.0))
    assert ref > 0 and float(vertical_probability(400.0, 10.0, 100.0)) == pytest.approx(ref, rel=1e-10)


def test_vertical_zero_sigma_is_the_indicator():
    assert vertical_probability([0.0, 99.0, -99.0, 100.0, 150.0], 0.0, 100.0).tolist() == [1, 1, 1, 0, 0]
    assert pc_vertical_scalar(-50.0, 0.0, 100.0) == 1.0


def test_bad_input():
    with pytest.raises(ValueError, match="sigma_z must be non-negative"):
        vertical_probability(1.0, -1.0, 10.0)


@pytest.mark.parametrize("case", [
    # r, w, dz, dvz, sigma, sigma_z, R0, h0
    ((300.0, 40.0), (-20.0, 0.0), 50.0, -2.0, 30.0, 20.0, 50.0, 40.0),
    ((200.0, -10.0), (-10.0, 3.0), -30.0, 4.0, 15.0, 10.0, 60.0, 30.0),
    ((100.0, 100.0), (5.0, 5.0), 10.0, 0.0, 40.0, 25.0, 50.0, 50.0),  # opening: t* = 0
])
def test_cylinder_against_monte_carlo(case):
    r, w, dz, dvz, s, sz, R0, h0 = case
    P = float(collision_probability_cylinder(r, w, dz, dvz, s, sz, R0, h0))
    rng = np.random.default_rng(20261216)
    n = 400_000
    r, w = np.array(r), np.array(w)
    t = float(horizontal_cpa_time(r, w))
    # eq. (3): the isotropic Gaussian at the miss distance, taken at t*; the vertical at dz + dvz t*
    m = r + w * t
    rho = float(np.hypot(*m))
    xy = np.array([rho, 0.0]) + s * rng.standard_normal((n, 2))
    zz = dz + dvz * t + sz * rng.standard_normal(n)
    hit = (np.hypot(xy[:, 0], xy[:, 1]) < R0) & (np.abs(zz) < h0)
    p_mc = hit.mean()
    se = math.sqrt(max(p_mc * (1 - p_mc), 1e-12) / n)
    assert abs(P - p_mc) < 5 * se + 1e-6


def test_cylinder_factorises():
    r, w = np.array([500.0, 50.0]), np.array([-25.0, 0.0])
    t = float(horizontal_cpa_time(r, w))
    assert t == pytest.approx(20.0)
    P = collision_probability_cylinder(r, w, 100.0, -3.0, 30.0, 15.0, 50.0, 60.0)
    ph = collision_probability_isotropic(50.0, 30.0, 30.0, 50.0)
    assert float(P) == pytest.approx(float(ph) * float(mp_vertical(100.0 - 60.0, 15.0, 60.0)), rel=1e-12)
