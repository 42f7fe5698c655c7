"""One simulation core: the step loop and the compiled fleet stepper fly generated scenarios alike.

Both engines share the setup, the arc step, the straight law and the metrics, and the fleet
stepper's dense sensing draws the step loop's noise in the same order, so on every scenario the
fleet stepper can fly the metrics agree bit for bit (compute times and the ``engine`` key aside):
zones with vertical limits and a flight altitude, sensor noise and dropouts, the three filters it
has, turn-rate limits, vehicles that see everything, only the zones or nothing, DGC and straight
DGC, straight, APF and PSO laws given by name, by object and with overrides, fleets of up to seven;
and cooperative fleets: DGC-coop and DGC vehicles sharing intent over a network with its rate,
latency and loss, beside vehicles that do not share, with flights departing over time.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from uavdaa import DGC
from uavdaa.guidance.straight import Straight
from uavdaa.scenario.model import scenario_from_dict
from uavdaa.sim import simulate
from uavdaa.sim.fleet import fleet_unsupported, simulate_fleet

SKIP = ("compute_time_s", "fleet_compute_time_s", "engine")


def _box(cx, cy, w, h, rot):
    c, s = math.cos(rot), math.sin(rot)
    pts = [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]
    return [[cx + c * x - s * y, cy + s * x + c * y] for x, y in pts]


@st.composite
def scenarios(draw):
    n = draw(st.integers(1, 7))
    radius = 420.0
    base = draw(st.floats(0, 2 * math.pi))
    gaps = draw(st.lists(st.floats(0.35, 1.2), min_size=n, max_size=n))
    angles = base + np.cumsum(gaps)
    vehicles = []
    for i, a in enumerate(angles):
        start = [radius * math.cos(a), radius * math.sin(a)]
        jitter = draw(st.floats(-0.4, 0.4))
        goal = [-radius * math.cos(a + jitter), -radius * math.sin(a + jitter)]
        v = {"id": f"v{i}", "start": start, "goal": goal, "speed": draw(st.sampled_from([10.0, 14.0, 20.0]))}
        if i > 0:
            v["sees"] = draw(st.sampled_from(["all", "all", "obstacles", "none"]))
            v["guidance"] = draw(st.sampled_from(["dgc", "dgc", "straight", "apf"]))
        else:
            v["guidance"] = draw(st.sampled_from(["dgc", "dgc", "straight", "apf", "pso"]))
        vehicles.append(v)
    zones = []
    for j in range(draw(st.integers(0, 3))):
        z = {"name": f"z{j}", "vertices": _box(draw(st.floats(-150, 150)), draw(st.floats(-150, 150)),
                                               draw(st.floats(20, 90)), draw(st.floats(20, 90)),
                                               draw(st.floats(0, math.pi)))}
        if draw(st.booleans()):
            z["lower_limit_m"] = draw(st.sampled_from([0.0, 60.0]))
            z["upper_limit_m"] = z["lower_limit_m"] + draw(st.sampled_from([50.0, 200.0]))
        zones.append(z)
    params = {
        "time_limit": 70.0,
        "sensor": {"sigma": draw(st.sampled_from([0.0, 10.0, 50.0])),
                   "dropout": draw(st.sampled_from([0.0, 0.0, 0.1, 0.4])),
                   "velocity_sigma": draw(st.sampled_from([0.0, 0.0, 1.0])),
                   "filter": draw(st.sampled_from(["lowpass", "lowpass-predict", "none"]))},
        "turn_rate_limit": draw(st.sampled_from([None, None, 0.15, 0.5])),
        "altitude": draw(st.sampled_from([None, 40.0, 120.0])),
    }
    return {"format": "uavdaa-scenario/1", "name": "generated", "parameters": params, "obstacles": zones,
            "vehicles": vehicles}


@st.composite
def coop_scenarios(draw):
    d = draw(scenarios())
    d["parameters"]["intent"] = {"rate_hz": draw(st.sampled_from([0.5, 1.0, 2.0, 10.0])),
                                 "latency_s": draw(st.sampled_from([0.0, 0.25, 1.0])),
                                 "loss": draw(st.sampled_from([0.0, 0.2, 0.5])),
                                 "aim_error_m": draw(st.sampled_from([None, 0.0, 3.0]))}  # None: no aim trigger
    for i, v in enumerate(d["vehicles"]):
        v["cooperative"] = draw(st.sampled_from([True, True, False]))
        if v.get("sees", "all") == "all" and v["guidance"] in ("dgc", "apf"):
            v["guidance"] = draw(st.sampled_from(["dgc-coop", "dgc-coop", v["guidance"]]))
        if i > 0 and v["guidance"] != "pso":  # PSO plans at its departure in the step loop only
            v["departure"] = draw(st.sampled_from([0.0, 0.0, 3.0, 12.5]))
    return d


def _same(a, b):
    assert set(a) == set(b)
    for k in a:
        if k not in SKIP:
            assert a[k] == b[k], (k, a[k], b[k])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(d=scenarios(), seed=st.integers(0, 2**31 - 1))
def test_engines_give_the_same_metrics(d, seed):
    try:
        sc = scenario_from_dict(d)
    except ValueError:
        assume(False)  # a generated start inside a zone: the validator's business, not this test's
    assert fleet_unsupported(sc) is None
    step = simulate(sc, seed=seed, engine="step").metrics()
    fleet = simulate(sc, seed=seed, engine="fleet", sensing="dense").metrics()
    assert step["engine"] == "step" and fleet["engine"] == "fleet"
    _same(step, fleet)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(d=coop_scenarios(), seed=st.integers(0, 2**31 - 1), clear=st.sampled_from(["plan", "turn"]))
def test_cooperative_fleets_with_departures_fly_alike(d, seed, clear):
    try:
        sc = scenario_from_dict(d)
    except ValueError:
        assume(False)
    flo = {"dgc-coop": {"clear_intent": clear}}  # a clear sender along its plan line or turning back to it
    assert fleet_unsupported(sc, fleet_law_overrides=flo) is None
    e = simulate(sc, seed=seed, engine="step", fleet_law_overrides=flo)
    f = simulate_fleet(sc, seed=seed, sensing="dense", record=True, fleet_law_overrides=flo)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    _same(e.metrics(), f.metrics())


def test_trajectories_agree_step_by_step_with_dropout_and_altitude():
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {
        "time_limit": 90.0, "altitude": 100.0, "turn_rate_limit": 0.4,
        "sensor": {"sigma": 30.0, "dropout": 0.3, "filter": "lowpass-predict"}},
        "obstacles": [{"name": "low", "vertices": _box(0, 0, 120, 120, 0.3), "upper_limit_m": 60.0},
                      {"name": "high", "vertices": _box(150, 40, 80, 80, 0.0), "lower_limit_m": 50.0,
                       "upper_limit_m": 300.0}],
        "vehicles": [{"id": "own", "start": [-400, 0], "goal": [400, 10], "speed": 14.0},
                     {"id": "b", "start": [300, -300], "goal": [-300, 300], "speed": 14.0},
                     {"id": "c", "start": [0, 400], "goal": [0, -400], "speed": 14.0, "guidance": "straight"}]}
    sc = scenario_from_dict(d)
    e = simulate(sc, seed=3, engine="step")
    f = simulate_fleet(sc, seed=3, record=True)
    assert e.obstacle_names == f.obstacle_names == ("high",)  # the low zone is overflown at 100 m
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)


def test_law_objects_and_fleet_overrides_fly_alike():
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {"time_limit": 80.0, "sensor": {"sigma": 20.0}},
         "vehicles": [{"id": f"v{i}", "start": [400 * math.cos(a), 400 * math.sin(a)],
                       "goal": [-400 * math.cos(a), -400 * math.sin(a)], "speed": 14.0}
                      for i, a in enumerate(np.linspace(0, 2 * math.pi, 5, endpoint=False))]}
    sc = scenario_from_dict(d)
    kw = dict(method=DGC(edge_margin=0.0, K=2.0), laws={"v2": Straight(K=0.5), 3: DGC(commit=False)},
              fleet_law_overrides={"dgc": {"hysteresis": 0.1}})
    _same(simulate(sc, seed=5, engine="step", **kw).metrics(), simulate(sc, seed=5, engine="fleet", **kw).metrics())


@pytest.mark.parametrize("method", ["apf", "pso"])
def test_the_baselines_fly_alike_on_the_paper_scenario(method):
    from uavdaa import load_scenario

    sc = load_scenario("paper", overrides=["parameters.sensor.sigma=30"])
    e = simulate(sc, method=method, seed=11, engine="step")
    f = simulate_fleet(sc, method=method, seed=11, record=True)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    _same(e.metrics(), f.metrics())
    assert f.metrics()["compute_time_s"] > 0


def test_the_fleet_engine_refuses_by_name():
    from uavdaa import load_scenario

    paper = load_scenario("paper")

    class MyDGC(DGC):
        name = "mydgc"

    with pytest.raises(ValueError, match="vehicles\\[0\\] \\('ownship'\\) flies 'mydgc'"):
        simulate(paper, method=MyDGC(), engine="fleet")
    with pytest.raises(ValueError, match="filter 'kalman'"):
        simulate(paper, filter="kalman", engine="fleet")
    assert "flies 'mydgc'" in fleet_unsupported(paper, method=MyDGC())
    big = load_scenario("ring:80", overrides=["parameters.sensor.dropout=0.1"])
    assert "dropout" in fleet_unsupported(big)
    assert simulate(paper, method="orca", engine="auto", record_decisions=False).engine == "fleet"
    assert simulate(paper, method="vo", engine="auto", record_decisions=False).engine == "fleet"
    assert simulate(paper, method="apf", engine="auto", record_decisions=False).engine == "fleet"
    assert simulate(paper, engine="auto", record_decisions=False).engine == "fleet"
    assert simulate(paper, engine="auto").engine == "step"  # decision records asked for


def test_simulate_takes_a_scenario_not_a_name():
    with pytest.raises(TypeError, match="load_scenario"):
        simulate("paper")


@pytest.mark.parametrize("over", [{"kinematic_bands": True}, {"lead_time": 3.0},
                                  {"kinematic_bands": True, "lead_time": 3.0},
                                  {"kinematic_bands": True, "turn_accel_limit": 0.06},
                                  {"kinematic_bands": True, "turn_accel_limit": 0.06, "roll_out": True},
                                  {"perception_lag": 2.0},
                                  {"kinematic_bands": True, "turn_accel_limit": 0.06, "roll_out": True,
                                   "perception_lag": 1.0, "turn_recognition": True, "recognition_range_intruder": 150.0},
                                  {"kinematic_bands": True, "turn_accel_limit": 0.06, "roll_out": True,
                                   "turn_recognition": True, "joint_recognition": True,
                                   "recognition_range_intruder": 150.0},
                                  {"turn_recognition": True, "recognition_range_intruder": 120.0}])
def test_kinematic_bands_and_lead_fly_alike(over):
    """DGC's kinematic bands and lead live in the compiled kernel: both engines fly them step for step."""
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {
        "time_limit": 80.0, "turn_rate_limit": 0.2, "sensor": {"sigma": 20.0}},
        "obstacles": [{"name": "z", "vertices": _box(60, -40, 90, 70, 0.4)}],
        "vehicles": [{"id": "own", "start": [-400, 0], "goal": [400, 10], "speed": 14.0},
                     {"id": "b", "start": [300, -300], "goal": [-300, 300], "speed": 14.0},
                     {"id": "c", "start": [350, 60], "goal": [-350, 0], "speed": 14.0}]}
    sc = scenario_from_dict(d)
    kw = dict(seed=4, law_overrides=over)
    assert fleet_unsupported(sc, law_overrides=kw["law_overrides"]) is None
    e = simulate(sc, engine="step", **kw)
    f = simulate_fleet(sc, record=True, **kw)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    plain = simulate(sc, engine="step", seed=4)
    assert not np.array_equal(plain.commands, e.commands)  # the options change the flight


