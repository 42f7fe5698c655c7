"""The squeeze rule: with every heading blocked, DGC keeps the zones and gives up intruder margin first."""
import math
from multiprocessing import Pool

import numpy as np
import pytest

from uavdaa import load_scenario
from uavdaa.geometry import arc_contains
from uavdaa.guidance import DGC, OwnState, Perception, PolygonSet
from uavdaa.guidance.blocked import polygon_blocked_arc
from uavdaa.scenario.squeeze import squeeze_scenario
from uavdaa.sim.fleet import simulate_fleet

R0 = 50.0
ZONE = np.array([[-200.0, -60.0], [200.0, -60.0], [200.0, -300.0], [-200.0, -300.0]])
OWN = OwnState(position=np.zeros(2), heading=0.0, speed=14.0, goal=np.array([600.0, 0.0]))
# two or three intruders within their protected radii north of the own ship, a zone 60 m south
SQUEEZES = [
    ([[70.0, 40.0], [-70.0, 50.0]], [[-12.0, -6.0], [12.0, -6.0]]),
    ([[90.0, 30.0], [-40.0, 80.0]], [[-14.0, 0.0], [8.0, -10.0]]),
    ([[100.0, 20.0], [-20.0, 90.0], [-100.0, 10.0]], [[-14.0, 0.0], [0.0, -14.0], [14.0, 0.0]]),
]


def _world(pos, vel, polygons=(ZONE,)):
    return Perception(polygons=PolygonSet(list(polygons), [f"zone{j}" for j in range(len(polygons))]),
                      intruder_positions=np.array(pos), intruder_velocities=np.array(vel),
                      intruder_sigma=np.full(len(pos), 50.0), intruder_ids=tuple(f"i{k}" for k in range(len(pos))))


@pytest.mark.parametrize("pos, vel", SQUEEZES)
def test_a_squeeze_keeps_the_zone_and_gives_up_intruder_margin(pos, vel):
    w = _world(pos, vel)
    before = DGC(squeeze="nearest").command(OWN, w).record
    assert before.status in ("escape", "inside") and before.arcs == [(-math.pi, math.pi)]
    after = DGC().command(OWN, w).record
    assert after.status == "resolving"
    # the heading aimed at keeps R0 from the zone (it lies outside the zone's band, eqs. 7-8)
    assert not any(arc_contains(a, after.target) for a in polygon_blocked_arc(OWN.position, ZONE, R0))
    # and it is free of the yielded intruder bands
    assert not any(arc_contains(a, after.target) for a in after.arcs)
    rp0, rp = np.asarray(before.protected_radius), np.asarray(after.protected_radius)
    assert np.all(rp <= rp0 + 1e-9)
    if np.any(rp < R0 - 1e-9):
        # below R0 only once the probability margin of every intruder is gone: one common radius
        np.testing.assert_allclose(rp, rp[0])
    else:
        # the probability growth of eq. (6) is given up in the same proportion for every intruder
        f = (rp - R0) / (rp0 - R0)
        np.testing.assert_allclose(f, f[0], atol=1e-9)


def test_zones_alone_leaving_no_heading_escape_from_a_zone():
    sq = np.array([[-20, -20], [20, -20], [20, 20], [-20, 20]], float)
    ring = [sq + np.array([60 * math.cos(a), 60 * math.sin(a)]) for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)]
    w = _world([[30.0, 170.0]], [[0.0, -14.0]], ring)
    c = DGC().command(OWN, w).record
    assert c.status in ("escape", "inside")
    assert c.defining_object.startswith("zone")
    assert DGC(squeeze="nearest").command(OWN, w).record.status in ("escape", "inside")


def test_squeeze_parameter_is_checked():
    with pytest.raises(ValueError, match="squeeze"):
        DGC(squeeze="zones")


