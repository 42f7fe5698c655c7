"""DGC's perception lag and its recognition range derived from the turn (docs/dynamics.md).

References outside the code: the low-pass filter's steady-state lag on a constant-velocity track in
closed form (e = v dt (1 - alpha) / alpha = v tau), a brute-force flight of every turn of a
head-on encounter, integrated every 0.01 s, for the least range from which one keeps the separation,
and, for the joint recognition of two intruders, a brute-force search over the time the turn starts
(every turn flown from each start, integrated every 0.1 s) for the latest start that keeps it.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from uavdaa.guidance._kernel import joint_recognition, turn_recognition_range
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
def _turned(horizon, dt, r_max, a):
    """Times every dt s up to horizon and the heading turned by then: the rate ramped at a from 0 to r_max."""
    t = np.arange(0.0, horizon + dt, dt)
    if a > 0.0:
        T = r_max / a
        return t, np.where(t <= T, 0.5 * a * t * t, 0.5 * r_max * T + r_max * (t - T))
    return t, r_max * t


def _brute_clears(R, V, Vi, Rb, r_max, a, d_step=math.radians(0.5), dt=0.01):
    """Whether some turn by d (every d_step in [0, pi]; its rate ramped at a from 0, then r_max, then the
    straight) keeps Rb from the head-on intruder starting at range R, flown every dt s until it has passed."""
    horizon = R / max(Vi + V * 0.0, 1e-9) + 2.0 * math.pi / r_max + 60.0  # long past the intruder's pass
    t, g = _turned(horizon, dt, r_max, a)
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


# ----------------------------------------------------------------------------- two intruders at once
def _brute_feasible(s, V, r_max, a, R0, P, W, d_step=math.radians(1.0), dt=0.1, horizon=120.0):
    """Whether, after the own ship (origin, heading 0, speed V) has flown straight for s seconds, some turn
    (every d_step in [-pi, pi]; its rate ramped at a from wings level to r_max, then the straight) keeps R0
    from every intruder (start P[j], constant velocity W[j]), the path integrated every dt s for horizon s."""
    t, g = _turned(horizon, dt, r_max, a)
    ds = np.arange(-math.pi, math.pi + 1e-12, d_step)
    h = np.sign(ds)[:, None] * np.minimum(g[None, :], np.abs(ds)[:, None])
    c, sn = np.cos(h), np.sin(h)
    zero = np.zeros((len(ds), 1))
    x = V * s + np.concatenate((zero, np.cumsum(0.5 * (c[:, 1:] + c[:, :-1]) * V * dt, axis=1)), axis=1)
    y = np.concatenate((zero, np.cumsum(0.5 * (sn[:, 1:] + sn[:, :-1]) * V * dt, axis=1)), axis=1)
    ok = np.ones(len(ds), dtype=bool)
    for p, w in zip(P, W):
        ok &= np.min(np.hypot(p[0] + w[0] * (s + t) - x, p[1] + w[1] * (s + t) - y), axis=1) >= R0
    return bool(ok.any())


def _latest_start(V, r_max, a, R0, P, W, hi):
    """The latest start (s) of a turn that keeps R0 from all of them, bisected (None: none from 0, or from hi)."""
    lo = 0.0
    if not _brute_feasible(lo, V, r_max, a, R0, P, W) or _brute_feasible(hi, V, r_max, a, R0, P, W):
        return None
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        if _brute_feasible(mid, V, r_max, a, R0, P, W):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _joint_at(t, step, V, r_max, a, R0, P, W):
    """The kernel's joint recognition after t s of everyone flying straight (nothing recognised yet)."""
    rx = np.array([p[0] + w[0] * t - V * t for p, w in zip(P, W)])
    ry = np.array([p[1] + w[1] * t for p, w in zip(P, W)])
    vx = np.array([w[0] for w in W])
    vy = np.array([w[1] for w in W])
    return joint_recognition(rx, ry, vx, vy, np.zeros(len(P), dtype=np.bool_), V, 0.0, R0, r_max, a, 0.0, step)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=st.floats(20.0, 45.0), k=st.floats(2.5, 4.0), roll=st.one_of(st.just(0.0), st.floats(2.0, 6.0)),
       yA=st.floats(0.2, 0.9), yB=st.floats(0.2, 0.9), rA=st.floats(0.4, 0.9), rB=st.floats(0.4, 0.9),
       tA=st.floats(18.0, 30.0), dtB=st.floats(-2.0, 2.0), hA=st.floats(-5.0, 5.0), hB=st.floats(-5.0, 5.0))
