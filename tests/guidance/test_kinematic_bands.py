"""Kinematic bands (DGC ``kinematic_bands``) against a brute-force oracle: fly the turn at r_max to the
heading, then the straight, sampled finely, and check the separation."""
import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from uavdaa.geometry import arc_contains
from uavdaa.guidance._kernel import kinematic_band

DT = 0.02  # s, the oracle's sampling of the path
TOL = 0.5  # m: headings whose least separation is this close to the radius are not judged


def swept(t, r_max, accel):
    """Heading turned (rad) after t s: the rate ramps from 0 at ``accel`` (rad/s^2; None: at once) to r_max, then holds."""
    if accel is None:
        return r_max * t
    T = r_max / accel
    return np.where(t <= T, 0.5 * accel * t * t, 0.5 * r_max * T + r_max * (t - T))


def swept_from(t, r_max, accel, w0):
    """Heading turned (rad) after t s when the rate min(w0 + accel t, r_max) starts at w0 (rad/s, < 0:
    the other way): the integral of that rate, by its own closed form."""
    T = (r_max - w0) / accel
    return np.where(t <= T, w0 * t + 0.5 * accel * t * t, w0 * T + 0.5 * accel * T * T + r_max * (t - T))


def own_path(phi, V, r_max, delta, horizon, accel=None, r0=0.0):
    """Own positions (relative to the start) and times: turn by delta at r_max (its rate ramped at
    ``accel`` first, from the current turn rate ``r0``, rad/s > 0 left), then straight.

    Integrated step by step with the heading at the middle of each step (independent of the closed
    form and the quadrature of the kernel). From a turn the other way the heading first swings away;
    the turn ends when the heading first reaches phi + delta (delta = 0: the straight at once)."""
    T = 0.0 if accel is None else 2.0 * r_max / accel
    t1 = abs(delta) / r_max + T + 1.0  # an upper bound of the turn's time
    n = int(math.ceil((t1 + horizon) / DT))
    t = np.arange(n + 1) * DT
    mid = t[:-1] + 0.5 * DT
    s = 1.0 if delta > 0.0 else -1.0
    if r0 != 0.0 and delta != 0.0:
        w0 = float(np.clip(s * r0, -r_max, r_max))
        g = swept_from(mid, r_max, accel, w0)
        reached = np.maximum.accumulate(g >= abs(delta))
        head = np.where(reached, phi + delta, phi + s * g)
    else:
        head = phi + np.sign(delta) * np.minimum(swept(mid, r_max, accel), abs(delta))
    # the heading at each step's middle, held once turned (the step that holds it errs by under V r_max DT^2, 1 cm)
    pos = np.zeros((n + 1, 2))
    pos[1:, 0] = np.cumsum(V * DT * np.cos(head))
    pos[1:, 1] = np.cumsum(V * DT * np.sin(head))
    return t, pos


def kernel_arcs(is_poly, r, v, Rb, p, xs, ys, V, phi, r_max, accel=None, r0=0.0):
    out_s, out_l = np.empty(4), np.empty(4)
    if accel is None:
        k = kinematic_band(is_poly, r[0], r[1], v[0], v[1], Rb, p[0], p[1], xs, ys, V, phi, r_max, out_s, out_l)
    elif r0 == 0.0:
        k = kinematic_band(is_poly, r[0], r[1], v[0], v[1], Rb, p[0], p[1], xs, ys, V, phi, r_max, out_s, out_l,
                           accel)
    else:
        k = kinematic_band(is_poly, r[0], r[1], v[0], v[1], Rb, p[0], p[1], xs, ys, V, phi, r_max, out_s, out_l,
                           accel, r0)
    return [(out_s[q], out_s[q] + out_l[q]) for q in range(k)]


def blocked(arcs, th):
    return any(arc_contains((a, b), th) for a, b in arcs)


def turn_rate_now(rng, roll_in, r_max):
    """The own current turn rate of a case: 0 (wings level) but for ``roll_in`` "turning", where it is
    up to the limit either way (a turn the kinematic path must reverse or continue)."""
    return rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 1.0) * r_max if roll_in == "turning" else 0.0


