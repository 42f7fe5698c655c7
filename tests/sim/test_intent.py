"""Intent sharing, departures and the utm:DENSITY built-in in the step loop; the fleet stepper's refusals."""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.scenario.builtin import utm
from uavdaa.scenario.io import load_scenario
from uavdaa.scenario.model import scenario_from_dict
from uavdaa.sim import simulate
from uavdaa.sim.engine import Simulation
from uavdaa.sim.fleet import fleet_unsupported
from uavdaa.sim.intent import IntentNetwork


def _coop(spec="head-on", law="dgc", **params):
    ov = [f"vehicles.{i}.{k}" for i in range(2) for k in ("cooperative=true", f"guidance={law}", "sees=all")]
    ov += [f"parameters.intent.{k}={v}" for k, v in params.items()]
    return load_scenario(spec, overrides=ov)


def test_a_law_that_ignores_intent_flies_bit_identically_with_sharing_and_loss():
    # the loss draws have their own stream: the sensor noise, hence the flight, is the same
    plain = load_scenario("head-on", overrides=["vehicles.1.guidance=dgc", "vehicles.1.sees=all"])
    a = simulate(plain, seed=4)
    b = simulate(_coop(loss=0.5, latency_s=0.7), seed=4)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.commands, b.commands)


def test_scenario_without_the_new_keys_reads_back_unchanged():
    d = load_scenario("head-on").to_dict()
    assert "intent" not in d["parameters"]
    assert all("cooperative" not in v and "departure" not in v for v in d["vehicles"])
    sc = _coop(loss=0.2)
    d2 = sc.to_dict()
    assert d2["parameters"]["intent"]["loss"] == 0.2 and d2["vehicles"][0]["cooperative"] is True
    assert scenario_from_dict(d2).parameters.intent == sc.parameters.intent


@pytest.mark.parametrize("bad, where", [
    ("parameters.intent.loss=1.5", "parameters.intent.loss"),
    ("parameters.intent.rate_hz=0", "parameters.intent.rate_hz"),
    ("parameters.intent.on_change=3", "parameters.intent.on_change"),
    ("vehicles.1.cooperative=3", "vehicles[1].cooperative"),
    ("vehicles.0.departure=5", "vehicles[0].departure"),
    ("vehicles.1.departure=-1", "vehicles[1].departure"),
])
def test_bad_intent_and_departure_fields_are_named(bad, where):
    from uavdaa.scenario.model import ScenarioError

    with pytest.raises(ScenarioError, match=where.replace("[", r"\[").replace("]", r"\]")):
        load_scenario("head-on", overrides=[bad])


def test_network_rate_latency_and_loss():
    sc = _coop(rate_hz=2.0, latency_s=0.35, loss=0.0)
    net = IntentNetwork(sc, seed=0)
    assert (net.period, net.delay) == (5, 4)  # 0.5 s at dt 0.1; 0.35 s rounded up to 4 steps
    pos = np.array([[0.0, 0.0], [100.0, 0.0]])
    for k in range(4):
        net.tick(k, pos, np.array([14.0, 14.0]), np.array([True, True]))
        assert np.isinf(net.view(0, [1], k * 0.1).take([0]).age[0])  # broadcast at 0, due at step 4
    net.tick(4, pos, np.array([14.0, 14.0]), np.array([True, True]))
    v = net.view(0, [1], 0.4).take([0])
    assert math.isclose(v.age[0], 0.4) and v.shares[0] and np.allclose(v.position[0], [100.0, 0.0])
    # loss: the share of receptions lost is the loss probability (binomial, 5 sigma)
    lossy = IntentNetwork(_coop(loss=0.3), seed=1)
    for k in range(0, 20000, lossy.period):
        lossy.tick(k, pos, np.array([14.0, 14.0]), np.array([True, True]))
    n = lossy.broadcasts  # each broadcast has one receiver here
    assert abs(lossy.lost / n - 0.3) < 5 * math.sqrt(0.3 * 0.7 / n)


