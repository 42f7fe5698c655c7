"""The compiled port of RVO2's ORCA (`uavdaa.guidance.orca_kernel`) against RVO2 itself (pyrvo), a peer program.

Random own ships among random intruders, sparse and crowded (overlapping protected zones, where
RVO2 projects on the cut-off circle of one time step, and infeasible half-planes, where it falls
back to linearProgram3), with few and many neighbours, and among random convex and concave zones
(RVO2's obstacles, whose k-d tree splits edges), clockwise or not, with the own ship outside, on
and inside them: the port gives RVO2's new velocity (it computes in RVO2's single precision,
operation for operation), its obstacle neighbours and split vertices, and `ORCA.command` the
same decision through either.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

pyrvo = pytest.importorskip("pyrvo")

from uavdaa.geometry.angles import wrap_angle  # noqa: E402
from uavdaa.guidance.base import OwnState, PolygonSet, Perception  # noqa: E402
from uavdaa.guidance.orca import ORCA, rvo2_velocity  # noqa: E402
from uavdaa.guidance.orca_kernel import (obstacle_neighbors, orca_config, orca_decide,  # noqa: E402
                                        orca_new_velocity, orca_new_velocity_among, rvo2_obstacles)

coord = st.floats(-1.0, 1.0, allow_nan=False)
NO_ZONES = (np.empty(0), np.empty(0), np.zeros(1, dtype=np.int64), np.empty(0))


@st.composite
def cases(draw):
    m = draw(st.integers(0, 24))
    spread = draw(st.sampled_from([40.0, 120.0, 300.0]))  # 40 m: a crowd inside the protected radius
    law = ORCA(R0=draw(st.sampled_from([30.0, 50.0])), max_neighbors=draw(st.integers(1, 12)),
               time_horizon=draw(st.sampled_from([2.0, 10.0, 30.0])),
               recognition_range_intruder=draw(st.sampled_from([100.0, 250.0])),
               dt=draw(st.sampled_from([0.1, 0.5])))
    x0, y0 = draw(st.floats(-2000, 2000)), draw(st.floats(-2000, 2000))
    own = OwnState(position=np.array([x0, y0]), heading=draw(st.floats(-4.0, 4.0)),
                   speed=draw(st.sampled_from([10.0, 14.0, 20.0])),
                   goal=np.array([x0 + draw(st.floats(-900, 900)), y0 + draw(st.floats(-900, 900))]), time=0.0)
    rel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * spread
    vel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * 20.0
    return law, own, own.position + rel, vel


def _near(law, own, pos):
    rel = pos - own.position
    return np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) < law.params["recognition_range_intruder"])


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=cases())
def test_the_port_gives_rvo2s_new_velocity(case):
    law, own, pos, vel = case
    rel = (pos - own.position).astype(np.float32)
    d2 = rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]
    assume(len(np.unique(d2)) == len(d2))  # RVO2 breaks ties in distance by its kd-tree's order
    world = Perception(intruder_positions=pos, intruder_velocities=vel)
    nv, _ = rvo2_velocity(law.params, own, world, _near(law, own, pos))
    _, _, nx, ny, _, cnt = orca_decide(float(own.position[0]), float(own.position[1]), float(own.heading),
                                       float(own.speed), float(own.goal[0]), float(own.goal[1]), pos, vel,
                                       *NO_ZONES, orca_config(law.params))
    assert nx == pytest.approx(nv[0], abs=1e-9) and ny == pytest.approx(nv[1], abs=1e-9)
    assert cnt == len(_near(law, own, pos))


@pytest.mark.parametrize("radius,closing,infeasible", [(30.0, 0.9, True), (45.0, 0.9, True), (80.0, 0.9, True),
                                                       (200.0, 0.0, False)])
def test_the_port_takes_rvo2s_fallback_and_collision_branches_alike(radius, closing, infeasible):
    """A ring of eight intruders closing on the own ship from every side: inside the combined radius (RVO2
    projects on the cut-off circle of one time step) the half-planes do not intersect and linearProgram3
    decides, and still at 80 m; eight static intruders at 200 m (out of reach in the 10 s horizon) leave the
    half-planes intersecting."""
    law = ORCA(R0=50.0, max_neighbors=10)
    own = OwnState(position=np.zeros(2), heading=0.0, speed=14.0, goal=np.array([500.0, 0.0]), time=0.0)
    a = np.linspace(0, 2 * math.pi, 8, endpoint=False) + 0.1
    pos = radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    vel = -closing * 14.0 * np.stack([np.cos(a), np.sin(a)], axis=1)
    world = Perception(intruder_positions=pos, intruder_velocities=vel)
    nv, pref = rvo2_velocity(law.params, own, world, np.arange(8))
    _, _, nx, ny, status, _ = orca_decide(0.0, 0.0, 0.0, 14.0, 500.0, 0.0, pos, vel, *NO_ZONES,
                                          orca_config(law.params))
    assert (nx, ny) == pytest.approx(nv, abs=1e-9)
    if infeasible:
        assert status == 1 and math.hypot(nx - pref[0], ny - pref[1]) > 1.0  # ORCA moves off the preferred velocity
    f = np.float32
    *_, lp3 = orca_new_velocity(f(14.0), f(0.0), f(14.0), f(0.0), f(14.0), f(25.0), pos.astype(f), vel.astype(f),
                                f(25.0), f(250.0), 10, f(10.0), f(0.1))
    assert lp3 == infeasible


def test_the_law_decides_alike_through_the_port_and_through_pyrvo():
    """`ORCA.command` (the port) and RVO2 itself (pyrvo) without zones."""
    rng = np.random.default_rng(3)
    law = ORCA()
    for _ in range(50):
        own = OwnState(position=rng.uniform(-100, 100, 2), heading=float(rng.uniform(-3, 3)), speed=14.0,
                       goal=rng.uniform(-800, 800, 2), time=1.0)
        pos = own.position + rng.uniform(-200, 200, (6, 2))
        vel = rng.uniform(-14, 14, (6, 2))
        world = Perception(intruder_positions=pos, intruder_velocities=vel, intruder_ids=tuple("abcdef"))
        port = law.command(own, world)
        nv, pref = rvo2_velocity(law.params, own, world, _near(law, own, pos))
        target = math.atan2(nv[1], nv[0])
        assert port.record.target == pytest.approx(target, abs=1e-12)
        assert port.record.orca_speed == pytest.approx(math.hypot(*nv), abs=1e-12)
        assert port.heading_rate == pytest.approx(law.clamp(float(wrap_angle(target - own.heading)) / 0.1),
                                                  abs=1e-9)
        assert port.record.neighbours == tuple("abcdef"[q] for q in _near(law, own, pos))


@st.composite
def polygons(draw, cx, cy):
    """A simple polygon around (cx, cy): its vertices at sorted angles, on one circle (convex) or at
    random radii (concave, mostly), counter-clockwise or clockwise."""
    n = draw(st.integers(3, 9))
    a = np.sort(np.array([draw(st.floats(0.0, 2 * math.pi, exclude_max=True)) for _ in range(n)]))
    assume(np.all(np.diff(a) > 1e-3) and a[0] + 2 * math.pi - a[-1] > 1e-3)
    if draw(st.booleans()):
        r = np.full(n, draw(st.floats(20.0, 120.0)))
    else:
        r = np.array([draw(st.floats(10.0, 120.0)) for _ in range(n)])
    v = np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], axis=1)
    return v if draw(st.booleans()) else v[::-1]


@st.composite
def zone_cases(draw):
    """An own ship among 1-4 zones close to it (some overlapping, some out of recognition) and 0-8 intruders."""
    law = ORCA(R0=draw(st.sampled_from([30.0, 50.0])), max_neighbors=draw(st.integers(1, 10)),
               time_horizon_obstacles=draw(st.sampled_from([2.0, 5.0, 20.0])),
               recognition_range_intruder=draw(st.sampled_from([100.0, 250.0])),
               dt=draw(st.sampled_from([0.1, 0.5])))
    x0, y0 = draw(st.floats(-2000, 2000)), draw(st.floats(-2000, 2000))
    spread = draw(st.sampled_from([60.0, 150.0, 400.0]))
    n_zones = draw(st.integers(1, 4))
    zones = [draw(polygons(x0 + spread * draw(coord), y0 + spread * draw(coord))) for _ in range(n_zones)]
    own = OwnState(position=np.array([x0, y0]), heading=draw(st.floats(-4.0, 4.0)),
                   speed=draw(st.sampled_from([10.0, 14.0, 20.0])),
                   goal=np.array([x0 + draw(st.floats(-900, 900)), y0 + draw(st.floats(-900, 900))]), time=0.0)
    m = draw(st.integers(0, 8))
    rel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * 200.0
    vel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * 20.0
    return law, own, PolygonSet(zones, recognition_factor=draw(st.sampled_from([1.0, 3.0]))), own.position + rel, vel


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(case=zone_cases())
def test_the_port_gives_rvo2s_new_velocity_among_zones(case):
    """`ORCA.command`'s decision among zones (the port) is RVO2's: pyrvo with the zones as obstacles."""
    law, own, zones, pos, vel = case
    rel = (pos - own.position).astype(np.float32)
    d2 = rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]
    assume(len(np.unique(d2)) == len(d2))  # RVO2 breaks ties in distance by its agent kd-tree's order
    world = Perception(intruder_positions=pos, intruder_velocities=vel, polygons=zones)
    obstacles = law.zone_obstacles(own, world)
    nv, _ = rvo2_velocity(law.params, own, world, _near(law, own, pos), obstacles)
    port = law.command(own, world)
    assert port.record.orca_speed == pytest.approx(math.hypot(*nv), abs=1e-9)
    if math.hypot(*nv) > 1e-6:
        assert port.record.target == pytest.approx(math.atan2(nv[1], nv[0]), abs=1e-12)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(case=zone_cases())
def test_the_port_builds_rvo2s_obstacles_and_finds_its_obstacle_neighbours(case):
    """The obstacle vertices after RVO2's k-d tree has split edges (their number, points, the edges'
    links), and the obstacle neighbours of the own ship in RVO2's order (pyrvo's ids), and its velocity
    among the zones alone."""
    law, own, zones, _, _ = case
    world = Perception(polygons=zones)
    obstacles = law.zone_obstacles(own, world)
    assume(obstacles)
    p = law.params
    r, V, tho = 0.5 * p["R0"], float(own.speed), p["time_horizon_obstacles"]
    vel = (V * math.cos(own.heading), V * math.sin(own.heading))
    g = own.goal - own.position
    dg = math.hypot(*g)
    pref = (V * g[0] / dg, V * g[1] / dg) if dg > 1.0 else (0.0, 0.0)
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(p["dt"])
    sim.add_agent((0.0, 0.0), p["recognition_range_intruder"], p["max_neighbors"], p["time_horizon"], tho, r, V, vel)
    sim.set_agent_pref_velocity(0, pref)
    for verts in obstacles:
        sim.add_obstacle(verts)
    sim.process_obstacles()
    sim.do_step()
    f = np.float32
    x = np.array([a for verts in obstacles for a, _ in verts], dtype=f)
    y = np.array([b for verts in obstacles for _, b in verts], dtype=f)
    off = np.cumsum([0] + [len(verts) for verts in obstacles]).astype(np.int64)
    pt, _, nxt, prv, _, node_v, node_l, node_r = rvo2_obstacles(x, y, off)
    assert len(pt) == sim.get_num_obstacle_vertices()
    for k in range(len(pt)):
        assert tuple(map(float, pt[k])) == sim.get_obstacle_vertex(k).to_tuple()
        assert nxt[k] == sim.get_next_obstacle_vertex(k) and prv[k] == sim.get_prev_obstacle_vertex(k)
    reach = f(tho) * f(V) + f(r)
    nbrs = obstacle_neighbors(pt, nxt, node_v, node_l, node_r, reach * reach)
    assert nbrs.tolist() == [sim.get_agent_obstacle_neighbor(0, k)
                             for k in range(sim.get_agent_num_obstacle_neighbors(0))]
    none = np.empty((0, 2), f)
    nx, ny, _ = orca_new_velocity_among(f(vel[0]), f(vel[1]), f(pref[0]), f(pref[1]), f(V), f(r), none, none, f(r),
                                        f(p["recognition_range_intruder"]), p["max_neighbors"], f(p["time_horizon"]),
                                        f(p["dt"]), x, y, off, f(tho))
    assert (float(nx), float(ny)) == sim.get_agent_velocity(0).to_tuple()


def test_the_neighbour_edges_are_those_within_reach_seen_from_outside():
    """The k-d tree's query against brute force over the edges (in double precision): the edges the
    agent at the origin sees from their outer (right) side within the reach, nearest first; the
    zones' far edges and the edges out of reach are not neighbours."""
    f = np.float32
    rng = np.random.default_rng(5)
    for _ in range(200):
        a = np.sort(rng.uniform(0, 2 * math.pi, 6))
        hexagon = rng.uniform(-300, 300, 2) + 60 * np.stack([np.cos(a), np.sin(a)], 1)
        notch = rng.uniform(-300, 300, 2) + np.array([[0, 0], [80, 0], [80, 80], [40, 20], [0, 80.0]])  # concave
        verts = np.concatenate([hexagon, notch])
        pt, _, nxt, _, _, node_v, node_l, node_r = rvo2_obstacles(verts[:, 0].astype(f), verts[:, 1].astype(f),
                                                                  np.array([0, 6, 11]))
        got = obstacle_neighbors(pt, nxt, node_v, node_l, node_r, f(150.0) * f(150.0)).tolist()
        dist = {}
        for k in range(len(pt)):
            a, e = pt[k].astype(float), (pt[nxt[k]] - pt[k]).astype(float)
            t = min(1.0, max(0.0, float(-a @ e / (e @ e))))
            d = math.hypot(*(a + t * e))
            outside = a[0] * e[1] - a[1] * e[0] < 0.0  # the origin is right of the edge
            assert abs(d - 150.0) > 1e-3 and abs(a[0] * e[1] - a[1] * e[0]) > 1e-3  # no case on a rim or a line
            if outside and d < 150.0:
                dist[k] = d
        assert sorted(got) == sorted(dist)
        d = [dist[k] for k in got]  # nearest first (two edges at a shared vertex tie in single precision)
        assert all(later > earlier - 1e-4 for earlier, later in zip(d, d[1:]))


def test_a_zone_ahead_turns_the_own_ship_as_rvo2_does():
    """Straight at a square zone 60 m ahead (within 5 s at 14 m/s plus R0 / 2), alone: ORCA leaves the
    preferred velocity for the zone (the obstacle line binds) and the port's velocity is RVO2's."""
    law = ORCA()
    own = OwnState(position=np.zeros(2), heading=0.0, speed=14.0, goal=np.array([800.0, 0.0]), time=0.0)
    zone = PolygonSet([[[60.0, -40.0], [140.0, -40.0], [140.0, 40.0], [60.0, 40.0]]])
    world = Perception(polygons=zone)
    nv, pref = rvo2_velocity(law.params, own, world, np.arange(0), law.zone_obstacles(own, world))
    cmd = law.command(own, world)
    assert cmd.record.status == "resolving" and math.hypot(nv[0] - pref[0], nv[1] - pref[1]) > 1.0
    assert cmd.record.target == pytest.approx(math.atan2(nv[1], nv[0]), abs=1e-12)
    assert law.command(own, Perception()).record.status == "clear"