@pytest.mark.parametrize("roll_in", [False, True, "turning"])
@settings(max_examples=60)
@given(st.integers(0, 2**32 - 1))
def test_intruder_kinematic_band_matches_the_sampled_path(roll_in, seed):
    """With ``roll_in`` the turn's rate ramps first (turn_accel_limit: r_max reached in 0.5 to 6 s);
    "turning": from a current turn rate, the ramp of a reversal first passing through zero."""
    rng = np.random.default_rng(seed)
    Rb = rng.uniform(30, 160)
    R = rng.uniform(Rb + 10, 12 * Rb)
    b = rng.uniform(-math.pi, math.pi)
    r = np.array([R * math.cos(b), R * math.sin(b)])
    V = rng.uniform(10, 50)
    sv = rng.uniform(0, 60)
    a = rng.uniform(-math.pi, math.pi)
    v = np.array([sv * math.cos(a), sv * math.sin(a)])
    r_max = rng.uniform(0.05, 0.5)
    phi = rng.uniform(-math.pi, math.pi)
    accel = r_max / rng.uniform(0.5, 6.0) if roll_in else None
    r0 = turn_rate_now(rng, roll_in, r_max)
    arcs = kernel_arcs(False, r, v, Rb, (0.0, 0.0), np.empty(0), np.empty(0), V, phi, r_max, accel, r0)
    horizon = 400.0
    judged = 0
    for delta in np.concatenate([rng.uniform(-math.pi, math.pi, 20), [0.0]]):
        t, pos = own_path(phi, V, r_max, delta, horizon, accel, r0)
        d = np.hypot(r[0] + v[0] * t - pos[:, 0], r[1] + v[1] * t - pos[:, 1])
        k = int(np.argmin(d))
        if abs(d[k] - Rb) < TOL or k == len(d) - 1:
            continue  # at the radius, or still closing at the end of the horizon: not judged
        judged += 1
        assert blocked(arcs, phi + delta) == (d[k] < Rb), (delta, d[k], Rb, arcs)
    assert judged >= 10


@pytest.mark.parametrize("roll_in", [False, True, "turning"])
@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1))
def test_zone_kinematic_band_matches_the_sampled_path(roll_in, seed):
    rng = np.random.default_rng(seed)
    R0 = rng.uniform(20, 120)
    size = rng.uniform(30, 250)
    pts = rng.normal(size=(10, 2)) * size
    verts = pts[ConvexHull(pts).vertices]
    poly = shapely.Polygon(verts)
    dist = rng.uniform(R0 + 10, R0 + 8 * size)
    ang = rng.uniform(-math.pi, math.pi)
    p = np.array([dist * math.cos(ang), dist * math.sin(ang)])
    if poly.exterior.distance(shapely.Point(p)) < R0 + 5:
        return
    V = rng.uniform(10, 50)
    r_max = rng.uniform(0.05, 0.5)
    phi = rng.uniform(-math.pi, math.pi)
    xs, ys = np.ascontiguousarray(verts[:, 0]), np.ascontiguousarray(verts[:, 1])
    accel = r_max / rng.uniform(0.5, 6.0) if roll_in else None
    r0 = turn_rate_now(rng, roll_in, r_max)
    arcs = kernel_arcs(True, (0.0, 0.0), (0.0, 0.0), R0, p, xs, ys, V, phi, r_max, accel, r0)
    judged = 0
    for delta in np.concatenate([rng.uniform(-math.pi, math.pi, 16), [0.0]]):
        t, pos = own_path(phi, V, r_max, delta, 0.0, accel, r0)  # the turn, then the straight as a ray
        pts_ = shapely.points(p[0] + pos[:, 0], p[1] + pos[:, 1])
        d_turn = shapely.distance(pts_, poly).min()
        end = p + pos[-1]
        th = phi + delta
        ray = shapely.LineString([end, end + 1e6 * np.array([math.cos(th), math.sin(th)])])
        d = min(d_turn, ray.distance(poly))
        if abs(d - R0) < TOL:
            continue
        judged += 1
        assert blocked(arcs, th) == (d < R0), (delta, d, R0, arcs)
    assert judged >= 8


def test_zero_turn_is_the_instantaneous_band():
    """With a very high rate the kinematic band is the instantaneous collision cone (closed form)."""
    from uavdaa.guidance._kernel import intruder_band
    r, v, V, Rb = np.array([400.0, 100.0]), np.array([-20.0, 5.0]), 30.0, 80.0
    s, l = np.empty(4), np.empty(4)
    k = intruder_band(r[0], r[1], v[0], v[1], V, Rb, s, l)
    inst = [(s[q], s[q] + l[q]) for q in range(k)]
    kin = kernel_arcs(False, r, v, Rb, (0.0, 0.0), np.empty(0), np.empty(0), V, 0.3, 1e4)
    assert len(kin) == len(inst) == 1
    assert kin[0][0] == pytest.approx(inst[0][0], abs=1e-3)
    assert kin[0][1] == pytest.approx(inst[0][1], abs=1e-3)


@pytest.mark.parametrize("V, phi, r_max, roll_time", [(42.0, 0.3, 0.135, 3.3), (14.0, -2.9, -0.4, 0.5),
                                                     (28.0, 1.0, 0.2, 12.0)])