def test_a_broadcast_says_whether_its_sender_was_squeezed_since_the_last_one():
    """The squeezed flag of a message is the OR of its sender's decisions since the previous broadcast
    (a squeeze between two broadcasts is not missed), and each broadcast starts afresh."""
    from types import SimpleNamespace

    net = IntentNetwork(_coop(rate_hz=1.0, on_change="false"), seed=0)  # periodic broadcasts only
    pos, speed, active = np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([14.0, 14.0]), np.array([True, True])
    squeezed_at = {3, 4, 25}  # steps at which vehicle 1's decision is squeezed
    said = {}
    for k in range(40):
        net.tick(k, pos, speed, active)
        if k % net.period == 0:
            said[k] = bool(net.view(0, [1], k * 0.1).take([0]).squeezed[0])
        rec = SimpleNamespace(status="resolving", side="left", target=0.3, defining_object=None,
                              squeezed=k in squeezed_at)
        net.decided(1, rec)
    assert said == {0: False, 10: True, 20: False, 30: True}


# four vehicles of utm:5 (seed 0) as they flew at t = 379 s with the rule before (`squeezed_intent='trust'`),
# beside nfz_west and hangars of the tile at (-625, -1875): (id, start, heading_deg, goal), in filing order
_UTM5_SQUEEZE = (("uav176", [-740.18, -1467.89], -15.21, [-2252.346, -2426.548]),
                 ("uav309", [-855.51, -1437.42], 22.93, [1420.194, -1409.199]),
                 ("uav329", [-678.32, -1499.62], 85.48, [-765.964, -1087.382]),
                 ("uav352", [-802.84, -1437.6], -37.23, [92.783, -2118.241]))


def test_a_squeezed_cluster_of_utm5_keeps_separation_when_the_squeeze_is_announced():
    """The cluster of the utm:5 trace (docs/algorithm.md, "A squeezed sender says so"), flown anew for
    12 s among the zones of utm:5: with the rule before (the squeeze flag ignored, 'trust', periodic
    broadcasts) uav176, squeezed (intruder margin given up), passes uav329 inside 0.98 R0; with its
    receivers treating it as non-cooperative ('sensed'), periodic or by default also broadcasting on
    each change, the fleet keeps 0.98 R0. Clear senders are predicted along their plan line
    (``clear_intent`` 'plan'), as when the cluster was traced. Separation is judged on the flown
    positions; both engines fly each bit for bit (dense sensing)."""
    from uavdaa.sim.fleet import simulate_fleet

    d = utm(5)
    d["parameters"]["time_limit"] = 12.0
    d["vehicles"] = [{"id": i, "start": s, "goal": g, "speed": 14.0, "heading_deg": h, "guidance": "dgc-coop",
                      "sees": "all", "cooperative": True} for i, s, h, g in _UTM5_SQUEEZE]
    lows, recs = {}, {}
    for mode, on_change in (("trust", False), ("sensed", False), ("sensed", True)):
        d["parameters"]["intent"] = {"on_change": on_change}
        sc = scenario_from_dict(d)
        flo = {"dgc-coop": {"squeezed_intent": mode, "clear_intent": "plan"}}
        e = simulate(sc, seed=0, engine="step", fleet_law_overrides=flo)
        f = simulate_fleet(sc, seed=0, sensing="dense", record=True, fleet_law_overrides=flo)
        np.testing.assert_array_equal(f.positions, e.positions)
        P = e.positions
        lows[mode, on_change] = min(float(np.nanmin(np.hypot(*(P[:, a] - P[:, b]).T))) for a in range(4)
                                    for b in range(a + 1, 4))
        recs[mode, on_change] = e.records
    R0 = sc.parameters.R0
    assert lows["trust", False] < 0.98 * R0 <= min(lows["sensed", False], lows["sensed", True])
    assert any(r.squeezed for r in recs["trust", False])  # uav176 gave up intruder margin
    assert any("squeezed" in r.treatment.values() for r in recs["sensed", False])  # and heard the others' squeezes


