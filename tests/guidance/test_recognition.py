"""DGC's perception lag and its recognition range derived from the turn (docs/dynamics.md).

References outside the code: the low-pass filter's steady-state lag on a constant-velocity track in
closed form (e = v dt (1 - alpha) / alpha = v tau), and a brute-force flight of every turn of a
head-on encounter, integrated every 0.01 s, for the least range from which one keeps the separation.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uavdaa.guidance._kernel import turn_recognition_range
from uavdaa.guidance.base import EMPTY_POLYGONS, OwnState, Perception
from uavdaa.guidance.dgc import DGC
from uavdaa.sim.sensing import LowPassFilter

NO_ZONES = EMPTY_POLYGONS


# ----------------------------------------------------------------------------- the filter's lag
@settings(max_examples=30, deadline=None)
@given(dt=st.floats(0.02, 0.5), tau=st.floats(0.05, 6.0), vx=st.floats(-80, 80), vy=st.floats(-80, 80))
def test_the_lowpass_lag_on_a_constant_velocity_is_v_tau(dt, tau, vx, vy):
    """x_f lags the truth by v tau once settled (closed form: e = (1 - alpha)(e + v dt), alpha = dt / (tau + dt));
    x_f + v_f tau is the truth."""
    f = LowPassFilter((1, 1), dt, tau)
    v = np.array([vx, vy])
    p0 = np.array([100.0, -50.0])
    n = int(math.ceil(60.0 * (tau + dt) / dt)) + 10  # (1 - alpha)^n < e^-60
    for k in range(n):
        truth = p0 + v * k * dt
        pos, vel, _ = f.update(truth[None, None, :], v[None, None, :], np.zeros((1, 2)), 0.0)
    lag = truth - pos[0, 0]
    np.testing.assert_allclose(lag, v * tau, atol=1e-9 * (1 + np.abs(truth).max()))
    np.testing.assert_allclose(pos[0, 0] + vel[0, 0] * tau, truth, atol=1e-9 * (1 + np.abs(truth).max()))


def _own(x=0.0, y=0.0, heading=0.0, speed=14.0, goal=(2000.0, 0.0)):
    return OwnState(position=np.array([x, y]), heading=heading, speed=speed, goal=np.array(goal), time=0.0)


def _world(pos, vel, sigma=10.0):
    pos = np.asarray(pos, dtype=float).reshape(-1, 2)
    vel = np.asarray(vel, dtype=float).reshape(-1, 2)
    return Perception(intruder_positions=pos, intruder_velocities=vel,
                      intruder_sigma=np.full(pos.shape[0], sigma), polygons=NO_ZONES,
                      intruder_ids=tuple(f"i{j}" for j in range(pos.shape[0])))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(80, 400), y=st.floats(-200, 200), course=st.floats(-math.pi, math.pi), vi=st.floats(5, 25),
       tau=st.floats(0.5, 4.0), kin=st.booleans())
def test_perception_lag_decides_as_the_truth(x, y, course, vi, tau, kin):
    """perception_lag = tau on the filter's lagged estimate (the truth less v tau) decides as the law without
    it on the truth: the same status, side and command."""
    v = np.array([vi * math.cos(course), vi * math.sin(course)])
    truth = np.array([x, y])
    over = {"kinematic_bands": True, "turn_rate_limit": 0.2} if kin else {}
    a = DGC(perception_lag=tau, **over).command(_own(), _world(truth - v * tau, v))
    b = DGC(**over).command(_own(), _world(truth, v))
    assert (a.record.status, a.record.side) == (b.record.status, b.record.side)
    assert a.heading_rate == pytest.approx(b.heading_rate, abs=1e-9)
    assert list(a.record.recognised) == list(b.record.recognised)
    if not np.allclose(v * tau, 0.0, atol=1.0):  # without the compensation the law sees another geometry
        c = DGC(**over).command(_own(), _world(truth - v * tau, v))
        assert c.record.R_d != pytest.approx(b.record.R_d, abs=1e-6) or c.record.status == "clear"


# ----------------------------------------------------------------------------- the range from the turn
def _brute_clears(R, V, Vi, Rb, r_max, a, d_step=math.radians(0.5), dt=0.01):
    """Whether some turn by d (every d_step in [0, pi]; its rate ramped at a from 0, then r_max, then the
    straight) keeps Rb from the head-on intruder starting at range R, flown every dt s until it has passed."""
    horizon = R / max(Vi + V * 0.0, 1e-9) + 2.0 * math.pi / r_max + 60.0  # long past the intruder's pass
    t = np.arange(0.0, horizon + dt, dt)
    if a > 0.0:
        T = r_max / a
        g = np.where(t <= T, 0.5 * a * t * t, 0.5 * r_max * T + r_max * (t - T))
    else:
        g = r_max * t
    ix = R - Vi * t
    for d in np.arange(0.0, math.pi + 1e-12, d_step):
        h = np.minimum(g, d)
        c, s = np.cos(h), np.sin(h)
        x = np.concatenate(([0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * V * dt)))
        y = np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * V * dt)))
        if np.min(np.hypot(ix - x, y)) >= Rb:
            return True
    return False


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=st.floats(10.0, 50.0), ratio=st.floats(0.3, 1.8), k=st.floats(1.0, 8.0), r_max=st.floats(0.08, 0.3),
       roll=st.one_of(st.just(0.0), st.floats(1.0, 6.0)))
def test_turn_recognition_range_against_a_brute_force_flight(V, ratio, k, r_max, roll):
    """Within 0.6 % (and 1 m) no turn clears from nearer, and one does from farther."""
    Vi = ratio * V
    Rb = k * V  # R0 of the order of the speed (the benchmark's scaling: 50 m at 14 m/s)
    a = r_max / roll if roll > 0.0 else 0.0
    R = turn_recognition_range(V, Vi, Rb, r_max, a)
    assert R > Rb
    if not np.isfinite(R):  # no turn outruns this intruder: none clears from far away either
        assert not _brute_clears(20.0 * Rb + 2000.0, V, Vi, Rb, r_max, a)
        return
    tol = 0.006 * R + 1.0
    assert not _brute_clears(R - tol, V, Vi, Rb, r_max, a)
    assert _brute_clears(R + tol, V, Vi, Rb, r_max, a)


def test_turn_recognition_range_grows_with_the_roll_in_and_the_closing_speed():
    r = 0.1348
    base = turn_recognition_range(42.0, 42.0, 150.0, r, 0.0)
    assert turn_recognition_range(42.0, 42.0, 150.0, r, r / 5.34) > base
    assert turn_recognition_range(42.0, 75.0, 150.0, r, 0.0) > base
    assert turn_recognition_range(42.0, 42.0, 150.0, 2 * r, 0.0) < base


def test_turn_recognition_recognises_a_closing_intruder_within_the_derived_range():
    r_max, a = 0.1348, 0.1348 / 5.34
    V = 42.0
    R = turn_recognition_range(V, V, 150.0, r_max, a)
    assert R > 750.0  # beyond the recognition range of the c172x's scale
    kw = dict(R0=150.0, recognition_range_intruder=750.0, turn_rate_limit=r_max, kinematic_bands=True,
              turn_accel_limit=a)
    own = _own(speed=V, goal=(5000.0, 0.0))
    for x, vx, want in ((R - 5.0, -V, True), (R + 5.0, -V, False), (R - 5.0, V, False)):
        law = DGC(turn_recognition=True, **kw)
        rec = law.command(own, _world([x, 30.0], [vx, 0.0], sigma=0.0)).record
        assert bool(rec.recognised[0]) is want, (x, vx)
        assert not DGC(**kw).command(own, _world([x, 30.0], [vx, 0.0], sigma=0.0)).record.recognised[0]


def test_the_options_are_checked():
    with pytest.raises(ValueError, match="turn_recognition: .*turn_rate_limit"):
        DGC(turn_recognition=True)
    with pytest.raises(ValueError, match="perception_lag"):
        DGC(perception_lag=-1.0)
    with pytest.raises(ValueError, match="turn_recognition: must be true or false"):
        DGC(turn_recognition=1, turn_rate_limit=0.1)