def test_roll_in_displacement_is_the_integral_of_the_ramped_heading(V, phi, r_max, roll_time):
    """The kernel's Gauss-Legendre ramp against a fine midpoint sum of V (cos, sin) of the heading."""
    from uavdaa.guidance._kernel import _ramped_offset
    a = abs(r_max) / roll_time
    for t in (0.3 * roll_time, roll_time, 1.7 * roll_time + 4.0):
        n = 400_000
        h = t / n
        head = phi + np.sign(r_max) * swept((np.arange(n) + 0.5) * h, abs(r_max), a)
        dx, dy = _ramped_offset(V, phi, r_max, a, t)
        assert dx == pytest.approx(V * h * np.cos(head).sum(), abs=1e-6)
        assert dy == pytest.approx(V * h * np.sin(head).sum(), abs=1e-6)


def test_the_option_is_checked():
    from uavdaa import DGC
    with pytest.raises(ValueError, match="turn_accel_limit: the roll-in is part of the kinematic bands"):
        DGC(turn_accel_limit=0.04)
    with pytest.raises(ValueError, match="turn_accel_limit: must be a positive number"):
        DGC(turn_accel_limit=-1.0, kinematic_bands=True)
    with pytest.raises(ValueError, match="roll_out: the roll-out is anticipated at turn_accel_limit"):
        DGC(roll_out=True, kinematic_bands=True)
    with pytest.raises(ValueError, match="roll_out: must be true or false"):
        DGC(roll_out=1, kinematic_bands=True, turn_accel_limit=0.04)
    with pytest.raises(ValueError, match="kinematic_bands: must be true or false"):
        DGC(kinematic_bands=1)
    with pytest.raises(ValueError, match="kinematic_bands: the kinematic bands are 2-D"):
        DGC(kinematic_bands=True, h0=30.0)


@pytest.mark.parametrize("roll_time, r0", [(None, None), (3.3, None), (3.3, -0.1), (3.3, 0.12)])
def test_dgc_aims_at_a_heading_its_limit_reaches(roll_time, r0):
    """A resolving decision's target is outside the kinematic band: the turn at r_max to it (with
    ``roll_time`` its rate ramped to r_max over that many seconds first, DGC's turn_accel_limit, from
    the own turn rate ``r0``, OwnState.turn_rate) and the straight after it keep the band radius from
    the intruder (the sampled path of the oracle)."""
    from uavdaa import DGC
    from uavdaa.guidance.base import OwnState, Perception
    r_max, V = 0.135, 42.0
    accel = None if roll_time is None else r_max / roll_time
    law = DGC(R0=150.0, recognition_range_intruder=900.0, turn_rate_limit=r_max, kinematic_bands=True,
              edge_margin=0.03, turn_accel_limit=accel)
    inst = DGC(R0=150.0, recognition_range_intruder=900.0, turn_rate_limit=r_max)
    rng = np.random.default_rng(7)
    checked = inst_short = 0
    for _ in range(12):
        b = rng.uniform(-0.6, 0.6)
        R = rng.uniform(500, 850)
        q = np.array([R * math.cos(b), R * math.sin(b)])
        v = -42.0 * np.array([math.cos(b + rng.uniform(-0.5, 0.5)), math.sin(b + rng.uniform(-0.5, 0.5))])
        own = OwnState(position=np.zeros(2), heading=0.0, speed=V, goal=np.array([3000.0, 0.0]), time=0.0,
                       turn_rate=r0)
        world = Perception(intruder_positions=q[None, :], intruder_velocities=v[None, :],
                           intruder_sigma=np.zeros(1), intruder_ids=("b",))
        cmd = law.command(own, world)
        rec = cmd.record
        if rec.status != "resolving":
            continue
        Rb = rec.protected_radius[0]
        delta = rec.psi_d
        t, pos = own_path(0.0, V, r_max, delta, 300.0, accel, r0 or 0.0)
        d = np.hypot(q[0] + v[0] * t - pos[:, 0], q[1] + v[1] * t - pos[:, 1])
        assert d.min() >= Rb - TOL, (rec, d.min(), Rb)
        checked += 1
        irec = inst.command(own, world).record  # the paper's bands: the edge of the band as it is now
        t, pos = own_path(0.0, V, r_max, irec.psi_d, 300.0, accel, r0 or 0.0)
        d = np.hypot(q[0] + v[0] * t - pos[:, 0], q[1] + v[1] * t - pos[:, 1])
        inst_short += d.min() < Rb - TOL
    assert checked >= 6
    assert inst_short >= 1  # the instantaneous edge is not always reachable at r_max