def test_the_squeeze_keeping_its_side_flies_alike():
    """DGC's squeeze_keep_side lives in the compiled kernel: on a generated squeeze (examples/dgc_squeeze.py's
    encounter 828, squeezed between a zone and two intruders) both engines fly it step for step, and it
    changes the flight."""
    from uavdaa.scenario.squeeze import squeeze_scenario

    ss = np.random.SeedSequence([0, 828])
    sc = scenario_from_dict(squeeze_scenario(np.random.default_rng(ss.spawn(1)[0])))
    kw = dict(seed=int(ss.generate_state(1)[0]), law_overrides={"squeeze_keep_side": True})
    assert fleet_unsupported(sc, law_overrides=kw["law_overrides"]) is None
    e = simulate(sc, engine="step", **kw)
    f = simulate_fleet(sc, record=True, **kw)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    plain = simulate_fleet(sc, record=True, seed=kw["seed"])
    assert not np.array_equal(plain.commands, f.commands)


def test_turn_recognition_is_refused_with_sparse_sensing_by_name():
    from uavdaa import load_scenario
    sc = load_scenario("ring:5", overrides=["parameters.turn_rate_limit=0.2"])
    over = {"turn_recognition": True}
    assert fleet_unsupported(sc, law_overrides=over) is None
    assert "turn_recognition with sparse sensing" in fleet_unsupported(sc, law_overrides=over, sensing="sparse")


