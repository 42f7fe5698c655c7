"""The baselines: APF (eq. 23), PSO (eq. 24), velocity obstacles and BlueSky's MVP.

References from outside the code under test: closed forms of eq. (23), brute-force sampling of
straight tracks for the velocity obstacle, the MVP design property (the resolved relative track
grazes the protected zone times the margin), `arc_step` for the PSO rollout, and the simulator
itself for the PSO traffic forecast.
"""
import math

import numpy as np
import pytest

from uavdaa.sim.forecast import forecast_traffic
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.geometry.polygon import signed_distance
from uavdaa.guidance.apf import APF, apf_heading_rate
from uavdaa.guidance.base import OwnState, Perception, PolygonSet
from uavdaa.guidance.blocked import polygon_blocked_arc
from uavdaa.guidance.mvp import MVP, detect_conflict, mvp_velocity_change
from uavdaa.guidance.pso import (
    PSO, PSOPlan, eq24_cost, evaluate_swarm, offset_knots, pso_equation, rollout_swarm, rollout_swarm_fast,
)
from uavdaa.guidance.vo import VelocityObstacle, heading_offsets, intruder_miss_distance, vo_heading
from uavdaa.scenario.io import load_scenario
from uavdaa.sim import simulate

SQUARE = np.array([[200.0, -40.0], [280.0, -40.0], [280.0, 40.0], [200.0, 40.0]])


def own(x=0.0, y=0.0, h=0.0, goal=(1000.0, 0.0), V=14.0, t=0.0):
    return OwnState(position=np.array([x, y], float), heading=h, speed=V, goal=np.array(goal, float), time=t)


def intruders(pos, vel, ids=None):
    pos = np.atleast_2d(np.asarray(pos, float))
    vel = np.atleast_2d(np.asarray(vel, float))
    return Perception(intruder_positions=pos, intruder_velocities=vel, intruder_sigma=np.zeros(len(pos)),
                      intruder_ids=tuple(ids or (f"i{k}" for k in range(len(pos)))))


# ------------------------------------------------------------------------------------ APF
@pytest.mark.parametrize("h", [0.0, 0.4, -1.0, 3.0])
def test_apf_attraction_is_eq23(h):
    R = 120.0
    u = apf_heading_rate((0, 0), h, (0, R))
    psi = math.remainder(math.pi / 2 - h, 2 * math.pi)
    assert u == pytest.approx(psi * (math.exp(-R / 50.0) + 1.0))


def test_apf_intruder_repels_only_inside_55_m():
    # intruder 40 m away, 0.2 rad left of the heading; waypoint dead ahead
    q = 40.0 * np.array([math.cos(0.2), math.sin(0.2)])
    u = apf_heading_rate((0, 0), 0.0, (1000, 0), intruder_positions=[q])
    assert u == pytest.approx(-0.2 * math.exp(-40.0 / 50.0))
    assert u < 0  # turns right, away from it
    far = 60.0 * np.array([math.cos(0.2), math.sin(0.2)])
    assert apf_heading_rate((0, 0), 0.0, (1000, 0), intruder_positions=[far]) == 0.0


def test_apf_obstacles_are_circles_about_their_centres():
    polys = PolygonSet([SQUARE])
    c, r = polys.centroids[0], polys.radius[0]
    assert c == pytest.approx([240.0, 0.0]) and r == pytest.approx(math.hypot(40, 40))
    law = APF()
    at = lambda x, y: law.command(own(x, y, 0.1), Perception(polygons=polys)).heading_rate  # noqa: E731
    # gap = R_centre - r_j; the term acts while gap < 75 m
    x_on = 240.0 - (r + 70.0)
    x_off = 240.0 - (r + 80.0)
    way = lambda x: -0.1 * (math.exp(-(1000 - x) / 50.0) + 1.0)  # noqa: E731
    assert at(x_off, 0.0) == pytest.approx(way(x_off))
    assert at(x_on, 0.0) == pytest.approx(way(x_on) + 0.1 * math.exp(-70.0 / 50.0))


def test_apf_rate_limit_and_parameters():
    law = APF(turn_rate_limit=0.2)
    assert abs(law.command(own(h=2.0), Perception()).heading_rate) == pytest.approx(0.2)
    with pytest.raises(TypeError, match="unknown"):
        APF(k_wp=1.0)
    with pytest.raises(ValueError, match="R0"):
        APF(R0=-1.0)


