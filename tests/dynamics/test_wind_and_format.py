"""The wind's drift on unicycles (closed form), the fleet stepper's refusals, and the format's errors.

These need no JSBSim (except where marked)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from uavdaa.scenario.flight import Wind, parse_wind
from uavdaa.scenario.model import ScenarioError, scenario_from_dict
from uavdaa.sim.engine import Simulation, simulate
from uavdaa.sim.fleet import fleet_unsupported


def _scenario(wind=None, dynamics=None, **vehicle):
    v = {"id": "own", "start": [0.0, 0.0], "goal": [5000.0, 0.0], "speed": 14.0, "heading_deg": 30.0}
    v.update(vehicle)
    if dynamics is not None:
        v["dynamics"] = dynamics
    d = {"format": "uavdaa-scenario/1", "name": "w", "parameters": {"time_limit": 50.0}, "vehicles": [v]}
    if wind is not None:
        d["parameters"]["wind"] = wind
    return d


@pytest.mark.parametrize("u", [0.0, 0.07, -0.2])
def test_unicycle_drift_is_the_closed_form(u):
    """x(t) = x0 + (V/u)(sin(phi0 + u t) - sin phi0) + w_x t, y likewise; the course is that of V e(phi) + w."""
    wind = {"speed": 6.0, "direction_deg": 200.0}
    sim = Simulation(_scenario(wind))
    w = Wind(speed=6.0, direction_deg=200.0).vector()
    phi0, V = math.radians(30.0), 14.0
    n = 200
    for _ in range(n):
        sim.step(heading_rates={0: u})
    t = n * 0.1
    if u == 0.0:
        air = V * t * np.array([math.cos(phi0), math.sin(phi0)])
    else:
        air = (V / u) * np.array([math.sin(phi0 + u * t) - math.sin(phi0), math.cos(phi0) - math.cos(phi0 + u * t)])
    np.testing.assert_allclose(sim.pos[0], air + w * t, atol=1e-8)
    g = V * np.array([math.cos(phi0 + u * t), math.sin(phi0 + u * t)]) + w
    np.testing.assert_allclose(sim.vel[0], g, atol=1e-9)
    assert sim.heading[0] == pytest.approx(math.atan2(g[1], g[0]))
    assert sim.speed[0] == pytest.approx(math.hypot(*g))


def test_calm_air_and_no_keys_fly_as_before():
    """An explicit calm wind of 0 m/s and 'unicycle' dynamics fly the same path as a scenario without them."""
    plain = simulate(_scenario(), seed=3)
    keyed = simulate(_scenario(wind={"speed": 0.0}, dynamics="unicycle"), seed=3)
    np.testing.assert_allclose(keyed.positions, plain.positions, atol=1e-9)
    assert Simulation(_scenario(dynamics="unicycle")).flight is None


def test_wind_direction_is_where_it_blows_from():
    np.testing.assert_allclose(Wind(speed=5.0, direction_deg=0.0).vector(), [0.0, -5.0], atol=1e-12)  # north wind
    np.testing.assert_allclose(Wind(speed=5.0, direction_deg=90.0).vector(), [-5.0, 0.0], atol=1e-12)  # east wind


def test_fleet_refuses_wind_and_jsbsim_by_name():
    sc = scenario_from_dict(_scenario(wind={"speed": 5.0}))
    assert "parameters.wind" in fleet_unsupported(sc)
    with pytest.raises(ValueError, match="parameters.wind"):
        simulate(sc, engine="fleet")
    res = simulate(sc, engine="auto", record_decisions=False)
    assert res.engine == "step"


def test_fleet_refuses_jsbsim_vehicles_by_name():
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install 'uavdaa[jsbsim]')")
    sc = scenario_from_dict(_scenario(dynamics={"model": "jsbsim", "aircraft": "c172x"}, speed=42.0))
    assert fleet_unsupported(sc) == "vehicles[0] ('own'): JSBSim dynamics (c172x)"


@pytest.mark.parametrize("change,message", [
    ({"dynamics": "bicycle"}, r"vehicles\[0\]\.dynamics: must be 'unicycle'"),
    ({"dynamics": {"model": "x"}}, r"vehicles\[0\]\.dynamics\.model: must be 'jsbsim'"),
    ({"dynamics": {"model": "jsbsim", "wings": 2}}, r"vehicles\[0\]\.dynamics\.wings: unknown key"),
    ({"dynamics": {"model": "jsbsim", "aircraft": "zeppelin9"}}, r"'zeppelin9' is not an aircraft of JSBSim"),
    ({"dynamics": {"model": "jsbsim", "rate_hz": 75}}, r"dynamics\.rate_hz: 75 Hz times the step 0\.1 s is 7\.5"),
    ({"dynamics": {"model": "jsbsim", "bank_limit_deg": 85}}, r"bank_limit_deg: must be below 80"),
    ({"dynamics": {"model": "jsbsim", "law_knows_limit": "yes"}}, r"law_knows_limit: expected true or false"),
    ({"dynamics": {"model": "jsbsim", "turn_rate": "gyro"}}, r"dynamics\.turn_rate: must be 'yaw' or 'bank'"),
])
def test_bad_dynamics_are_one_line_errors(change, message):
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install 'uavdaa[jsbsim]')")
    with pytest.raises(ScenarioError, match=message) as e:
        scenario_from_dict(_scenario(**change))
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("wind,message", [
    ({"speed": -1}, r"parameters\.wind\.speed: must be non-negative"),
    ({"speed": 5, "turbulence": "extreme"}, r"parameters\.wind\.turbulence: must be one of none, light, moderate"),
    ({"speed": 5, "turbulence": 2.5}, r"a severity is a whole number"),
    ({"speed": 5, "gusts": 1}, r"parameters\.wind\.gusts: unknown key"),
    ("strong", r"parameters\.wind: expected an object"),
])
def test_bad_wind_is_a_one_line_error(wind, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(_scenario(wind=wind))


def test_turbulence_names_and_numbers():
    num = lambda v, path, **k: float(v)  # noqa: E731
    w = parse_wind({"speed": 10, "direction_deg": 90, "turbulence": "moderate"}, "w", num)
    assert (w.severity, round(w.w20, 3)) == (4, round(30 * 1852 / 3600, 3))
    w = parse_wind({"speed": 10, "turbulence": 5}, "w", num)
    assert (w.severity, w.w20) == (5, 10.0)


def test_missing_jsbsim_names_the_extra(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_jsbsim(name, *a, **k):
        if name == "jsbsim":
            raise ImportError("no jsbsim")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_jsbsim)
    with pytest.raises(ScenarioError, match=r"vehicles\[0\]\.dynamics: JSBSim is not installed \(pip install 'uavdaa\[jsbsim\]'\)"):
        scenario_from_dict(_scenario(dynamics={"model": "jsbsim"}))


def test_round_trip_keeps_dynamics_and_wind():
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install 'uavdaa[jsbsim]')")
    sc = scenario_from_dict(_scenario(wind={"speed": 5.0, "direction_deg": 10.0, "turbulence": "light"},
                                      dynamics={"model": "jsbsim", "aircraft": "J3Cub", "altitude": 500}, speed=28.0))
    again = scenario_from_dict(sc.to_dict())
    assert again.vehicles[0].dynamics == sc.vehicles[0].dynamics
    assert again.parameters.wind == sc.parameters.wind
    assert "wind" not in scenario_from_dict(_scenario()).to_dict()["parameters"]


def test_dgc_lead_time_places_the_intruders_ahead():
    """lead_time L decides as the law without it on intruders moved by (v_i - v_own) L (the reference)."""
    from uavdaa.guidance.base import OwnState, Perception
    from uavdaa.guidance.dgc import DGC

    own = OwnState(position=np.array([0.0, 0.0]), heading=0.2, speed=40.0, goal=np.array([3000.0, 0.0]), time=0.0)
    pos = np.array([[600.0, 40.0], [500.0, -300.0]])
    vel = np.array([[-30.0, 0.0], [0.0, 25.0]])
    sig = np.array([20.0, 20.0])
    world = Perception(intruder_positions=pos, intruder_velocities=vel, intruder_sigma=sig, intruder_ids=("a", "b"))
    v_own = 40.0 * np.array([math.cos(0.2), math.sin(0.2)])
    moved = Perception(intruder_positions=pos + (vel - v_own) * 4.0, intruder_velocities=vel, intruder_sigma=sig,
                       intruder_ids=("a", "b"))
    lead = DGC(R0=150.0, recognition_range_intruder=900.0, lead_time=4.0).command(own, world)
    ref = DGC(R0=150.0, recognition_range_intruder=900.0).command(own, moved)
    plain = DGC(R0=150.0, recognition_range_intruder=900.0).command(own, world)
    assert lead.heading_rate == ref.heading_rate
    assert lead.heading_rate != plain.heading_rate
    assert DGC(lead_time=0.0).command(own, world).heading_rate == DGC().command(own, world).heading_rate


@pytest.mark.parametrize("bad", [-1.0, float("inf"), "5", True])
def test_dgc_lead_time_must_be_seconds(bad):
    from uavdaa.guidance.dgc import DGC

    with pytest.raises(ValueError, match="lead_time: must be a non-negative number of seconds"):
        DGC(lead_time=bad)


def test_fleet_flies_a_lead_time():
    """The lead is the compiled kernel's: the fleet stepper flies it (tests/sim/test_engines_agree.py)."""
    d = _scenario()
    assert fleet_unsupported(scenario_from_dict(d), law_overrides={"lead_time": 5.0}) is None