def test_the_roll_in_starts_from_the_turn_rate_on_both_engines(monkeypatch):
    """DGC's roll-in ramps the kinematic path from the own turn rate (OwnState.turn_rate): the step
    loop gives the last heading rate flown, the fleet stepper its last command; both fly alike, and
    the flight differs from one whose law is not told the rate (the ramp from wings level)."""
    from dataclasses import replace

    from uavdaa.sim.engine import Simulation
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {
        "time_limit": 80.0, "turn_rate_limit": 0.2, "sensor": {"sigma": 20.0}},
        "obstacles": [{"name": "z", "vertices": _box(60, -40, 90, 70, 0.4)}],
        "vehicles": [{"id": "own", "start": [-400, 0], "goal": [400, 10], "speed": 14.0},
                     {"id": "b", "start": [300, -300], "goal": [-300, 300], "speed": 14.0},
                     {"id": "c", "start": [350, 60], "goal": [-350, 0], "speed": 14.0}]}
    sc = scenario_from_dict(d)
    kw = dict(seed=4, law_overrides={"kinematic_bands": True, "turn_accel_limit": 0.04, "lead_time": 2.0})
    e = simulate(sc, engine="step", **kw)
    f = simulate_fleet(sc, record=True, **kw)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    own_state = Simulation._own_state
    monkeypatch.setattr(Simulation, "_own_state", lambda self, i: replace(own_state(self, i), turn_rate=None))
    level = simulate(sc, engine="step", **kw)
    assert not np.array_equal(level.commands, e.commands)