# ------------------------------------------------------------------------------------- VO
def test_vo_search_order_is_right_before_left():
    d = 2 * math.pi / 8
    assert heading_offsets(8).tolist() == pytest.approx([0, -d, d, -2 * d, 2 * d, -3 * d, 3 * d, -4 * d])


@settings(max_examples=60)
@given(st.floats(-math.pi, math.pi), st.floats(-400, 400), st.floats(-400, 400), st.floats(-25, 25), st.floats(-25, 25))
def test_vo_miss_distance_matches_sampled_straight_tracks(theta, rx, ry, vx, vy):
    d, closing = intruder_miss_distance([theta], 14.0, [[rx, ry]], [[vx, vy]], 30.0)
    t = np.linspace(0.0, 30.0, 30001)
    w = 14.0 * np.array([math.cos(theta), math.sin(theta)]) - np.array([vx, vy])
    gap = np.hypot(rx - w[0] * t, ry - w[1] * t)
    assert d[0, 0] == pytest.approx(gap.min(), abs=0.05)
    assert d[0, 0] <= gap.min() + 1e-9


def test_vo_static_intruder_ahead_deviates_to_the_cone_edge():
    heading, status = vo_heading((0, 0), 14.0, (1000, 0), intruder_positions=[[100.0, 0.0]],
                                 intruder_velocities=[[0.0, 0.0]], R0=50.0, time_horizon=30.0)
    assert status == "deviating"
    assert -math.radians(31.0) - 1e-9 <= heading <= -math.radians(30.0) + 1e-9  # asin(50/100), to the right


def test_vo_inside_the_protected_radius_blocks_only_closing_headings():
    # a static intruder 30 m ahead, waypoint behind it: the free heading nearest the waypoint is abeam
    heading, status = vo_heading((0, 0), 14.0, (1000, 0), intruder_positions=[[30.0, 0.0]],
                                 intruder_velocities=[[0.0, 0.0]], R0=50.0)
    assert status == "deviating"
    assert abs(abs(heading) - math.pi / 2) <= math.radians(1.0) + 1e-9


def test_vo_polygon_cone_is_the_bands_cone():
    polys = PolygonSet([SQUARE])
    heading, status = vo_heading((0, 0), 14.0, (1000, 0), polygons=polys)
    lo, hi = polygon_blocked_arc((0, 0), SQUARE, 50.0)[0]
    assert status == "deviating"
    assert lo - math.radians(1.0) - 1e-9 <= heading <= lo + 1e-9
    # the same polygon beyond the waypoint does not matter
    assert vo_heading((0, 0), 14.0, (150, 0), polygons=polys)[1] == "clear"


def test_vo_escapes_from_inside_a_polygon():
    polys = PolygonSet([SQUARE])
    heading, status = vo_heading((270.0, 0.0), 14.0, (1000, 0), polygons=polys)
    assert status == "escape" and heading == pytest.approx(0.0)


def test_vo_law_steers_with_a_bounded_proportional_rate():
    world = intruders([[100.0, 0.0]], [[0.0, 0.0]])
    c = VelocityObstacle(turn_rate_limit=0.1).command(own(), world)
    assert c.heading_rate == pytest.approx(-0.1)
    assert c.record.status == "deviating"
    assert VelocityObstacle().command(own(h=0.3), Perception()).heading_rate == pytest.approx(-0.3)


# ------------------------------------------------------------------------------------ MVP
def test_mvp_detection_is_state_based_with_look_ahead():
    # head-on at 28 m/s closing, 10 m miss: enters the 50 m zone at t_cpa - sqrt(50^2 - 10^2) / 28
    c, tcpa, dcpa = detect_conflict((1000.0, 10.0), (-28.0, 0.0), 50.0, 30.0)
    assert not c and tcpa == pytest.approx(1000 / 28) and dcpa == pytest.approx(10.0)
    assert detect_conflict((1000.0, 10.0), (-28.0, 0.0), 50.0, 36.0)[0]
    assert not detect_conflict((1000.0, 60.0), (-28.0, 0.0), 50.0, 300.0)[0]  # misses the zone
    assert not detect_conflict((-300.0, 0.0), (-28.0, 0.0), 50.0, 300.0)[0]  # diverging


