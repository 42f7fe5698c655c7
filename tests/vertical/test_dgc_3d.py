"""DGC's 3-D extension (issue 13): windowed bands against brute force, the 2-D case unchanged, the vertical."""
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavdaa.guidance._kernel import (
    _closest_between,
    dgc_decide,
    dgc_decide_3d,
    intruder_band,
    intruder_band_window,
    vertical_window,
)
from uavdaa.guidance.blocked import blocked_headings, blocked_headings_3d, in_conflict_3d
from uavdaa.guidance.dgc import DGC
from uavdaa.scenario.model import scenario_from_dict
from uavdaa.sim.engine import simulate


def brute_blocked(rx, ry, vix, viy, V, Rp, ta, tb, th):
    """Sampled times: is the track within Rp of the intruder at some t in [ta, tb]? (no closed form)"""
    wx = vix - V * np.cos(th)
    wy = viy - V * np.sin(th)
    hi = tb if math.isfinite(tb) else ta + 2000.0
    t = np.linspace(ta, hi, 4001)
    d = np.hypot(rx + wx[:, None] * t[None, :], ry + wy[:, None] * t[None, :])
    return d.min(axis=1) < Rp, d.min(axis=1)


def in_arcs(s, l, th):
    d = (th[:, None] - s[None, :]) % (2 * np.pi)
    return (d <= l[None, :]).any(axis=1)


@settings(max_examples=150, deadline=None)
@given(R=st.floats(80, 2000), b=st.floats(-math.pi, math.pi), vi=st.floats(0, 40), ci=st.floats(-math.pi, math.pi),
       V=st.floats(5, 30), Rp=st.floats(20, 70), ta=st.floats(0, 60), span=st.floats(0.5, 120))
# found by hypothesis: a window opening at 4e-177 s overflowed the end disc and blocked nothing
@example(R=80.0, b=3.0, vi=0.0, ci=0.0, V=5.0, Rp=20.0, ta=3.803410025520844e-177, span=13.0)
def test_windowed_band_against_sampled_times(R, b, vi, ci, V, Rp, ta, span):
    rx, ry = R * math.cos(b), R * math.sin(b)
    vix, viy = vi * math.cos(ci), vi * math.sin(ci)
    tb = ta + span
    s, l = np.empty(4), np.empty(4)
    k = intruder_band_window(rx, ry, vix, viy, V, Rp, ta, tb, s, l)
    th = np.linspace(-math.pi, math.pi, 721)[:-1]
    got = in_arcs(s[:k], l[:k], th)
    ref, dmin = brute_blocked(rx, ry, vix, viy, V, Rp, ta, tb, th)
    # the sampled reference is exact away from the boundary (within a sample step of Rp: undecided)
    step = np.hypot(vix - V * np.cos(th), viy - V * np.sin(th)) * (tb - ta) / 4000
    sure = np.abs(dmin - Rp) > step + 1e-6
    # a heading whose exact minimum (closed form) is at the boundary is undecided too
    exact = np.array([_closest_between(rx, ry, vix - V * math.cos(x), viy - V * math.sin(x), ta, tb) for x in th])
    sure &= np.abs(exact - Rp) > 1e-6
    assert np.array_equal(got[sure], ref[sure])


@settings(max_examples=100, deadline=None)
@given(R=st.floats(60, 2000), b=st.floats(-math.pi, math.pi), vi=st.floats(0, 40), ci=st.floats(-math.pi, math.pi),
       V=st.floats(5, 30), Rp=st.floats(20, 70))
def test_unbounded_window_is_the_paper_band(R, b, vi, ci, V, Rp):
    args = (R * math.cos(b), R * math.sin(b), vi * math.cos(ci), vi * math.sin(ci), V, Rp)
    s1, l1, s2, l2 = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    k1 = intruder_band(*args, s1, l1)
    k2 = intruder_band_window(*args, 0.0, np.inf, s2, l2)
    assert k1 == k2 and np.array_equal(s1[:k1], s2[:k2]) and np.array_equal(l1[:k1], l2[:k2])


