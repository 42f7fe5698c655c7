"""JSBSim aircraft (uavdaa.dynamics.jsbsim): trim, the coordinated turn, the bank limit, wind, determinism.

References from outside the code: the level coordinated turn r = g tan(phi) / V, the wind triangle
(ground velocity = air velocity + wind), and the trim JSBSim's own trimmer finds.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install 'uavdaa[jsbsim]')")

from uavdaa.dynamics import Flight, projection_of  # noqa: E402
from uavdaa.dynamics.jsbsim import JSBSimAircraft  # noqa: E402
from uavdaa.scenario.flight import G, Dynamics, Wind  # noqa: E402
from uavdaa.scenario.importers.geodesy import LocalProjection  # noqa: E402
from uavdaa.scenario.model import scenario_from_dict  # noqa: E402
from uavdaa.sim.engine import Simulation  # noqa: E402

PROJ = LocalProjection(21.43, 38.37)
AIRCRAFT = [("c172x", 42.0), ("J3Cub", 28.0)]  # the c172x's own roll autopilot; our roll loop on the Cub


def fly(ac, u, seconds, frames=12):
    """Measured states every 0.1 s (12 frames at 120 Hz) while commanding heading rate ``u`` (rad/s)."""
    out = []
    for _ in range(int(round(seconds * 10))):
        ac.step(u, frames)
        out.append(ac.measured())
    return out


def course_rate(states, dt=0.1):
    c = np.unwrap([s[2] for s in states])
    return float(np.polyfit(np.arange(len(c)) * dt, c, 1)[0])


@pytest.mark.parametrize("aircraft,V", AIRCRAFT)
def test_trim_holds_straight_and_level(aircraft, V):
    ac = JSBSimAircraft(Dynamics(aircraft=aircraft), (0.0, 0.0), 0.3, V, PROJ)
    states = fly(ac, 0.0, 30.0)
    tel = ac.telemetry()
    assert abs(tel["altitude"] - 300.0) < 5.0
    assert abs(tel["airspeed"] - V) < 1.0
    courses = np.array([s[2] for s in states])
    # c172x's roll autopilot holds wings level within about 0.2 deg: a course drift of 1.4 deg in 30 s
    assert np.max(np.abs(courses - 0.3)) < math.radians(2.0)
    pos = states[-1][0]
    assert abs(math.hypot(*pos) - V * 30.0) < 0.01 * V * 30.0  # 30 s at V, within 1 %
    assert abs(math.atan2(pos[1], pos[0]) - 0.3) < math.radians(2.0)


@pytest.mark.parametrize("aircraft,V", AIRCRAFT)
@pytest.mark.parametrize("u", [0.08, -0.05])
def test_commanded_rate_gives_the_coordinated_turn(aircraft, V, u):
    """After a 10 s roll-in, the course rate is the command within 5 % (bank below its limit)."""
    ac = JSBSimAircraft(Dynamics(aircraft=aircraft), (0.0, 0.0), 0.0, V, PROJ)
    assert abs(math.atan(V * u / G)) < math.radians(30.0)
    fly(ac, u, 10.0)
    rate = course_rate(fly(ac, u, 20.0))
    assert rate == pytest.approx(u, rel=0.05)
    # and the bank is the coordinated turn's, left turns (u > 0) with the left wing down
    assert ac.telemetry()["bank"] == pytest.approx(-math.atan(V * u / G), abs=math.radians(1.5))


@pytest.mark.parametrize("aircraft,V", AIRCRAFT)
def test_bank_limit_caps_the_rate(aircraft, V):
    ac = JSBSimAircraft(Dynamics(aircraft=aircraft, bank_limit_deg=25.0), (0.0, 0.0), 0.0, V, PROJ)
    fly(ac, 1.0, 10.0)
    r_max = G * math.tan(math.radians(25.0)) / V
    assert course_rate(fly(ac, 1.0, 20.0)) == pytest.approx(r_max, rel=0.05)
    assert ac.telemetry()["bank"] == pytest.approx(-math.radians(25.0), abs=math.radians(1.0))


def test_roll_in_takes_the_roll_rate_limit():
    """The c172x's autopilot rolls at its rate limit (10 deg/s): 30 deg of bank takes about 3 s."""
    ac = JSBSimAircraft(Dynamics(aircraft="c172x"), (0.0, 0.0), 0.0, 42.0, PROJ)
    fly(ac, -1.0, 1.5)
    half = abs(ac.telemetry()["bank"])
    assert math.radians(7.0) < half < math.radians(16.0)


@pytest.mark.parametrize("aircraft,V", AIRCRAFT)
def test_identified_roll_in_is_no_faster_than_the_roll_rate_allows(aircraft, V):
    """`roll_in_time` against the ideal roll (closed form): bank growing at the roll-rate limit p to
    the limit b, turn rate g tan(p t) / V, turned -g ln cos(p t) / (V p), lags the turn at r_max by
    b / p - turned(b / p) / r_max once rolled in; no aircraft rolls faster, so the ramp's lag T / 2 is
    at least that, and the ramp leads the aircraft's heading by little."""
    from uavdaa.dynamics.jsbsim import roll_in_time
    d = Dynamics(aircraft=aircraft)
    b, p = math.radians(d.bank_limit_deg), math.radians(d.roll_rate_limit_deg)
    r_max = G * math.tan(b) / V
    ideal_lag = b / p - (-G * math.log(math.cos(b)) / (V * p)) / r_max
    T, lead = roll_in_time(d, V)
    assert 2.0 * ideal_lag <= T < 10.0
    assert 0.0 <= lead < math.radians(3.0)