@pytest.mark.parametrize("seed", range(6))
def test_mvp_resolution_grazes_the_margin_zone(seed):
    """MVP's design: with the velocity change, the relative track misses by exactly f R0."""
    rng = np.random.default_rng(seed)
    while True:
        d = rng.uniform(-400, 400, 2)
        vrel = rng.uniform(-20, 20, 2) - np.array([14.0, 0.0])
        c, tcpa, dcpa = detect_conflict(d, vrel, 50.0, 1e9)
        if c and np.hypot(*d) > 60 and dcpa > 10.0:
            break
    dv = mvp_velocity_change(d, vrel, tcpa, 50.0, 1.05)
    _, _, new_miss = detect_conflict(d, vrel + dv, 50.0, 1e9)  # own takes -dv, so v_rel gains +dv
    assert new_miss == pytest.approx(52.5, rel=1e-9)


def test_mvp_head_on_exception_resolves_to_the_left_and_then_holds():
    law = MVP()
    world = intruders([[500.0, 0.0]], [[-14.0, 0.0]], ids=["intruder"])
    c = law.command(own(), world)
    assert c.record.mode == "resolving" and c.heading_rate > 0  # BlueSky's exception turns the LOS clockwise
    assert c.memory == ("intruder",)
    # resolved heading, pair still before CPA: hold the heading (BlueSky keeps the ASAS track)
    clear = intruders([[500.0, 0.0]], [[-14.0, 0.0]], ids=["intruder"])
    held = law.command(own(h=0.6), clear, c.memory)
    assert held.record.mode == "holding" and held.heading_rate == 0.0
    # past CPA and clear: back to the waypoint
    behind = intruders([[-200.0, 80.0]], [[-14.0, 0.0]], ids=["intruder"])
    back = law.command(own(h=0.6), behind, held.memory)
    assert back.record.mode == "navigating" and back.heading_rate == pytest.approx(-0.6)
    assert back.memory == ()


def test_mvp_polygon_nearest_point_or_ignore():
    polys = PolygonSet([SQUARE], ["block"])
    seen = MVP().command(own(x=50.0, y=10.0), Perception(polygons=polys))
    assert seen.record.mode == "resolving" and seen.record.conflicts == ("polygon:block",)
    blind = MVP(polygons="ignore").command(own(x=50.0, y=10.0), Perception(polygons=polys))
    assert blind.record.mode == "navigating"
    inside = MVP().command(own(x=270.0, y=0.0), Perception(polygons=polys))
    assert inside.record.mode == "escape"
    with pytest.raises(ValueError, match="polygons"):
        MVP(polygons="buffer")


# ------------------------------------------------------------------------------------ PSO
def test_pso_equation_is_pure_bounded_and_clamped():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (5, 3))
    P = rng.uniform(-1, 1, (5, 3))
    S = P[0]
    V = rng.uniform(-0.1, 0.1, (5, 3))
    r1, r2 = rng.random((5, 3)), rng.random((5, 3))
    copies = [a.copy() for a in (X, P, V)]
    one = np.ones(3)
    Xn, Vn = pso_equation(X, P, S, V, 0.3 * one, w=0.7, c1=1.5, c2=1.5, r1=r1, r2=r2, xl=-one, xu=one)
    for a, b in zip((X, P, V), copies):
        np.testing.assert_array_equal(a, b)
    raw = np.clip(0.7 * V + 1.5 * r1 * (P - X) + 1.5 * r2 * (S - X), -0.3, 0.3)
    inside = np.abs(X + raw) <= 1
    np.testing.assert_allclose(Xn[inside], (X + raw)[inside])
    assert np.all(np.abs(Xn) <= 1) and np.all(np.abs(Vn) <= 0.3)
    assert np.all(Vn[~inside] == 0)