def test_vertical_window():
    assert vertical_window(100.0, -2.0, 30.0, np.inf) == (35.0, 65.0)
    assert vertical_window(100.0, 2.0, 30.0, np.inf)[0] > vertical_window(100.0, 2.0, 30.0, np.inf)[1]  # opening
    assert vertical_window(10.0, 0.0, 30.0, 60.0) == (0.0, 60.0)
    ta, tb = vertical_window(40.0, 0.0, 30.0, 60.0)
    assert ta > tb


def test_blocked_3d_matches_2d_co_altitude_and_clears_above():
    intr = [((300.0, 20.0), (-15.0, 0.0))]
    two = blocked_headings((0, 0), 20.0, intruders=intr, R0=50.0)
    three = blocked_headings_3d((0, 0), 20.0, altitude=100.0, intruders=[(*intr[0], 100.0, 0.0)], R0=50.0, h0=30.0)
    assert two == three
    assert blocked_headings_3d((0, 0), 20.0, altitude=100.0, intruders=[(*intr[0], 200.0, 0.0)], R0=50.0, h0=30.0) == []
    # climbing through the own altitude during the horizontal conflict: blocked again, a narrower set
    climbing = blocked_headings_3d((0, 0), 20.0, altitude=100.0, intruders=[(*intr[0], 60.0, 4.0)], R0=50.0, h0=30.0)
    assert climbing and sum(b - a for a, b in climbing) <= sum(b - a for a, b in two) + 1e-12


def _random_decision(rng, N):
    state = np.array([0.0, 0.0, rng.uniform(-3, 3), rng.uniform(5, 25), rng.uniform(300, 900), rng.uniform(-300, 300)])
    ip = rng.uniform(-400, 400, (N, 2))
    iv = rng.uniform(-25, 25, (N, 2))
    isg = rng.uniform(0, 30, N)
    cfg = DGC(R0=50.0).kernel_config()[0]
    px = np.array([150.0, 250.0, 250.0, 150.0])
    py = np.array([-300.0, -300.0, -200.0, -200.0])
    return state, px, py, np.array([0, 4], dtype=np.int64), np.array([300.0]), ip, iv, isg, cfg


def test_co_altitude_level_3d_decision_is_the_2d_one():
    rng = np.random.default_rng(7)
    for _ in range(200):
        N = int(rng.integers(1, 4))
        state, px, py, po, prc, ip, iv, isg, cfg = _random_decision(rng, N)
        cov = np.empty((0, 2, 2))
        a = dgc_decide(state, px, py, po, prc, ip, iv, isg, cfg, 0, -1, cov)
        b = dgc_decide_3d(state, px, py, po, prc, ip, iv, isg, cfg, 0, -1, cov, np.zeros((N, 3)),
                          np.array([0.0, 0.0, 30.0, np.inf]))
        assert a[:5] == b[:5]
        np.testing.assert_array_equal(a[5], b[5])


def test_intruder_far_above_blocks_nothing():
    rng = np.random.default_rng(8)
    state, px, py, po, prc, ip, iv, isg, cfg = _random_decision(rng, 1)
    ip[:] = [[200.0, 0.0]]
    iv[:] = [[-20.0, 0.0]]
    isg[:] = 0.0
    state[2] = 0.0
    state[4:] = [900.0, 0.0]
    b = dgc_decide_3d(state, px, py, po, prc, ip, iv, isg, cfg, 0, -1, np.empty((0, 2, 2)),
                      np.array([[100.0, 0.0, 0.0]]), np.array([0.0, 0.0, 30.0, np.inf]))
    assert b[1] == 0  # clear
    a = dgc_decide(state, px, py, po, prc, ip, iv, isg, cfg, 0, -1, np.empty((0, 2, 2)))
    assert a[1] == 1  # the 2-D law resolves


def test_in_conflict_3d_against_sampling():
    rng = np.random.default_rng(9)
    for _ in range(300):
        r = rng.uniform(-2000, 2000, 2)
        v = rng.uniform(-60, 60, 2)
        dz, dvz = rng.uniform(-150, 150), rng.uniform(-8, 8)
        t = np.linspace(0, 120, 120001)
        h = np.hypot(r[0] + v[0] * t, r[1] + v[1] * t)
        zz = np.abs(dz + dvz * t)
        ref = bool(((h < 200) & (zz < 40)).any())
        margin = np.min(np.maximum(h - 200, zz - 40))
        if abs(margin) < 0.2:
            continue
        assert in_conflict_3d(r, v, dz, dvz, 200.0, 40.0, 120.0) is ref


