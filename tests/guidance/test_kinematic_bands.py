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


def own_path(phi, V, r_max, delta, horizon):
    """Own positions (relative to the start) and times: turn by delta at r_max, then straight.

    Integrated step by step with the heading at the middle of each step (independent of the closed
    form of the kernel)."""
    t1 = abs(delta) / r_max
    n = int(math.ceil((t1 + horizon) / DT))
    t = np.arange(n + 1) * DT
    mid = t[:-1] + 0.5 * DT
    head = phi + np.sign(delta) * r_max * np.minimum(mid, t1)
    # the heading at each step's middle, held after t1 (the step that holds t1 errs by under V r_max DT^2, 1 cm)
    pos = np.zeros((n + 1, 2))
    pos[1:, 0] = np.cumsum(V * DT * np.cos(head))
    pos[1:, 1] = np.cumsum(V * DT * np.sin(head))
    return t, pos


def kernel_arcs(is_poly, r, v, Rb, p, xs, ys, V, phi, r_max):
    out_s, out_l = np.empty(4), np.empty(4)
    k = kinematic_band(is_poly, r[0], r[1], v[0], v[1], Rb, p[0], p[1], xs, ys, V, phi, r_max, out_s, out_l)
    return [(out_s[q], out_s[q] + out_l[q]) for q in range(k)]


def blocked(arcs, th):
    return any(arc_contains((a, b), th) for a, b in arcs)


@settings(max_examples=60)
@given(st.integers(0, 2**32 - 1))
def test_intruder_kinematic_band_matches_the_sampled_path(seed):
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
    arcs = kernel_arcs(False, r, v, Rb, (0.0, 0.0), np.empty(0), np.empty(0), V, phi, r_max)
    horizon = 400.0
    judged = 0
    for delta in np.concatenate([rng.uniform(-math.pi, math.pi, 20), [0.0]]):
        t, pos = own_path(phi, V, r_max, delta, horizon)
        d = np.hypot(r[0] + v[0] * t - pos[:, 0], r[1] + v[1] * t - pos[:, 1])
        k = int(np.argmin(d))
        if abs(d[k] - Rb) < TOL or k == len(d) - 1:
            continue  # at the radius, or still closing at the end of the horizon: not judged
        judged += 1
        assert blocked(arcs, phi + delta) == (d[k] < Rb), (delta, d[k], Rb, arcs)
    assert judged >= 10


@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1))
def test_zone_kinematic_band_matches_the_sampled_path(seed):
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
    arcs = kernel_arcs(True, (0.0, 0.0), (0.0, 0.0), R0, p, xs, ys, V, phi, r_max)
    judged = 0
    for delta in np.concatenate([rng.uniform(-math.pi, math.pi, 16), [0.0]]):
        t, pos = own_path(phi, V, r_max, delta, 0.0)  # the turn, then the straight as a ray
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


def test_the_option_is_checked():
    from uavdaa import DGC
    with pytest.raises(ValueError, match="kinematic_bands: must be true or false"):
        DGC(kinematic_bands=1)
    with pytest.raises(ValueError, match="kinematic_bands: the kinematic bands are 2-D"):
        DGC(kinematic_bands=True, h0=30.0)


def test_dgc_aims_at_a_heading_its_limit_reaches():
    """A resolving decision's target is outside the kinematic band: the turn at r_max to it and the
    straight after it keep the band radius from the intruder (the sampled path of the oracle)."""
    from uavdaa import DGC
    from uavdaa.guidance.base import OwnState, Perception
    r_max, V = 0.135, 42.0
    law = DGC(R0=150.0, recognition_range_intruder=900.0, turn_rate_limit=r_max, kinematic_bands=True,
              edge_margin=0.03)
    inst = DGC(R0=150.0, recognition_range_intruder=900.0, turn_rate_limit=r_max)
    rng = np.random.default_rng(7)
    checked = inst_short = 0
    for _ in range(12):
        b = rng.uniform(-0.6, 0.6)
        R = rng.uniform(500, 850)
        q = np.array([R * math.cos(b), R * math.sin(b)])
        v = -42.0 * np.array([math.cos(b + rng.uniform(-0.5, 0.5)), math.sin(b + rng.uniform(-0.5, 0.5))])
        own = OwnState(position=np.zeros(2), heading=0.0, speed=V, goal=np.array([3000.0, 0.0]), time=0.0)
        world = Perception(intruder_positions=q[None, :], intruder_velocities=v[None, :],
                           intruder_sigma=np.zeros(1), intruder_ids=("b",))
        cmd = law.command(own, world)
        rec = cmd.record
        if rec.status != "resolving":
            continue
        Rb = rec.protected_radius[0]
        delta = rec.psi_d
        t, pos = own_path(0.0, V, r_max, delta, 300.0)
        d = np.hypot(q[0] + v[0] * t - pos[:, 0], q[1] + v[1] * t - pos[:, 1])
        assert d.min() >= Rb - TOL, (rec, d.min(), Rb)
        checked += 1
        irec = inst.command(own, world).record  # the paper's bands: the edge of the band as it is now
        t, pos = own_path(0.0, V, r_max, irec.psi_d, 300.0)
        d = np.hypot(q[0] + v[0] * t - pos[:, 0], q[1] + v[1] * t - pos[:, 1])
        inst_short += d.min() < Rb - TOL
    assert checked >= 6
    assert inst_short >= 1  # the instantaneous edge is not always reachable at r_max