def test_pso_rollout_kernel_is_the_arc_step_rollout():
    rng = np.random.default_rng(0)
    knots = offset_knots(rng.uniform(-1.0, 1.0, (6, 5)))
    kw = dict(K=1.0, dt=0.1, capture_radius=5.0, n_max=3000, turn_rate_limit=0.4)
    xs, ys, nd = rollout_swarm(np.array([-600.0, 0.0]), 0.2, 14.0, np.array([600.0, 0.0]), knots, **kw)
    fx, fy, fnd = rollout_swarm_fast(np.array([-600.0, 0.0]), 0.2, 14.0, np.array([600.0, 0.0]), knots, **kw)
    np.testing.assert_array_equal(nd, fnd)
    np.testing.assert_allclose(fx, xs[:, :fx.shape[1]], atol=1e-8)
    np.testing.assert_allclose(fy, ys[:, :fy.shape[1]], atol=1e-8)
    assert np.all(nd < 3000)  # bounded offsets: every candidate arrives


def test_pso_one_pass_evaluation_is_rollout_then_eq24():
    # the planner's compiled one-pass cost against the reference: paths stored, then eq. (24) in NumPy
    rng = np.random.default_rng(1)
    knots = offset_knots(rng.uniform(-1.0, 1.0, (12, 8)))
    start, goal = np.array([-600.0, 0.0]), np.array([600.0, 20.0])
    kw = dict(K=1.0, dt=0.1, capture_radius=5.0, n_max=1500, turn_rate_limit=0.3)
    t = np.arange(1501) * 0.1
    traffic = np.stack([np.stack([600 - 14 * t, 30 + 0 * t], axis=1), np.stack([0 * t, -500 + 12 * t], axis=1)], axis=1)
    traffic[1200:, 1] = np.nan  # the second intruder has left
    polys = PolygonSet([SQUARE, [(-200, -80), (-120, -90), (-150, 10)]])
    xs, ys, nd = rollout_swarm_fast(start, 0.1, 14.0, goal, knots, **kw)
    J, parts = eq24_cost(xs, ys, nd, goal, dt=0.1, R0=50.0, lam=100.0, traffic=traffic, polygons=polys)
    J2, parts2 = evaluate_swarm(start, 0.1, 14.0, goal, knots, R0=50.0, lam=100.0, traffic=traffic, polygons=polys,
                                **kw)
    assert np.all(parts["g_intruders"].sum(axis=1) > 0) or np.any(parts["g_obstacles"] > 0)
    np.testing.assert_array_equal(parts2["t_f"], parts["t_f"])
    np.testing.assert_array_equal(parts2["f"], parts["f"])
    np.testing.assert_array_equal(parts2["g_obstacles"], parts["g_obstacles"])
    np.testing.assert_allclose(parts2["g_intruders"], parts["g_intruders"], rtol=1e-13, atol=0)
    np.testing.assert_allclose(J2, J, rtol=1e-14, atol=0)


def test_pso_zero_offsets_fly_straight_and_cost_the_flight_time():
    xs, ys, nd = rollout_swarm_fast(np.array([0.0, 0.0]), 0.0, 10.0, np.array([1000.0, 0.0]),
                                    offset_knots(np.zeros((1, 4))), K=1.0, dt=0.1, capture_radius=5.0, n_max=2000)
    assert nd[0] == math.ceil(995.0 / 1.0 - 1e-9)
    J, parts = eq24_cost(xs, ys, nd, (1000.0, 0.0), dt=0.1, R0=50.0, lam=100.0)
    assert J[0] == pytest.approx(nd[0] * 0.1) and parts["f"][0] == 0.0


def test_eq24_terminal_and_separation_penalties():
    # a path that stops 30 m short of the goal (f = 30/10 - 1 = 2) next to a static intruder 25 m away
    T = 101
    xs = np.linspace(0.0, 970.0, T)[None, :]
    ys = np.zeros((1, T))
    nd = np.array([T - 1])
    traffic = np.stack([xs[0], np.full(T, 25.0)], axis=1)[:, None, :]  # keeps pace 25 m abeam
    J, parts = eq24_cost(xs, ys, nd, (1000.0, 0.0), dt=0.1, R0=50.0, lam=100.0, traffic=traffic)
    assert parts["f"][0] == pytest.approx(2.0)
    assert parts["g_intruders"][0, 0] == pytest.approx(0.5 * 10.0)
    assert J[0] == pytest.approx(10.0 + 100 * 2.0 + 100 * 5.0)