def test_generator_is_seeded_and_valid():
    a = squeeze_scenario(np.random.default_rng(7))
    assert a == squeeze_scenario(np.random.default_rng(7))
    assert a != squeeze_scenario(np.random.default_rng(8))
    for k in range(30):
        d = squeeze_scenario(np.random.default_rng(k))
        sc = load_scenario(d)  # validated: no start or goal inside a zone
        assert 6 <= len(sc.obstacles) <= 9
        assert 2 <= len(sc.vehicles) - 1 <= 3
        assert sc.parameters.sensor.sigma == 50.0
        assert len({len(o.vertices) for o in sc.obstacles}) >= 2  # mixed shapes


def fly_squeeze(k, seed=0, mode="keep-zones"):
    """(zone separation, intruder separation, side switches, arrived) of generated squeeze k."""
    ss = np.random.SeedSequence([seed, k])
    res = simulate_fleet(squeeze_scenario(np.random.default_rng(ss.spawn(1)[0])), seed=int(ss.generate_state(1)[0]),
                         law_overrides={"squeeze": mode})
    m = res.metrics()
    return m["min_separation_obstacles_m"], m["min_separation_vehicles_m"], m["side_switches"], m["arrived"]


def _check(results, live_locks=()):
    zone = np.array([r[0] for r in results])
    assert zone.min() >= R0 - 0.5, (int(zone.argmin()), zone.min())
    assert [k for k, r in enumerate(results) if not r[3]] == list(live_locks)


def test_generated_squeezes_keep_R0_from_the_zones():
    _check([fly_squeeze(k, seed=1) for k in range(50)])


@pytest.mark.slow
def test_a_thousand_generated_squeezes_keep_R0_from_the_zones():
    # squeeze 31 never arrives, with or without the rule: the known live-lock at a channel mouth
    # (docs/algorithm.md), circling 18 times at 50.08 m from the zones with no side switch
    with Pool(2) as pool:
        _check(pool.map(fly_squeeze, range(1000), chunksize=8), live_locks=[31])


@pytest.mark.parametrize("pos, vel", SQUEEZES)
def test_the_record_says_how_much_margin_the_squeeze_gave_up(pos, vel):
    """``given_up`` is the g of the radii flown: Rp(g) = Rp - g (Rp - R0) up to g = 1, then R0 (2 - g)
    (docs/algorithm.md, "When every heading is blocked"), a multiple of 2 / 2^7 (the bisection's)."""
    w = _world(pos, vel)
    rp0 = np.asarray(DGC(squeeze="nearest").command(OWN, w).record.protected_radius)
    after = DGC().command(OWN, w).record
    g = after.given_up
    assert after.squeezed and 0.0 < g <= 2.0 and math.isclose(g * 64, round(g * 64))
    want = rp0 - g * (rp0 - R0) if g <= 1.0 else np.full(rp0.shape, R0 * (2.0 - g))
    np.testing.assert_allclose(after.protected_radius, want, rtol=1e-12)


def test_squeezed_is_every_heading_blocked_as_the_law_without_the_rule_sees_it():
    """Along a generated squeeze (encounter 828, the traced one), at every own-ship decision: the
    record says ``squeezed`` exactly when the law without the squeeze rule (``squeeze='nearest'``),
    on the same perception and memory, finds every heading blocked."""
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.engine import Simulation

    ss = np.random.SeedSequence([0, 828])  # examples/dgc_squeeze.py's encounter 828
    sc = scenario_from_dict(squeeze_scenario(np.random.default_rng(ss.spawn(1)[0])))
    sim = Simulation(sc, seed=int(ss.generate_state(1)[0]))
    nearest = DGC.from_parameters(sc.parameters, squeeze="nearest")
    both = [0, 0]
    while not sim.done:
        world = sim.perceive()[0]
        own = sim.own_state(0)
        rec = sim.laws[0].command(own, world, sim.memory[0]).record
        blocked = nearest.command(own, world, sim.memory[0]).record.status in ("escape", "inside")
        assert rec.squeezed == blocked
        both[blocked] += 1
        sim.step()
    assert both[0] > 0 and both[1] > 0