@pytest.mark.parametrize("latency", [0.0, 0.35])
def test_on_change_a_sender_broadcasts_when_its_resolution_changes(latency):
    """With ``on_change`` a message goes out at the first tick at which the sender's resolution
    (resolving, side, defining vehicle) or squeeze no longer matches its latest message, besides every
    period; without it only on the period. Received ``latency`` later (rounded up to steps)."""
    from types import SimpleNamespace

    pos, speed, active = np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([14.0, 14.0]), np.array([True, True])
    # vehicle 1's decisions by step: clear until 3, left against vehicle 0 from 3, right from 6, squeezed at 13
    plan = {k: ("clear", None, False) for k in range(3)}
    plan.update({k: ("resolving", "left", False) for k in range(3, 6)})
    plan.update({k: ("resolving", "right", k == 13) for k in range(6, 30)})
    heard = {}
    for on_change in (False, True):
        net = IntentNetwork(_coop(rate_hz=1.0, latency_s=latency, on_change=str(on_change).lower()), seed=0)
        stamps = []
        for k in range(30):
            net.tick(k, pos, speed, active)
            st = net.r_stamp[0, 1]
            if np.isfinite(st) and (not stamps or stamps[-1] != round(st, 6)):
                stamps.append(round(st, 6))
            status, side, sq = plan[k]
            net.decided(1, SimpleNamespace(status=status, side=side, target=0.2, defining_object="uav0" if side else None,
                                           squeezed=sq))
        heard[on_change] = stamps
    assert heard[False] == [0.0, 1.0, 2.0]
    # a decision is broadcast at the next step's tick: left decided at 3, right at 6, squeezed at 13
    assert heard[True] == [0.0, 0.4, 0.7, 1.0, 1.4, 2.0]


@settings(max_examples=25, deadline=None)
@given(steps=st.lists(st.floats(-0.4, 0.4), min_size=10, max_size=60), error=st.sampled_from([0.0, 1.0, 3.0, 8.0]),
       speed=st.floats(5.0, 30.0), rate=st.sampled_from([0.5, 1.0, 2.0]), aim0=st.floats(-math.pi, math.pi))
def test_a_resolving_sender_whose_aim_sweeps_is_heard_when_the_aim_has_moved_by_the_bound(steps, error, speed, rate,
                                                                                          aim0):
    """A sender resolving on one side against one vehicle, its aim moving by ``steps`` (rad per step), is
    re-broadcast at exactly the steps at which the points reached after one period flown at its speed on
    the aim of its latest message and on its aim now are further apart than ``aim_error_m`` (replayed
    by brute force on the positions), besides every period; with ``aim_error_m`` null, only on the period
    and when it starts resolving."""
    from types import SimpleNamespace

    pos, active = np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([True, True])
    vel = np.array([speed, speed])
    aims = aim0 + np.cumsum(steps)
    heard = {}
    for key in (error, None):
        over = {"rate_hz": rate, "aim_error_m": "null" if key is None else key}
        net = IntentNetwork(_coop(**over), seed=0)
        sent = []
        for k in range(len(aims)):
            net.tick(k, pos, vel, active)
            if np.isfinite(net.r_stamp[0, 1]) and (not sent or sent[-1] != round(net.r_stamp[0, 1] / net.dt)):
                sent.append(round(net.r_stamp[0, 1] / net.dt))
            net.decided(1, SimpleNamespace(status="resolving", side="left", target=float(aims[k]),
                                           defining_object="uav0", squeezed=False))
        heard[key] = sent
    period = max(1, round(1.0 / (rate * 0.1)))
    T = period * 0.1
    expect, last = [], None  # the brute-force replay: what the last message said against the decision of k - 1
    for k in range(len(aims)):
        now = aims[k - 1] if k > 0 else None
        if k % period == 0 or last is None:  # on the period, or the first message that says resolving
            fire = True
        else:
            gap = speed * T * np.array([math.cos(now) - math.cos(last), math.sin(now) - math.sin(last)])
            fire = float(np.hypot(*gap)) > error
        if fire:
            expect.append(k)
            last = now
    assert heard[error] == expect
    # null: on the period and when it starts resolving (step 1) only
    assert heard[None] == [k for k in range(len(aims)) if k % period == 0 or k == 1]