def test_steady_wind_drifts_the_aircraft_downwind():
    """Heading north in a 10 m/s wind from the west (270 deg): the ground velocity is (10, V) m/s."""
    wind = Wind(speed=10.0, direction_deg=270.0)
    ac = JSBSimAircraft(Dynamics(aircraft="c172x"), (0.0, 0.0), math.pi / 2, 42.0, PROJ, wind=wind)
    v0 = ac.measured()[1]
    np.testing.assert_allclose(v0, [10.0, 42.0], atol=0.05)  # trimmed in the wind: no transient
    states = fly(ac, 0.0, 20.0)
    v = states[-1][1]
    assert v[0] == pytest.approx(10.0, abs=1.0)
    assert math.hypot(*v) == pytest.approx(math.hypot(10.0, 42.0), rel=0.03)


@pytest.mark.parametrize("aircraft,V", AIRCRAFT)
def test_the_bank_turn_rate_is_the_coordinated_turn_and_steadier_in_turbulence(aircraft, V):
    """turn_rate 'bank': g tan(bank) / V is the course rate of the steady turn (within 5 %, calm air); in
    moderate turbulence, flying straight, it varies less than a third as much as the yaw rate."""
    ac = JSBSimAircraft(Dynamics(aircraft=aircraft, turn_rate="bank"), (0.0, 0.0), 0.0, V, PROJ)
    fly(ac, 0.06, 10.0)
    rates = []
    states = []
    for _ in range(200):
        states += fly(ac, 0.06, 0.1)
        rates.append(ac.turn_rate())
    assert np.mean(rates) == pytest.approx(course_rate(states), rel=0.05)
    wind = Wind(speed=10.0, direction_deg=300.0, turbulence="moderate", severity=4, w20=30 * 0.514444)
    out = {}
    for kind in ("yaw", "bank"):
        ac = JSBSimAircraft(Dynamics(aircraft=aircraft, turn_rate=kind), (0.0, 0.0), 0.0, V, PROJ, wind=wind, seed=3)
        fly(ac, 0.0, 5.0)
        r = []
        for _ in range(300):
            fly(ac, 0.0, 0.1)
            r.append(ac.turn_rate())
        out[kind] = np.std(r)
    assert out["bank"] < out["yaw"] / 3.0


def test_turbulence_is_deterministic_for_a_seed():
    wind = Wind(speed=10.0, direction_deg=0.0, turbulence="moderate", severity=4, w20=30 * 0.514444)

    def run(seed):
        ac = JSBSimAircraft(Dynamics(aircraft="c172x"), (0.0, 0.0), 0.0, 42.0, PROJ, wind=wind, seed=seed)
        return np.array([s[0] for s in fly(ac, 0.02, 10.0)])

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert np.max(np.abs(a - c)) > 0.5  # another seed, other gusts (m)


def _encounter(dynamics, wind=None, **params):
    d = {"format": "uavdaa-scenario/1", "name": "t",
         "parameters": {"R0": 150.0, "recognition_range_intruder": 750.0, "capture_radius": 15.0, "time_limit": 60.0,
                        "sensor": {"sigma": 10.0}, **params},
         "vehicles": [{"id": "own", "start": [-1200, 0], "goal": [1200, 0], "speed": 42.0, "dynamics": dynamics},
                      {"id": "in", "start": [1200, 30], "goal": [-1200, 30], "speed": 42.0, "guidance": "straight",
                       "sees": "none"}]}
    if wind is not None:
        d["parameters"]["wind"] = wind
    return scenario_from_dict(d)


def test_the_law_knows_the_limit_and_checks_theorem_3():
    sc = _encounter({"model": "jsbsim", "aircraft": "c172x"})
    sim = Simulation(sc)
    assert sim.laws[0].turn_rate_limit == pytest.approx(G * math.tan(math.radians(30.0)) / 42.0)
    res = sim.run()
    resolving = [r for r in res.records if r.status == "resolving"]
    assert resolving and any(3 in r.theorems for r in resolving)
    assert np.nanmax(np.abs(res.commands[:, 0])) <= sim.laws[0].turn_rate_limit + 1e-12
    blind = Simulation(_encounter({"model": "jsbsim", "aircraft": "c172x", "law_knows_limit": False}))
    assert blind.laws[0].turn_rate_limit is None
    given = Simulation(_encounter({"model": "jsbsim", "aircraft": "c172x"}, turn_rate_limit=0.1))
    assert given.laws[0].turn_rate_limit == 0.1


def test_the_sensors_see_the_measured_ground_state():
    sc = _encounter({"model": "jsbsim", "aircraft": "c172x"}, wind={"speed": 8.0, "direction_deg": 0.0})
    sim = Simulation(sc)
    for _ in range(5):
        sim.step(heading_rates={0: 0.0})
    pos, vel, course, gs = sim.flight.aircraft[0].measured()
    assert np.array_equal(sim.pos[0], pos) and np.array_equal(sim.vel[0], vel)
    assert sim.heading[0] == course and sim.speed[0] == gs
    assert vel[1] == pytest.approx(-8.0, abs=1.5)  # a north wind blows towards the south


def test_projection_defaults_to_a_fixed_origin():
    sc = _encounter({"model": "jsbsim", "aircraft": "c172x"})
    assert projection_of(sc).origin_lonlat == (21.43, 38.37)
    assert isinstance(Flight(sc, np.array([[0.0, 0.0], [10.0, 0.0]]), np.zeros(2), np.array([42.0, 42.0]),
                             np.array([[42.0, 0.0], [42.0, 0.0]])).aircraft[0], JSBSimAircraft)