def head_on(own_speed=20.0, intruder_speed=20.0, **own):
    t_end = 1200.0 / intruder_speed
    d = {"format": "uavdaa-scenario/1", "name": "h",
         "parameters": {"R0": 50.0, "h0": 30.0, "time_limit": 1200.0 / own_speed + 5,
                        "sensor": {"sigma": 0.0, "filter": "none"}},
         "vehicles": [dict({"id": "own", "start": [0, 0], "goal": [1200, 0], "speed": own_speed, "altitude_m": 100.0},
                           **own),
                      {"id": "b", "guidance": "scripted", "trajectory": {
                          "t": [0, t_end, t_end + 100], "xy": [[1200, 0], [0, 0], [-100 * intruder_speed, 0]],
                          "z": [100.0, 100.0, 100.0]}}]}
    return scenario_from_dict(d)


def test_3d_law_resolves_vertically_when_every_heading_is_blocked():
    # a slow ownship against a fast head-on intruder: its band is the whole circle (the 2-D law can only
    # squeeze its margin); the 3-D law climbs away from it instead
    r = simulate(head_on(own_speed=5.0, intruder_speed=30.0, vertical_speed={"climb": 8.0, "descent": 8.0}))
    m = r.metrics()
    assert not m["loss_of_separation"]
    vert = [rec for rec in r.records if rec.dimension == "vertical"]
    reasons = {rec.reason for rec in vert}
    assert "every heading blocked" in reasons and reasons <= {"every heading blocked", "the goal altitude is below"}
    assert all(rec.vertical_speed in (8.0, -8.0) for rec in vert)
    assert m["closest_3d_vertical_m"] >= 30.0 - 1e-9 or m["closest_3d_horizontal_m"] >= 50.0
    two = simulate(head_on(own_speed=5.0, intruder_speed=30.0).to_dict() | {"parameters": {
        "R0": 50.0, "time_limit": 245.0, "sensor": {"sigma": 0.0, "filter": "none"}}})
    assert two.metrics()["min_separation_vehicles_m"] < 50.0  # in 2-D it could not hold R0


def test_3d_law_level_goal_resolves_horizontally_and_keeps_the_cylinder():
    r = simulate(head_on())
    m = r.metrics()
    assert not m["loss_of_separation"] and m["detour_ratio"] > 1.0
    assert {rec.dimension for rec in r.records} <= {None, "horizontal"}
    assert m["max_altitude_deviation_m"] == 0.0


def test_recognition_by_time():
    from uavdaa.guidance.base import OwnState, Perception

    own = OwnState(position=np.zeros(2), heading=0.0, speed=20.0, goal=np.array([5000.0, 0.0]))
    world = Perception(intruder_positions=np.array([[2000.0, 10.0]]), intruder_velocities=np.array([[-20.0, 0.0]]),
                       intruder_sigma=np.zeros(1), intruder_ids=("b",))
    # 2000 m away, closest approach in 50 s: beyond the 250 m range
    assert DGC(R0=50.0).command(own, world).record.status == "clear"
    assert DGC(R0=50.0, lookahead_time=60.0).command(own, world).record.status == "resolving"
    assert DGC(R0=50.0, lookahead_time=40.0).command(own, world).record.status == "clear"