def _reference_network(coop, period, delay, loss, rng, steps, active):
    """The network as written before it was compiled (a FIFO of broadcasts, NumPy draws): the
    stamps each receiver holds after every step."""
    n = len(coop)
    r_stamp = np.full((n, n), -np.inf)
    pending = []
    out = []
    lost = 0
    for k in range(steps):
        if k % period == 0:
            senders = np.flatnonzero(coop & active[k])
            if senders.size:
                got = np.broadcast_to(coop[:, None], (n, senders.size)).copy()
                got[senders, np.arange(senders.size)] = False
                if loss > 0.0:
                    drop = rng.random((n, senders.size)) < loss
                    lost += int((drop & got).sum())
                    got &= ~drop
                pending.append((k + delay, senders, k * 0.1, got))
        while pending and pending[0][0] <= k:
            _, senders, stamp, got = pending.pop(0)
            r, c = np.nonzero(got)
            r_stamp[r, senders[c]] = stamp
        out.append(r_stamp.copy())
    return out, lost


@pytest.mark.parametrize("rate, latency, loss", [(10.0, 0.0, 0.3), (2.0, 1.0, 0.5), (1.0, 0.35, 0.0), (0.5, 3.0, 0.2)])
def test_compiled_network_delivers_as_the_fifo_reference(rate, latency, loss):
    n = 5
    d = {"format": "uavdaa-scenario/1", "name": "t",
         "parameters": {"intent": {"rate_hz": rate, "latency_s": latency, "loss": loss, "on_change": False}},
         "vehicles": [{"id": f"v{i}", "start": [100.0 * i, 0.0], "goal": [100.0 * i, 900.0], "speed": 14.0,
                       "cooperative": i != 2} for i in range(n)]}
    sc = scenario_from_dict(d)
    net = IntentNetwork(sc, seed=7)
    act_rng = np.random.default_rng(0)
    steps = 120
    active = act_rng.random((steps, n)) < 0.8
    pos = np.zeros((n, 2))
    ref, lost = _reference_network(net.coop, net.period, net.delay, loss, IntentNetwork(sc, seed=7).rng, steps,
                                   active)
    for k in range(steps):
        net.tick(k, pos, np.full(n, 14.0), active[k])
        held = np.where(np.isfinite(net.r_stamp), net.r_stamp, -np.inf)
        np.testing.assert_array_equal(held, ref[k], err_msg=f"step {k}")
    assert net.lost == lost


def test_fleet_stepper_flies_cooperative_and_departures_and_refuses_what_it_cannot():
    assert fleet_unsupported(_coop(law="dgc-coop")) is None
    dep = load_scenario("head-on", overrides=["vehicles.1.departure=10"])
    assert fleet_unsupported(dep) is None
    assert simulate(_coop(law="dgc-coop"), engine="auto", record_decisions=False).engine == "fleet"
    pso = load_scenario("head-on", overrides=["vehicles.1.departure=10", "vehicles.1.guidance=pso"])
    assert "PSO with a departure time" in fleet_unsupported(pso)
    exact = _coop(law="dgc-coop")
    assert "probability 'exact'" in fleet_unsupported(exact, fleet_law_overrides={"dgc-coop": {"probability": "exact"}})


def test_a_vehicle_is_in_the_air_from_its_departure_to_its_arrival():
    sc = load_scenario("crossing", overrides=["vehicles.1.departure=12.5", "vehicles.1.sees=all"])
    sim = Simulation(sc, seed=0)
    seen = []
    while not sim.done:
        seen.append(bool(sim.active[1]))
        sim.step()
    first = seen.index(True)
    assert first == 125  # activated at the end of the step that reaches t = 12.5 s
    v = sc.vehicles[1]
    straight = (math.dist(v.start, v.goal) - sc.parameters.capture_radius) / v.speed
    assert sim.arrived_at[1] - 12.5 == pytest.approx(straight, abs=0.2)  # flies straight: nothing in its way


def test_utm_is_deterministic_and_holds_its_density():
    a, b = utm(4.0, seed=3, window=60.0, side=2000.0), utm(4.0, seed=3, window=60.0, side=2000.0)
    assert a == b
    assert a != utm(4.0, seed=4, window=60.0, side=2000.0)
    sc = scenario_from_dict(a)
    dep = np.array([v.departure for v in sc.vehicles])
    assert np.all(np.diff(dep) >= 0) and dep.max() <= 60.0
    assert int((dep == 0).sum()) == round(4.0 * 4.0)  # in the air at t = 0: density x area
    starts = np.array([v.start for v in sc.vehicles])[dep == 0]
    d = np.hypot(*(starts[:, None] - starts[None]).transpose(2, 0, 1))
    assert d[np.triu_indices(len(starts), 1)].min() >= 2 * sc.parameters.R0
    assert np.all(np.abs(np.array([v.goal for v in sc.vehicles])) <= 1000.0)
    sim = Simulation(sc, seed=0, record_decisions=False)
    assert int(sim.active.sum()) == 16