def test_joint_recognition_fires_at_the_latest_start_of_a_brute_force_search(V, k, roll, yA, yB, rA, rB, tA, dtB,
                                                                             hA, hB):
    """Two intruders nearly head-on, one each side of the own track within R0: the kernel recognises them
    one decision step before the latest start of a turn that keeps R0 from both (brute force over the start
    time), within 0.2 s, and not before; where each alone could still be cleared, later than that."""
    R0 = k * V
    r_max = 9.80665 * math.tan(math.radians(30.0)) / V
    a = r_max / roll if roll > 0.0 else 0.0
    P, W, tc = [], [], []
    for y0, ratio, t_meet, head in ((yA * R0, rA, tA, hA), (-yB * R0, rB, tA + dtB, hB)):
        Vi = ratio * V
        th = math.pi + math.radians(head)
        P.append(np.array([t_meet * (V + Vi), y0]))
        W.append(Vi * np.array([math.cos(th), math.sin(th)]))
        tc.append(t_meet)
    s_pair = _latest_start(V, r_max, a, R0, P, W, min(tc))
    assume(s_pair is not None and s_pair > 1.0)
    # the reference resolves headings to 1 deg: where the last free headings are a sliver narrower than that, its
    # feasibility flickers with the start time and the bisection's answer is not the latest start; such cases
    # (e.g. both intruders abeam at +-0.75 R0, meeting together) say nothing of the kernel and are left out
    assume(not any(_brute_feasible(s_pair + d, V, r_max, a, R0, P, W) for d in (0.1, 0.3, 0.6, 1.0, 1.5)))
    assume(all(_brute_feasible(s_pair - d, V, r_max, a, R0, P, W) for d in (0.1, 0.3, 0.6)))
    step = 0.1
    assert not _joint_at(s_pair - step - 0.2, step, V, r_max, a, R0, P, W).any()
    assert _joint_at(s_pair - step + 0.2, step, V, r_max, a, R0, P, W).all()
    alone = [_brute_feasible(s_pair + 0.2, V, r_max, a, R0, P[j:j + 1], W[j:j + 1]) for j in range(2)]
    if all(alone):  # a joint case: each alone would be recognised later, by its own range at the earliest
        for j in range(2):
            assert not _joint_at(s_pair - step + 0.2, step, V, r_max, a, R0, P[j:j + 1], W[j:j + 1]).any()


def test_the_law_recognises_two_intruders_together_before_either_range():
    """Two slow intruders just inside R0 either side of the track: with joint_recognition the law recognises
    both, beyond each one's derived range, where the turn away from either would meet the other."""
    V, R0 = 42.0, 150.0
    r_max = 9.80665 * math.tan(math.radians(30.0)) / V
    a = r_max / 5.34
    Vi = 0.6 * V
    P = [np.array([60.0 * V, 0.5 * R0]), np.array([60.0 * V, -0.5 * R0])]
    W = [np.array([-Vi, 0.0]), np.array([-Vi, 0.0])]
    s_pair = _latest_start(V, r_max, a, R0, P, W, 37.0)
    assert s_pair is not None
    t = s_pair  # the rule fires within one decision step (0.1 s) of the last chance
    rx = [p[0] - (V + Vi) * t for p in P]
    single = turn_recognition_range(V, Vi, R0, r_max, a)
    assert min(rx) > single > 500.0  # beyond each one's own derived range (and the recognition range)
    kw = dict(R0=R0, recognition_range_intruder=500.0, turn_rate_limit=r_max, kinematic_bands=True,
              turn_accel_limit=a, turn_recognition=True)
    own = _own(speed=V, goal=(20000.0, 0.0))
    world = _world([[x, p[1]] for x, p in zip(rx, P)], W, sigma=0.0)
    assert list(DGC(joint_recognition=True, **kw).command(own, world).record.recognised[:2]) == [True, True]
    assert list(DGC(**kw).command(own, world).record.recognised[:2]) == [False, False]
    far = _world([[x + 0.3 * (V + Vi), p[1]] for x, p in zip(rx, P)], W, sigma=0.0)  # 0.3 s before
    assert list(DGC(joint_recognition=True, **kw).command(own, far).record.recognised[:2]) == [False, False]


def test_joint_recognition_is_checked():
    with pytest.raises(ValueError, match="joint_recognition: .*turn_recognition"):
        DGC(joint_recognition=True, turn_rate_limit=0.1)
    with pytest.raises(ValueError, match="joint_recognition: must be true or false"):
        DGC(joint_recognition=1, turn_recognition=True, turn_rate_limit=0.1)