BASELINES = ("mvp", "vo", "orca")  # the dense-traffic baselines the fleet stepper flies on their laws' compiled cores


@st.composite
def baseline_scenarios(draw):
    d = draw(scenarios())
    for v in d["vehicles"]:
        v["guidance"] = draw(st.sampled_from(BASELINES + ("dgc", "straight")))
    return d


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(d=baseline_scenarios(), seed=st.integers(0, 2**31 - 1))
def test_the_dense_baselines_fly_alike(d, seed):
    """MVP (with its pairs in resolution kept between decisions), VO and ORCA (the port of RVO2, the zones
    its obstacles) beside DGC and straight vehicles, zones, noise, dropouts and filters: the same
    trajectories on both engines."""
    try:
        sc = scenario_from_dict(d)
    except ValueError:
        assume(False)
    assert fleet_unsupported(sc) is None
    e = simulate(sc, seed=seed, engine="step")
    f = simulate_fleet(sc, seed=seed, sensing="dense", record=True)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    _same(e.metrics(), f.metrics())


@pytest.mark.parametrize("method,over", [("mvp", {}), ("mvp", {"polygons": "ignore", "turn_rate_limit": 0.2}),
                                         ("vo", {}), ("vo", {"n_headings": 72, "time_horizon": 12.0}),
                                         ("orca", {}), ("orca", {"max_neighbors": 3, "time_horizon": 4.0})])