def test_utm_name_and_options():
    sc = load_scenario("utm:2,size=2,window=30,zones=none,seed=5")
    assert sc.name == "utm-2-2km-seed5" and not sc.obstacles
    from uavdaa.errors import ValidationError

    with pytest.raises(ValidationError, match="bad option"):
        load_scenario("utm:2,colour=red")
    with pytest.raises(ValidationError, match="DENSITY"):
        load_scenario("utm:dense")


def test_the_reciprocal_rule_flies_alike_on_both_engines(monkeypatch):
    """The stand-on vehicle (v0, first filed) is made to broadcast that it resolves against v1 on
    one side, then the other; v1 takes that side where its own choice differs (DGCCoop._forced),
    and the fleet stepper, whose compiled step runs the same rule, flies step for step alike."""
    from uavdaa.guidance.dgc_coop import DGCCoop
    from uavdaa.sim.fleet import FleetStepper

    forced = []
    orig = DGCCoop._forced
    monkeypatch.setattr(DGCCoop, "_forced", lambda self, *a: forced.append(a[2]) or orig(self, *a))
    sc = _coop(law="dgc-coop", latency_s=0.3, loss=0.1)
    for their_side in (1, -1):
        sim = Simulation(sc, seed=2, record_decisions=False)
        st = FleetStepper(sc, seed=2, sensing="dense")
        while not sim.done:
            # from step 1: the step loop's tick of step 0 ran when it was made (to reset the laws), the
            # fleet stepper's runs in its first step
            for net, head in ((sim.intent, sim.heading), (st.intent, st.heading)) if sim.k > 0 else ():
                net.res_resolving[0], net.res_side[0], net.res_aim[0], net.res_defining[0] = (True, their_side,
                                                                                              head[0], 1)
            sim.step()
            st.step()
            np.testing.assert_array_equal(st.pos, sim.pos, err_msg=f"side {their_side}, step {sim.k}")
        assert st.done
        np.testing.assert_array_equal(st.arrived_at, sim.arrived_at)
    assert forced and set(forced) <= {1, -1}


def test_utm_ed269_zones_tile_the_published_sample():
    from uavdaa.scenario.importers.zones import read_ed269

    sample = read_ed269(Path(__file__).resolve().parents[1] / "data" / "geozones" / "cis_source_sample_ed269.json")
    zone = np.array(sample.obstacles[0]["vertices"])
    sc = load_scenario("utm:3,size=2,window=20,zones=ed269,seed=1")
    assert sc.name == "utm-3-2km-seed1-ed269"
    a = utm(3.0, seed=1, window=20.0, side=2000.0, zones="ed269")
    assert a == utm(3.0, seed=1, window=20.0, side=2000.0, zones="ed269")  # deterministic from the seed
    assert a["vehicles"] != utm(3.0, seed=2, window=20.0, side=2000.0, zones="ed269")["vehicles"]
    assert len(sc.obstacles) == 4  # 2 x 2 tiles over 2 km at 1250 m
    centres = set()
    for o in sc.obstacles:
        assert o.restriction == "REQ_AUTHORISATION"
        shift = np.asarray(o.vertices) - zone  # each tile is the sample zone, translated
        assert np.allclose(shift, shift[0])
        centres.add(tuple(np.round(shift[0], 6)))
    assert centres == {(x, y) for x in (-625.0, 625.0) for y in (-625.0, 625.0)}
    assert tuple(sc.origin_lonlat) == pytest.approx(sample.origin_lonlat)
    from uavdaa.geometry.polygon import signed_distance

    for v in sc.vehicles:  # origins and destinations at least R0 outside every zone
        for pt in (v.start, v.goal):
            assert all(float(signed_distance(np.asarray(pt), np.asarray(o.vertices))) > sc.parameters.R0
                       for o in sc.obstacles)