def test_eq24_obstacle_penalty_uses_the_signed_distance():
    polys = PolygonSet([SQUARE])
    xs = np.linspace(100.0, 300.0, 41)[None, :]
    ys = np.full_like(xs, 10.0)
    nd = np.array([40])
    _, parts = eq24_cost(xs, ys, nd, (1000.0, 0.0), dt=0.5, R0=50.0, lam=100.0, polygons=polys)
    sd = signed_distance(np.stack([xs[0, 1:], ys[0, 1:]], axis=1), SQUARE)
    assert parts["g_obstacles"][0, 0] == pytest.approx(np.sum(np.maximum(1 - sd / 50.0, 0)) * 0.5)


def test_pso_forecast_is_the_intruders_flight():
    sc = load_scenario("paper")
    res = simulate(sc, method="pso", seed=0)
    fc = forecast_traffic(sc, 0, res.guidance, seed=0, simulate=simulate)
    flown = res.positions[:, 1]
    ok = np.isfinite(flown[:, 0])
    np.testing.assert_allclose(fc.positions[: len(flown)][ok, 0], flown[ok], atol=1e-9)


def test_pso_flies_its_plan_and_counts_the_planning_time():
    sc = load_scenario("crossing")
    res = simulate(sc, method="pso", seed=2)
    rec = res.records[0]
    assert rec.evaluations == 30 * 21
    assert res.metrics()["compute_time_s"] >= rec.planning_time_s > 0
    assert res.flight_time == pytest.approx(rec.t_f)
    # replaying the planned offsets reproduces the flown path, bit for bit: the rollout is the flown
    # law (pso_follow_rate) with the engines' arc step
    law = PSO.from_parameters(sc.parameters)
    v = sc.vehicles[0]
    plan = PSOPlan(knots=offset_knots(rec.offsets)[0], R_start=float(np.hypot(*(v.goal - v.start))), cost=rec.cost)
    xs, ys, nd = rollout_swarm_fast(v.start, 0.0, v.speed, v.goal, plan.knots[None, :], K=1.0, dt=0.1,
                                    capture_radius=5.0, n_max=3000)
    np.testing.assert_array_equal(np.stack([xs[0], ys[0]], axis=1), res.positions[:, 0])
    assert law.command(own(*v.start, 0.0, goal=v.goal), Perception(), plan).memory is plan


def test_pso_seed_decides_the_swarm():
    sc = load_scenario("head-on")
    a = simulate(sc, method="pso", seed=4).records[0].offsets
    b = simulate(sc, method="pso", seed=4).records[0].offsets
    c = simulate(sc, method="pso", seed=5).records[0].offsets
    assert a == b and a != c


def test_pso_without_a_plan_uses_what_it_is_shown():
    world = Perception(polygons=PolygonSet([SQUARE]))
    c = PSO(n_iterations=3).command(own(goal=(600.0, 0.0)), world)
    assert c.record is not None and c.record.g_obstacles == [pytest.approx(0.0, abs=5.0)]
    assert isinstance(c.memory, PSOPlan)


def test_pso_parameters():
    with pytest.raises(TypeError, match="unknown"):
        PSO(particles=10)
    with pytest.raises(ValueError, match="max_offset"):
        PSO(max_offset=2.0)


def test_orca_decides_without_pyrvo_which_is_only_its_reference(monkeypatch):
    """The ORCA law is the compiled port of RVO2: with pyrvo unimportable it still decides, and turns off a
    head-on intruder as ORCA does (to its right, each side taking half); only `rvo2_velocity`, which drives
    RVO2 itself for the tests, asks for the extra, by name."""
    import sys

    from uavdaa.guidance.orca import ORCA, rvo2_velocity

    monkeypatch.setitem(sys.modules, "pyrvo", None)  # `import pyrvo` now raises ImportError
    law = ORCA(R0=50.0)
    law.prepare()
    world = intruders([[200.0, 1.0]], [[-14.0, 0.0]])
    cmd = law.command(own(), world)
    assert cmd.record.status == "resolving"
    assert cmd.record.target < -0.05  # away from the intruder, which sits just left of the track
    with pytest.raises(ImportError, match="pyrvo"):
        rvo2_velocity(law.params, own(), world, np.array([0]))