def test_the_dense_baselines_fly_alike_on_a_ring_with_zones(method, over):
    """A whole fleet on one baseline law, crossing at the centre between two zones; MVP resolves, holds and
    resumes (its memory is in play), and the ownship counts the same resolution episodes on both engines."""
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {"time_limit": 120.0, "sensor": {"sigma": 20.0}},
         "obstacles": [{"name": "a", "vertices": _box(0, 160, 80, 60, 0.3)},
                       {"name": "b", "vertices": _box(-30, -170, 60, 60, 0.0)}],
         "vehicles": [{"id": f"v{i}", "start": [450 * math.cos(a), 450 * math.sin(a)],
                       "goal": [-450 * math.cos(a), -450 * math.sin(a)], "speed": 14.0}
                      for i, a in enumerate(np.linspace(0.1, 2 * math.pi + 0.1, 10, endpoint=False))]}
    sc = scenario_from_dict(d)
    kw = dict(method=method, law_overrides=over, seed=7)
    e = simulate(sc, engine="step", **kw)
    f = simulate_fleet(sc, record=True, sensing="dense", **kw)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    _same(e.metrics(), f.metrics())
    if method == "mvp":
        assert {"resolving", "holding", "navigating"} <= {r.mode for r in e.records}


@pytest.mark.parametrize("clockwise", [False, True])
def test_orca_flies_among_zones_alike(clockwise):
    """A fleet on ORCA crossing between a concave (L-shaped) zone and a box, whose edges RVO2's obstacle
    k-d tree splits, given clockwise or counter-clockwise: the same trajectories on both engines (the
    fleet stepper's port of RVO2's obstacles is pyrvo's), and the zones change the flight."""
    ell = [[-60, 40], [140, 40], [140, 100], [0, 100], [0, 240], [-60, 240]]
    box = _box(-40, -150, 90, 70, 0.5)
    if clockwise:
        ell, box = ell[::-1], box[::-1]
    d = {"format": "uavdaa-scenario/1", "name": "t", "parameters": {"time_limit": 150.0, "sensor": {"sigma": 10.0}},
         "obstacles": [{"name": "ell", "vertices": ell}, {"name": "box", "vertices": box}],
         "vehicles": [{"id": f"v{i}", "start": [450 * math.cos(a), 450 * math.sin(a)],
                       "goal": [-450 * math.cos(a), -450 * math.sin(a)], "speed": 14.0, "guidance": "orca"}
                      for i, a in enumerate(np.linspace(0.3, 2 * math.pi + 0.3, 8, endpoint=False))]}
    sc = scenario_from_dict(d)
    assert fleet_unsupported(sc) is None
    e = simulate(sc, engine="step", seed=3)
    f = simulate_fleet(sc, record=True, sensing="dense", seed=3)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    _same(e.metrics(), f.metrics())
    d["obstacles"] = []
    free = simulate_fleet(scenario_from_dict(d), record=True, sensing="dense", seed=3)
    assert not np.array_equal(free.positions, f.positions)
    assert np.nanmin(f.distance_obstacles) > 0.0  # the ownship stays out of the zones


@pytest.mark.parametrize("on_change", [False, True])
def test_squeezed_senders_placed_where_they_broadcast_fly_alike(on_change):
    """``squeezed_intent='stamp'`` (a squeezed sender at its broadcast position with the disc bound) on
    the squeezed cluster of utm:5 (tests/sim/test_intent.py): both engines fly it bit for bit, and the
    treatment is exercised (some decision holds a sender flagged squeezed)."""
    from uavdaa.scenario.builtin import utm
    from tests.sim.test_intent import _UTM5_SQUEEZE

    d = utm(5)
    d["parameters"]["time_limit"] = 12.0
    d["parameters"]["intent"] = {"on_change": on_change}
    d["vehicles"] = [{"id": i, "start": s, "goal": g, "speed": 14.0, "heading_deg": h, "guidance": "dgc-coop",
                      "sees": "all", "cooperative": True} for i, s, h, g in _UTM5_SQUEEZE]
    sc = scenario_from_dict(d)
    flo = {"dgc-coop": {"squeezed_intent": "stamp"}}
    e = simulate(sc, seed=0, engine="step", fleet_law_overrides=flo)
    f = simulate_fleet(sc, seed=0, sensing="dense", record=True, fleet_law_overrides=flo)
    for name in ("positions", "headings", "commands", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    assert any("squeezed" in r.treatment.values() for r in e.records)