def test_convex_hull_is_scipys():
    from scipy.spatial import ConvexHull

    from uavdaa.scenario.builtin import convex_hull

    rng = np.random.default_rng(7)
    for n in (3, 5, 8, 20):
        for _ in range(25):
            pts = rng.uniform(-100.0, 100.0, (n, 2))
            ours = convex_hull(pts)
            ref = pts[ConvexHull(pts).vertices]  # counter-clockwise in 2-D
            assert {tuple(p) for p in ours} == {tuple(p) for p in ref}
            x, y = ours.T
            assert 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) == pytest.approx(ConvexHull(pts).volume)


def _notch_flight(goal, law, engine):
    # uav199 of utm:5 (seed 0, before the hull rule) in its tile's frame: from its start to a goal in the
    # hangars' notch, 53 m from the zone but 13 m from its hull; no other traffic
    from uavdaa.scenario.builtin import _paper

    d = _paper()
    d["vehicles"] = [{"id": "uav199", "start": [73.36, 521.18], "goal": goal, "speed": 14.0, "guidance": law,
                      "sees": "all"}]
    d["parameters"]["time_limit"] = 300.0
    return simulate(scenario_from_dict(d), seed=0, engine=engine).metrics()


@pytest.mark.parametrize("law", ["dgc", "dgc-coop"])
def test_a_goal_in_a_zones_concave_pocket_is_never_reached_and_utm_draws_none(law):
    from scipy.spatial import ConvexHull

    from uavdaa.geometry.polygon import signed_distance
    from uavdaa.scenario.builtin import _paper

    hangars = np.array([o["vertices"] for o in _paper()["obstacles"] if o["name"] == "hangars"][0], dtype=float)
    hull = hangars[ConvexHull(hangars).vertices]
    pocket, outside = np.array([-13.23, -161.145]), np.array([-13.23, -220.0])
    assert signed_distance(pocket, hangars) > 50.0 > signed_distance(pocket, hull)  # clear of the zone, not of its hull
    assert signed_distance(outside, hull) > 50.0
    for engine in ("step", "fleet"):
        # alone, in 300 s (a straight flight of 57 s): the pocket's goal bearing is inside the zone's band
        # from every side, so the vehicle circles; just outside the hull it arrives
        assert not _notch_flight(list(pocket), law, engine)["fleet_arrived"]
        assert _notch_flight(list(outside), law, engine)["fleet_arrived"]
    sc = scenario_from_dict(utm(5.0))
    hulls = [np.asarray(o.vertices)[ConvexHull(np.asarray(o.vertices)).vertices] for o in sc.obstacles]
    for v in sc.vehicles:
        for pt in (v.start, v.goal):
            assert (min(float(signed_distance(np.asarray(pt), h)) for h in hulls)
                    > sc.parameters.R0 + sc.parameters.capture_radius)


def _edge_flight(start_x, clearance):
    # uav515 of utm:5 (seed 0, hull rule at R0 only) in its tile's frame: a goal `clearance` m north of the
    # hangars' straight top edge (y = 30), approached from the north
    from uavdaa.scenario.builtin import _paper

    d = _paper()
    d["vehicles"] = [{"id": "uav515", "start": [start_x, 600.0], "goal": [56.5, 30.0 + clearance], "speed": 14.0,
                      "guidance": "dgc", "sees": "all"}]
    d["parameters"]["time_limit"] = 300.0
    return simulate(scenario_from_dict(d), seed=0, engine="fleet").metrics()["fleet_arrived"]


def test_a_goal_within_R0_plus_the_capture_radius_of_an_edge_is_circled_and_utm_draws_none():
    # the zone's band is dropped only when R_way + capture < dist - R0; flying at the edge, dist = c + R_way,
    # so the goal's bearing (into the zone's R0 margin past the goal) stays blocked unless c > R0 + capture
    R0, cap = 50.0, 5.0
    assert not _edge_flight(-100.0, 54.0) and not _edge_flight(0.0, R0 + cap - 1.0)  # traced: 54.0 m
    assert _edge_flight(-100.0, R0 + cap + 0.5) and _edge_flight(0.0, R0 + cap + 0.5)