def _readable_command_3d(law, own, world, state, n):
    """The 3-D command composed in Python from `dgc_decide_3d` calls (the law's code before it was compiled
    into `dgc_command_3d`): the reference the compiled command must reproduce bit for bit."""
    from uavdaa.guidance._kernel import CFG_SQUEEZE, CLEAR, ESCAPE, INSIDE

    poly = world.polygons
    z = float(own.altitude)
    goal_z = float(own.goal_altitude) if own.goal_altitude is not None else z
    climb, descent = float(own.climb_rate), float(own.descent_rate)
    e = goal_z - z
    w_nom = max(-descent, min(climb, math.copysign(min(law.K * abs(e), abs(e) / law.dt), e))) if e else 0.0
    int_vert = np.zeros((n, 3))
    int_vert[:, 0] = world.intruder_altitudes
    int_vert[:, 1] = world.intruder_vertical_speeds
    int_vert[:, 2] = world.intruder_sigma_z
    T = float(law.lookahead_time) if law.lookahead_time is not None else np.inf

    def decide(w, cfg=law._cfg):
        return dgc_decide_3d(state, poly.x, poly.y, poly.offsets, poly.recognition_range, world.intruder_positions,
                             world.intruder_velocities, world.intruder_sigma, cfg, 0, -1, np.empty((0, 2, 2)),
                             int_vert, np.array((z, w, float(law.h0), T)))

    plain = law._cfg
    if law._cfg[CFG_SQUEEZE] > 0.5 and n and law.vertical:
        plain = law._plain_cfg
        res = decide(w_nom, plain)
        all_blocked = res[1] in (ESCAPE, INSIDE)
        if all_blocked:
            res = decide(w_nom)
    else:
        res = decide(w_nom)
        all_blocked = res[1] in (ESCAPE, INSIDE)
    w_cmd, dimension, reason = w_nom, ("horizontal" if res[1] != CLEAR or all_blocked else None), None
    if (res[1] != CLEAR or all_blocked) and law.vertical:
        off = goal_z - z
        if all_blocked or abs(off) > 1e-6:
            owner = res[3]
            if not 0 <= owner < n and n:
                owner = int(np.argmin(np.hypot(*(world.intruder_positions - own.position).T)))
            up_first = z >= int_vert[owner, 0] if 0 <= owner < n else off >= 0
            cands = [climb, -descent] if up_first else [-descent, climb]
            if not all_blocked:
                cands = [climb if off > 0 else -descent]
            for w in cands:
                if w == 0.0 or w == w_nom:
                    continue
                r2 = decide(w, plain)
                if r2[1] == CLEAR:
                    res, w_cmd, dimension = r2, w, "vertical"
                    reason = ("every heading blocked" if all_blocked else
                              f"the goal altitude is {'above' if off > 0 else 'below'}")
                    break
            if dimension != "vertical":
                reason = "no vertical speed within the limits frees the waypoint bearing"
    return res, w_cmd, dimension, reason


def test_compiled_3d_command_is_the_readable_one():
    import dataclasses

    from uavdaa.guidance.base import OwnState, Perception, PolygonSet

    rng = np.random.default_rng(11)
    kinds = set()
    for k in range(300):
        N = int(rng.integers(1, 4))
        state, px, py, po, prc, ip, iv, isg, _ = _random_decision(rng, N)
        polys = PolygonSet([np.stack([px, py], 1)], ["z"])
        own = OwnState(position=state[:2].copy(), heading=state[2], speed=state[3], goal=state[4:].copy(),
                       altitude=100.0, vertical_speed=0.0, goal_altitude=100.0 + rng.choice([0.0, 0.0, 40.0, -40.0]),
                       climb_rate=rng.choice([0.0, 2.5, 8.0]), descent_rate=rng.choice([0.0, 2.5]))
        world = Perception(polygons=polys, intruder_positions=ip * rng.choice([0.3, 1.0]), intruder_velocities=iv,
                           intruder_sigma=isg, intruder_ids=tuple(f"i{q}" for q in range(N)),
                           intruder_altitudes=100.0 + rng.uniform(-60, 60, N), intruder_vertical_speeds=rng.uniform(-3, 3, N),
                           intruder_sigma_z=rng.uniform(0, 10, N))
        law = DGC(R0=50.0, h0=30.0, lookahead_time=rng.choice([None, 60.0]), squeeze=rng.choice(["keep-zones", "nearest"]),
                  vertical=bool(rng.random() < 0.8))
        ref = _readable_command_3d(law, own, world, own_state := np.array((*own.position, own.heading, own.speed,
                                                                             *own.goal)), N)
        got = law._command_3d(own, world, own_state, 0, -1, N)
        assert got[0][:5] == ref[0][:5] and got[1:] == ref[1:], k
        np.testing.assert_array_equal(got[0][5], ref[0][5])
        kinds.add(got[2])
        assert dataclasses.is_dataclass(own)
    assert kinds == {None, "horizontal", "vertical"}  # every branch met
